// The headless runner's promises: the rig topics in the bag, the same seed gives the same bag, a
// refused configuration exits non-zero with its message, and Ctrl-C leaves a readable bag. Also the
// snapshot tool's, and tribo_collide's (the per-collision comparison with LAMMPS); the C++ tools'
// command lines.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <tribo_rig/BedCharge.h>
#include <tribo_rig/CollisionStats.h>
#include <tribo_rig/ParticleStates.h>
#include <tribo_rig/ShakerState.h>

#include "core/config_schema.h"

namespace {

// the work directories made below, removed when the test program ends (what a failing test found is in
// its messages)
struct WorkDirs {
  std::vector<std::string> made;
  ~WorkDirs() {
    for (const std::string& d : made) std::system(("rm -rf '" + d + "'").c_str());
  }
};
WorkDirs work_dirs;

std::string temp_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "tribo_runner_" + name + "_" + std::to_string(getpid());
  std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
  work_dirs.made.push_back(d);
  return d;
}

// Runs `binary` with `args`; returns the exit status and fills `output` (stdout + stderr).
int run_binary(const std::string& binary, const std::string& args, std::string* output = nullptr) {
  const std::string cmd = binary + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string text;
  char buf[4096];
  while (std::size_t n = fread(buf, 1, sizeof buf, p)) text.append(buf, n);
  const int status = pclose(p);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int run(const std::string& args, std::string* output = nullptr) { return run_binary(TRIBO_RUN_BIN, args, output); }

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

const char* kShort = "--duration 0.05 --set bed.settle_time_max=0.2 --quiet";

TEST(RunnerTest, BagHoldsTheRigTopicsAtTheirRates) {
  const std::string dir = temp_dir("topics");
  ASSERT_EQ(run(std::string(kShort) + " --out " + dir), 0);
  rosbag::Bag bag(dir + "/run.bag");
  rosbag::View states(bag, rosbag::TopicQuery("particles/states"));
  rosbag::View shaker(bag, rosbag::TopicQuery("shaker/state"));
  // 0.05 s at 50 Hz and 1 kHz, both including t = 0
  EXPECT_EQ(states.size(), 3u);
  EXPECT_EQ(shaker.size(), 51u);
  for (const rosbag::MessageInstance& m : states) {
    auto msg = m.instantiate<tribo_rig::ParticleStates>();
    ASSERT_TRUE(msg);
    EXPECT_EQ(msg->position.size(), 95u);
    EXPECT_EQ(msg->header.frame_id, "rig");
  }
  double last_displacement = 0;
  for (const rosbag::MessageInstance& m : shaker) {
    auto msg = m.instantiate<tribo_rig::ShakerState>();
    ASSERT_TRUE(msg);
    EXPECT_NEAR(msg->displacement, 1.5e-3 * std::sin(2 * M_PI * 20 * msg->header.stamp.toSec()), 1e-12);
    last_displacement = msg->displacement;
  }
  EXPECT_NE(last_displacement, 0.0);
  const std::string summary = slurp(dir + "/summary.yaml");
  EXPECT_NE(summary.find("beads: 95"), std::string::npos) << summary;
}

TEST(RunnerTest, ChargingRunRecordsBedChargeAndCollisionStats) {
  // 0.3 s, bed/charge at 100 Hz (t = 0 included), collisions/stats at 10 Hz over a 0.2 s window (from
  // the second snapshot on); the charge balance holds in every bed/charge message
  const std::string dir = temp_dir("charging");
  ASSERT_EQ(run("--duration 0.3 --set bed.settle_time_max=0.2 --quiet --charging " + std::string(TRIBO_SOURCE_DIR) +
                    "/config/charging.yaml --set output.collision_window=0.2 --out " + dir),
            0);
  rosbag::Bag bag(dir + "/run.bag");
  rosbag::View charge(bag, rosbag::TopicQuery("bed/charge"));
  rosbag::View stats(bag, rosbag::TopicQuery("collisions/stats"));
  EXPECT_EQ(charge.size(), 31u);
  EXPECT_EQ(stats.size(), 3u);
  double last_q = 0;
  for (const rosbag::MessageInstance& m : charge) {
    auto msg = m.instantiate<tribo_rig::BedCharge>();
    ASSERT_TRUE(msg);
    const double walls = msg->plate_charge + msg->side_wall_charge + msg->lid_charge;
    EXPECT_NEAR(msg->bead_charge + walls, 0.0, 1e-12 * std::max(1e-15, std::abs(msg->bead_charge)));
    EXPECT_EQ(msg->bead_count, 95u);
    last_q = msg->bead_charge;
  }
  EXPECT_GT(last_q, 0.0) << "glass beads on PP charge positive";
  std::vector<double> windows;
  for (const rosbag::MessageInstance& m : stats) {
    auto msg = m.instantiate<tribo_rig::CollisionStats>();
    ASSERT_TRUE(msg);
    windows.push_back(msg->window);
    EXPECT_GT(msg->bead_plate.count, 0u);
    EXPECT_NEAR(msg->bead_plate.rate, msg->bead_plate.count / msg->window, 1e-9 * msg->bead_plate.rate);
    EXPECT_GT(msg->bead_plate.mean_impact_speed, 0.0);
    EXPECT_GT(msg->bead_plate.charge_transferred, 0.0);
  }
  ASSERT_EQ(windows.size(), 3u);
  EXPECT_NEAR(windows[0], 0.1, 1e-9);  // grows to the configured window, then stays
  EXPECT_NEAR(windows[1], 0.2, 1e-9);
  EXPECT_NEAR(windows[2], 0.2, 1e-9);
}

TEST(RunnerTest, SameSeedGivesAnIdenticalBag) {
  const std::string a = temp_dir("seed_a"), b = temp_dir("seed_b"), c = temp_dir("seed_c");
  ASSERT_EQ(run(std::string(kShort) + " --seed 5 --bag " + a + "/run.bag"), 0);
  ASSERT_EQ(run(std::string(kShort) + " --seed 5 --bag " + b + "/run.bag"), 0);
  ASSERT_EQ(run(std::string(kShort) + " --seed 6 --bag " + c + "/run.bag"), 0);
  const std::string bag_a = slurp(a + "/run.bag");
  EXPECT_GT(bag_a.size(), 10000u);
  EXPECT_TRUE(bag_a == slurp(b + "/run.bag")) << "same seed, different bags";
  EXPECT_FALSE(bag_a == slurp(c + "/run.bag")) << "another seed should give another bag";
}

TEST(RunnerTest, RefusedConfigurationExitsNonZeroWithItsMessage) {
  std::string out;
  EXPECT_EQ(run("--set shaker.amplitude=0.01 --quiet", &out), 1);
  EXPECT_NE(out.find("shaker.amplitude = 0.01"), std::string::npos) << out;
  EXPECT_EQ(run("--bed-mass lots --quiet", &out), 1);
  EXPECT_NE(out.find("bed.mass = lots"), std::string::npos) << out;
  EXPECT_EQ(run("--no-such-option", &out), 2);
  EXPECT_NE(out.find("unknown option"), std::string::npos) << out;
}

TEST(RunnerTest, HelpConfigListsEveryKey) {
  std::string out;
  ASSERT_EQ(run("--help-config", &out), 0) << out;
  EXPECT_EQ(out, tribo::config_help()) << "tribo_run --help-config should print the schema's listing";
  EXPECT_NE(out.find("charging.tunnelling_distance: float, default 1.76e-07 m"), std::string::npos) << out;
}

// tribo_run, tribo_bench and tribo_collide read their command lines alike (tools/cli.h)
TEST(CommandLineTest, SetWithoutEqualsOrWithoutKeyIsRefusedByEveryTool) {
  for (const char* binary : {TRIBO_RUN_BIN, TRIBO_BENCH_BIN, TRIBO_COLLIDE_BIN})
    for (const std::string text : {"shaker.amplitude", "=0.001"}) {
      std::string out;
      EXPECT_EQ(run_binary(binary, "--set " + text, &out), 2) << binary << " --set " << text << ": " << out;
      EXPECT_NE(out.find("--set takes KEY=VALUE with a non-empty KEY"), std::string::npos) << out;
      EXPECT_NE(out.find("got '" + text + "'"), std::string::npos) << out;
    }
}

TEST(CommandLineTest, OptionWithoutItsValueIsRefused) {
  std::string out;
  EXPECT_EQ(run_binary(TRIBO_RUN_BIN, "--quiet --config", &out), 2);
  EXPECT_NE(out.find("tribo_run: --config needs a value"), std::string::npos) << out;
  EXPECT_EQ(run_binary(TRIBO_BENCH_BIN, "--warm", &out), 2);
  EXPECT_NE(out.find("tribo_bench: --warm needs a value"), std::string::npos) << out;
  EXPECT_EQ(run_binary(TRIBO_COLLIDE_BIN, "--constants --steps", &out), 2);
  EXPECT_NE(out.find("tribo_collide: --steps needs a value"), std::string::npos) << out;
}

TEST(RunnerTest, InterruptedRunLeavesAReadableBag) {
  const std::string dir = temp_dir("sigint");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(TRIBO_RUN_BIN, TRIBO_RUN_BIN, "--duration", "100", "--quiet", "--set", "bed.settle_time_max=0.2",
          "--out", dir.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // wait until the bag holds some vibration, then interrupt as Ctrl-C does
  const std::string bag_path = dir + "/run.bag";
  for (int i = 0; i < 600 && slurp(bag_path).size() < 2000000; ++i) usleep(100000);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  rosbag::Bag bag(bag_path);  // throws if the bag was not closed properly
  rosbag::View all(bag);
  EXPECT_GT(all.size(), 10u);
  EXPECT_NE(slurp(dir + "/summary.yaml").find("interrupted: true"), std::string::npos);
  // and a final checkpoint of where it stopped, to go on from
  EXPECT_EQ(slurp(dir + "/checkpoint").rfind("tribo_run_checkpoint 1\n", 0), 0u);
}

TEST(RunnerTest, NanInOneBeadStopsTheRunNamingItWithTheStateBefore) {
  // a guard stops the run at the step the NaN appears: that bead named, exit 1, the bag readable, the
  // summary saying why, and a checkpoint of the state one step before (whole, and finite)
  const std::string dir = temp_dir("fault");
  std::string out;
  EXPECT_EQ(run("--duration 0.1 --set bed.settle_time_max=0.2 --set charging.enabled=true --quiet --inject-nan 3000:11 "
                "--out " + dir, &out), 1);
  EXPECT_NE(out.find("non-finite state: bead 11 "), std::string::npos) << out;
  EXPECT_NE(out.find("x is nan"), std::string::npos) << out;
  rosbag::Bag bag(dir + "/run.bag");  // throws if the bag was not closed properly
  rosbag::View all(bag);
  EXPECT_GE(all.size(), 6u) << "t = 0 and shaker/state every ms up to the fault at 3 ms";
  const std::string summary = slurp(dir + "/summary.yaml");
  EXPECT_NE(summary.find("interrupted: true"), std::string::npos);
  EXPECT_NE(summary.find("fault: \"non-finite state: bead 11"), std::string::npos) << summary;
  const std::string checkpoint = slurp(dir + "/checkpoint.before_fault");
  ASSERT_EQ(checkpoint.rfind("tribo_rig_checkpoint", 0), 0u) << "no checkpoint of the state before";
  EXPECT_NE(checkpoint.find("\nend\n"), std::string::npos) << "the checkpoint is cut short";
  EXPECT_EQ(checkpoint.find("nan"), std::string::npos) << "the state before the fault should be finite";
  // a run without the NaN passes the same steps without a fault
  EXPECT_EQ(run("--duration 0.001 --set bed.settle_time_max=0.2 --set charging.enabled=true --quiet --out " + dir +
                "/clean", &out), 0) << out;
}
// The last particles/states message of a bag, as bytes.
std::string last_states(const std::string& bag_path) {
  rosbag::Bag bag(bag_path);
  rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{"particles/states"}));
  std::string bytes;
  for (const rosbag::MessageInstance& m : view) {
    bytes.resize(m.size());
    ros::serialization::OStream stream(reinterpret_cast<uint8_t*>(&bytes[0]), bytes.size());
    m.write(stream);
  }
  return bytes;
}

