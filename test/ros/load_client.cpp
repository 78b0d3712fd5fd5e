// load_client: the load of test/ros/load.test. Calls shaker/set_drive at --rate Hz of wall time (valid and
// invalid commands alternating, the invalid ones of seven kinds), electrometer/measure every --measure-every
// calls and simulator/save_checkpoint every --checkpoint-every calls, until the rig's /clock passes
// --until s of sim time. Prints one JSON line of what it sent and what came back; load_test.py judges it.
// C++ rather than rospy: a rospy client cannot hold 1 kHz on two loaded cores.
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <thread>

#include <tribo_rig/Measure.h>
#include <tribo_rig/SaveCheckpoint.h>
#include <tribo_rig/SetDrive.h>

namespace {

struct Options {
  double rate = 1000;          // Hz of wall time, set_drive calls
  double until = 60;           // s of sim time
  int measure_every = 100;     // set_drive calls between two electrometer/measure calls
  int checkpoint_every = 5000; // set_drive calls between two ~save_checkpoint calls
  std::string checkpoint_path = "/tmp/load_client.checkpoint";
  unsigned seed = 1;
};

// An invalid command of kind k: each breaks one rule of the shaker's (docs/rig.md), with the rest valid.
tribo_rig::SetDrive::Request invalid_command(int kind) {
  tribo_rig::SetDrive::Request r;
  r.frequency = 20;
  r.amplitude = 1.5e-3;
  switch (kind) {
    case 0: r.frequency = std::numeric_limits<double>::quiet_NaN(); break;
    case 1: r.amplitude = -1e-3; break;
    case 2: r.frequency = 0; break;
    case 3: r.amplitude = 4e-3; break;                      // over the 3 mm envelope
    case 4: r.frequency = 250; r.amplitude = 1e-5; break;   // over 200 Hz
    case 5: r.frequency = 60; r.amplitude = 1e-3; break;    // Γ = 14.5 > 10
    default: r.ramp_duration = -1; break;
  }
  return r;
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "load_client", ros::init_options::AnonymousName);
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i], value = argv[i + 1];
    if (key == "--rate") o.rate = std::stod(value);
    else if (key == "--until") o.until = std::stod(value);
    else if (key == "--measure-every") o.measure_every = std::stoi(value);
    else if (key == "--checkpoint-every") o.checkpoint_every = std::stoi(value);
    else if (key == "--checkpoint-path") o.checkpoint_path = value;
    else if (key == "--seed") o.seed = static_cast<unsigned>(std::stoul(value));
    else {
      std::fprintf(stderr, "load_client: unknown option %s (allowed: --rate --until --measure-every "
                           "--checkpoint-every --checkpoint-path --seed)\n", key.c_str());
      return 2;
    }
  }
  ros::NodeHandle nh;
  std::atomic<double> sim_time{0.0};
  ros::Subscriber clock = nh.subscribe<rosgraph_msgs::Clock>(
      "/clock", 10, [&](const rosgraph_msgs::Clock::ConstPtr& c) { sim_time = c->clock.toSec(); });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  for (const char* name : {"shaker/set_drive", "electrometer/measure", "simulator/save_checkpoint"})
    if (!ros::service::waitForService(name, ros::Duration(60))) {
      std::fprintf(stderr, "load_client: service %s did not appear in 60 s\n", name);
      return 1;
    }
  // persistent: one connection each, as a lab client holding its link to the rig would
  ros::ServiceClient set_drive = nh.serviceClient<tribo_rig::SetDrive>("shaker/set_drive", true);
  ros::ServiceClient measure = nh.serviceClient<tribo_rig::Measure>("electrometer/measure", true);
  ros::ServiceClient checkpoint = nh.serviceClient<tribo_rig::SaveCheckpoint>("simulator/save_checkpoint", true);

  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> wobble(-0.05, 0.05);
  std::uniform_int_distribution<int> kind(0, 6);
  long calls = 0, failed_calls = 0, valid_sent = 0, valid_accepted = 0, invalid_sent = 0, refused_with_reason = 0;
  long measures = 0, valid_readings = 0, checkpoints = 0, checkpoints_written = 0, late_ticks = 0;
  std::map<int, long> refused_by_kind;
  std::string first_problem;
  auto problem = [&](const std::string& what) {
    if (first_problem.empty()) first_problem = what;
  };

  using clock_type = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<clock_type::duration>(std::chrono::duration<double>(1.0 / o.rate));
  const auto start = clock_type::now();
  const double sim_start = sim_time;
  auto next = start;
  while (ros::ok() && sim_time < o.until) {
    next += period;
    const auto now = clock_type::now();
    if (now < next) std::this_thread::sleep_until(next);
    else if (now - next > 10 * period) { ++late_ticks; next = now; }  // behind by 10 ticks: do not burst
    ++calls;
    const bool valid = calls % 2 == 0;
    tribo_rig::SetDrive srv;
    int k = -1;
    if (valid) {
      srv.request.frequency = 20;
      srv.request.amplitude = 1.5e-3 * (1 + wobble(rng));
      srv.request.ramp_duration = 0.005;
    } else {
      k = kind(rng);
      srv.request = invalid_command(k);
    }
    if (!set_drive.call(srv)) {
      ++failed_calls;
      problem("shaker/set_drive call failed (the connection dropped?)");
      set_drive = nh.serviceClient<tribo_rig::SetDrive>("shaker/set_drive", true);
      continue;
    }
    if (valid) {
      ++valid_sent;
      if (srv.response.accepted) ++valid_accepted;
      else problem("a valid command was refused: " + srv.response.reason);
    } else {
      ++invalid_sent;
      if (srv.response.accepted) problem("an invalid command (kind " + std::to_string(k) + ") was accepted");
      else if (!srv.response.reason.empty()) { ++refused_with_reason; ++refused_by_kind[k]; }
      else problem("an invalid command was refused without a reason");
    }
    if (o.measure_every > 0 && calls % o.measure_every == 0) {
      tribo_rig::Measure m;
      ++measures;
      if (!measure.call(m)) {
        problem("electrometer/measure call failed");
        measure = nh.serviceClient<tribo_rig::Measure>("electrometer/measure", true);
      } else if (m.response.reading.valid) {
        ++valid_readings;
      }
    }
    if (o.checkpoint_every > 0 && calls % o.checkpoint_every == 0) {
      tribo_rig::SaveCheckpoint c;
      c.request.path = o.checkpoint_path;
      ++checkpoints;
      if (!checkpoint.call(c)) {
        problem("simulator/save_checkpoint call failed");
        checkpoint = nh.serviceClient<tribo_rig::SaveCheckpoint>("simulator/save_checkpoint", true);
      } else if (c.response.success) {
        ++checkpoints_written;
      } else {
        problem("save_checkpoint failed: " + c.response.message);
      }
    }
  }
  const double wall = std::chrono::duration<double>(clock_type::now() - start).count();
  std::string kinds;
  for (const auto& [k, n] : refused_by_kind) kinds += (kinds.empty() ? "" : ", ") + ("\"" + std::to_string(k) + "\": " + std::to_string(n));
  std::printf("{\"calls\": %ld, \"wall_seconds\": %.3f, \"sim_seconds\": %.4f, \"call_rate\": %.1f, "
              "\"late_ticks\": %ld, \"failed_calls\": %ld, \"valid_sent\": %ld, \"valid_accepted\": %ld, "
              "\"invalid_sent\": %ld, \"refused_with_reason\": %ld, \"refused_by_kind\": {%s}, \"measures\": %ld, "
              "\"valid_readings\": %ld, \"checkpoints\": %ld, \"checkpoints_written\": %ld, \"first_problem\": \"%s\"}\n",
              calls, wall, sim_time - sim_start, calls / wall, late_ticks, failed_calls, valid_sent, valid_accepted,
              invalid_sent, refused_with_reason, kinds.c_str(), measures, valid_readings, checkpoints,
              checkpoints_written, json_escape(first_problem).c_str());
  std::fflush(stdout);
  return 0;
}