// tribo_run with `args` (a shell's words) started in the background, as the process itself (exec), so that
// a signal to the returned pid reaches it; -1 if it cannot be started
pid_t start_run(const std::string& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", (std::string("exec ") + TRIBO_RUN_BIN + " " + args).c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

TEST(RunnerTest, RunKilledAtRandomMomentsAndResumedEndsInTheUninterruptedState) {
  // kill -9 at seeded random moments, then resume from the last whole checkpoint (or start again when
  // the kill came before the first): mechanics end bit for bit where the uninterrupted run ends
  const std::string dir = temp_dir("kill");
  const std::string run_args = "--duration 3 --seed 4 --set charging.enabled=false --set bed.settle_time_max=0.2 "
                               "--checkpoint-every 0.1 --quiet";
  const auto started = std::chrono::steady_clock::now();
  ASSERT_EQ(run(run_args + " --out " + dir + "/whole"), 0);
  const int whole_ms = static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - started).count());
  const std::string whole = last_states(dir + "/whole/run.bag");
  ASSERT_FALSE(whole.empty());
  // the kills' moments scale with this machine's speed: each attempt runs at most a sixth of the whole run's
  // wall time, so that four kills come before its end (a faster core finished the run between kills)
  const int window_ms = std::max(100, whole_ms / 6);
  std::srand(20261215);
  const std::string out = dir + "/killed";
  int kills = 0, resumes = 0;
  for (int attempt = 0; attempt < 40; ++attempt) {
    const std::string checkpoint = std::ifstream(out + "/checkpoint").good()            ? out + "/checkpoint"
                                   : std::ifstream(out + "/checkpoint.previous").good() ? out + "/checkpoint.previous"
                                                                                        : "";
    const std::string args = checkpoint.empty() ? run_args + " --out " + out : "--resume " + checkpoint + " --quiet";
    resumes += !checkpoint.empty();
    const pid_t pid = start_run(args + " >/dev/null 2>&1");
    ASSERT_GE(pid, 0);
    // a random moment: from 50 ms to 50 ms + window_ms of wall time (settling, vibrating, writing a
    // checkpoint); the last kill, if none has yet come after a checkpoint, 0–0.3 s after the first one is
    // written (on a slow or loaded machine the window may not reach it)
    int status = 0;
    bool ended = false;
    auto wait_for = [&](int ms, bool until_checkpoint) {
      for (int waited = 0; waited < ms && !ended; waited += 10) {
        if (until_checkpoint && std::ifstream(out + "/checkpoint").good()) return;
        ended = waitpid(pid, &status, WNOHANG) == pid;
        if (!ended) usleep(10000);
      }
    };
    const bool after_checkpoint = kills == 3 && resumes == 0;
    if (after_checkpoint) wait_for(100000, true);
    wait_for(kills >= 4 ? 100000 : after_checkpoint ? std::rand() % 300 : 50 + std::rand() % window_ms, false);
    if (!ended) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ++kills;
      continue;
    }
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0);
    break;
  }
  EXPECT_GE(kills, 4);
  EXPECT_GE(resumes, 1) << "no kill came after a checkpoint";
  // the last part holds the end of the run
  std::string last_bag = out + "/run.bag";
  for (int part = 2; std::ifstream(out + "/run_" + std::to_string(part) + ".bag").good(); ++part)
    last_bag = out + "/run_" + std::to_string(part) + ".bag";
  EXPECT_EQ(last_states(last_bag), whole) << "the resumed run does not end where the uninterrupted one does";
  const std::string summary = slurp(out + "/summary.yaml");
  for (const char* key : {"height_mean:", "height_p95:", "height_max:", "specific_charge_final:"}) {
    auto line = [&](const std::string& text) { return text.substr(text.find(key), text.find('\n', text.find(key)) - text.find(key)); };
    EXPECT_EQ(line(summary), line(slurp(dir + "/whole/summary.yaml")));
  }
}

TEST(RunnerTest, ABlockSteppedRunResumesBitForBitFromItsCheckpointAndFromCtrlC) {
  // the block stepper's checkpoints fall between its plans (100 001 steps are no whole number of its
  // 64-step plans), and Ctrl-C lets the plan under way end before the run stops: resumed from either, the
  // mechanics end bit for bit where the uninterrupted run ends
  const std::string dir = temp_dir("block_resume");
  const std::string run_args = "--duration 10 --seed 4 --set charging.enabled=false --set bed.settle_time_max=0.2 "
                               "--set integration.stepper=block --checkpoint-every 0.100001 --quiet";
  ASSERT_EQ(run(run_args + " --out " + dir + "/whole"), 0);
  const std::string whole = last_states(dir + "/whole/run.bag");
  ASSERT_FALSE(whole.empty());
  // the last periodic checkpoint (near 9.9 s), resumed in a copy of the run's directory
  ASSERT_EQ(std::system(("cp -r '" + dir + "/whole' '" + dir + "/periodic'").c_str()), 0);
  ASSERT_EQ(run("--resume " + dir + "/periodic/checkpoint --quiet"), 0);
  EXPECT_EQ(last_states(dir + "/periodic/run_2.bag"), whole) << "resumed from a periodic checkpoint";

  const std::string out = dir + "/stopped";
  const pid_t pid = start_run(run_args + " --out " + out);
  ASSERT_GE(pid, 0);
  for (int i = 0; i < 6000 && slurp(out + "/run.bag").size() < 2000000; ++i) usleep(10000);
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 130) << "the run ended before Ctrl-C came";
  ASSERT_EQ(run("--resume " + out + "/checkpoint --quiet"), 0);
  EXPECT_EQ(last_states(out + "/run_2.bag"), whole) << "resumed from Ctrl-C's checkpoint";
}

// tribo_snapshot (issue 5): a PNG from a bag at a time, a series, and clear errors.
TEST(SnapshotToolTest, RendersABagAtATimeAndASeries) {
  const std::string dir = temp_dir("snapshot");
  ASSERT_EQ(run(std::string(kShort) + " --duration 0.1 --out " + dir), 0);
  std::string out;
  ASSERT_EQ(run_binary(TRIBO_SNAPSHOT_BIN, "--bag " + dir + "/run.bag --time 0.04 --width 320 --height 200 --out " +
                                               dir + "/one.png", &out), 0) << out;
  EXPECT_EQ(slurp(dir + "/one.png").substr(1, 3), "PNG");
  EXPECT_NE(out.find("t = 0.040 s"), std::string::npos) << out;
  ASSERT_EQ(run_binary(TRIBO_SNAPSHOT_BIN, "--bag " + dir + "/run.bag --every 0.05 --width 160 --height 120 --out " +
                                               dir + "/series", &out), 0) << out;
  for (const char* name : {"snapshot_0000.png", "snapshot_0001.png", "snapshot_0002.png"})
    EXPECT_EQ(slurp(dir + "/series/" + name).substr(1, 3), "PNG") << name;
  EXPECT_TRUE(slurp(dir + "/series/snapshot_0003.png").empty()) << "0, 0.05, 0.1 s: three frames";
}

TEST(SnapshotToolTest, BagWithoutStatesOrTimeOutsideTheBagIsRefused) {
  const std::string dir = temp_dir("snapshot_errors");
  ASSERT_EQ(run(std::string(kShort) + " --set output.particle_states_rate=0 --out " + dir + "/instruments"), 0);
  std::string out;
  EXPECT_EQ(run_binary(TRIBO_SNAPSHOT_BIN, "--bag " + dir + "/instruments/run.bag --out " + dir + "/x.png", &out), 1);
  EXPECT_NE(out.find("has no particles/states"), std::string::npos) << out;
  ASSERT_EQ(run(std::string(kShort) + " --out " + dir + "/sim"), 0);
  EXPECT_EQ(run_binary(TRIBO_SNAPSHOT_BIN, "--bag " + dir + "/sim/run.bag --time 3 --out " + dir + "/x.png", &out), 1);
  EXPECT_NE(out.find("--time 3 s is outside the bag's particles/states, 0 to 0.04 s"), std::string::npos) << out;
  EXPECT_EQ(run_binary(TRIBO_SNAPSHOT_BIN, "--bag " + dir + "/none.bag", &out), 1);
  EXPECT_NE(out.find("cannot read the bag"), std::string::npos) << out;
  EXPECT_EQ(run_binary(TRIBO_SNAPSHOT_BIN, "--bag " + dir + "/sim/run.bag --camera fisheye", &out), 2);
  EXPECT_NE(out.find("allowed: side, oblique, top"), std::string::npos) << out;
  EXPECT_TRUE(slurp(dir + "/x.png").empty());
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string lammps_data(const std::string& atoms, const std::string& velocities) {
  return "test\n\n1 atoms\n1 atom types\n-0.03 0.03 xlo xhi\n-0.03 0.03 ylo yhi\n-0.005 0.06 zlo zhi\n\n"
         "Atoms # sphere\n\n" + atoms + "\n\nVelocities\n\n" + velocities + "\n";
}

// A bead in free flight under gravity: velocity Verlet is exact for a constant force, so the state
// tribo_collide prints after n steps is z0 + v t − g t²/2, v − g t (t = n dt), read from the data file.
TEST(CollideToolTest, RunsTheDataFilesStateAndPrintsIt) {
  const std::string dir = temp_dir("collide");
  write_file(dir + "/flight.data", lammps_data("1 1 0.002 2500 0.001 -0.002 0.01", "1 0.1 0.2 0.3 5 6 7"));
  std::string out;
  ASSERT_EQ(run_binary(TRIBO_COLLIDE_BIN, "--data " + dir + "/flight.data --steps 1000 --every 500 --set "
                       "shaker.enabled=false", &out), 0) << out;
  std::istringstream lines(out);
  std::string line, last;
  int rows = 0;
  while (std::getline(lines, line)) { ++rows; last = line; }
  EXPECT_EQ(rows, 3) << "steps 0, 500 and 1000";
  std::istringstream row(last);
  long step = 0, id = 0;
  double s[9];
  row >> step >> id;
  for (double& v : s) row >> v;
  ASSERT_TRUE(row) << last;
  const double t = 1000 * 1e-6, g = 9.81;
  EXPECT_EQ(step, 1000);
  EXPECT_EQ(id, 1);
  EXPECT_NEAR(s[0], 0.001 + 0.1 * t, 1e-15);
  EXPECT_NEAR(s[1], -0.002 + 0.2 * t, 1e-15);
  EXPECT_NEAR(s[2], 0.01 + 0.3 * t - 0.5 * g * t * t, 1e-15);
  EXPECT_NEAR(s[5], 0.3 - g * t, 1e-12);
  EXPECT_DOUBLE_EQ(s[6], 5);
  EXPECT_DOUBLE_EQ(s[8], 7);
}

TEST(CollideToolTest, MalformedDataOrOtherBeadsAreRefusedWithTheLine) {
  const std::string dir = temp_dir("collide_errors");
  std::string out;
  write_file(dir + "/short.data", lammps_data("1 1 0.002 2500 0.001 -0.002", "1 0 0 0 0 0 0"));
  EXPECT_EQ(run_binary(TRIBO_COLLIDE_BIN, "--data " + dir + "/short.data --steps 1", &out), 1);
  EXPECT_NE(out.find("short.data:11: an Atoms line needs: id type diameter density x y z"), std::string::npos) << out;
  write_file(dir + "/big.data", lammps_data("1 1 0.004 2500 0 0 0.01", "1 0 0 0 0 0 0"));
  EXPECT_EQ(run_binary(TRIBO_COLLIDE_BIN, "--data " + dir + "/big.data --steps 1", &out), 1);
  EXPECT_NE(out.find("atom 1 has diameter 0.004 m"), std::string::npos) << out;
  EXPECT_NE(out.find("allowed: the configuration's bead.diameter 0.002 m"), std::string::npos) << out;
  EXPECT_EQ(run_binary(TRIBO_COLLIDE_BIN, "--data " + dir + "/none.data --steps 1", &out), 1);
  EXPECT_NE(out.find("none.data: cannot be read"), std::string::npos) << out;
  EXPECT_EQ(run_binary(TRIBO_COLLIDE_BIN, "--steps 1", &out), 2);
  EXPECT_NE(out.find("--data and --steps (>= 0) are required"), std::string::npos) << out;
}

}  // namespace
