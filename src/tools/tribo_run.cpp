// tribo_run: the headless runner. One process, no ROS master: builds the bed, settles it, vibrates it
// and writes the rig topics to a bag, with a progress line; Ctrl-C ends the run with a readable bag.
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <stdexcept>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "core/config_schema.h"
#include "tools/cli.h"
#include "tools/experiment.h"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

const char* kUsage =
    "usage: tribo_run [options]\n"
    "  --config FILE     rig configuration (default: <package>/config/rig.yaml)\n"
    "  --charging FILE   charging configuration (default: <package>/config/charging.yaml)\n"
    "  --bed-mass KG     bed mass in kg (1 g = 0.001; rig.yaml bed.mass)\n"
    "  --duration S      seconds of vibration after settling (rig.yaml run.duration)\n"
    "  --seed N          seed of the random bed (rig.yaml bed.seed)\n"
    "  --set KEY=VALUE   any other rig.yaml key, e.g. --set shaker.amplitude=0.001, or charging.KEY\n"
    "  --out DIR         write DIR/run.bag and DIR/summary.yaml (the directory is made)\n"
    "  --bag FILE        write the bag here instead (summary beside it)\n"
    "  --lz4             LZ4-compress the bag (rig.yaml output.compression)\n"
    "  --quiet           no progress lines\n"
    "  --checkpoint-every S  a checkpoint of the run every S s of sim time (default 10; 0: none), to\n"
    "                    DIR/checkpoint (the one before kept as checkpoint.previous), and at Ctrl-C/SIGTERM\n"
    "                    (block stepper: at the end of the plan under way, at most integration.block_steps steps on)\n"
    "  --resume FILE     go on from a checkpoint to the run's configured duration, into the next bag\n"
    "                    (DIR/run_2.bag, ...; the configuration is the checkpoint's, so no --config/--set)\n"
    "  --help-config     every configuration key: type, default, unit, allowed values, meaning\n"
    "  --inject-nan STEP:BEAD  (a test of the step guards) bead BEAD's vx becomes NaN before vibration step STEP\n"
    "A step guard stops a run whose state goes wrong (a NaN, a bead out of the box, an overlap over 5% of d)\n"
    "with one diagnostic, the bag closed, checkpoint.before_fault beside it, and exit status 1.\n";

}  // namespace

int main(int argc, char** argv) {
  const std::string package = TRIBO_SOURCE_DIR;
  std::string rig_file = package + "/config/rig.yaml";
  std::string charging_file = package + "/config/charging.yaml";
  std::string out_dir, bag_path;
  bool quiet = false;
  unsigned long long inject_step = 0;
  int inject_bead = 0;
  double checkpoint_every = 10;  // s of sim time
  std::string resume_path;
  bool configured = false;  // --config, --charging, --set & co. given (refused with --resume)
  std::vector<tribo::Override> overrides;
  tribo::cli::Args args(argc, argv, "tribo_run", kUsage);
  while (args.next()) {
    const std::string& arg = args.option();
    if (arg == "--help" || arg == "-h") { std::fputs(kUsage, stdout); return 0; }
    else if (arg == "--help-config") { std::fputs(tribo::config_help().c_str(), stdout); return 0; }
    else if (arg == "--config") rig_file = args.value(), configured = true;
    else if (arg == "--charging") charging_file = args.value(), configured = true;
    else if (arg == "--bed-mass") overrides.push_back({"bed.mass", args.value()}), configured = true;
    else if (arg == "--duration") overrides.push_back({"run.duration", args.value()}), configured = true;
    else if (arg == "--seed") overrides.push_back({"bed.seed", args.value()}), configured = true;
    else if (arg == "--lz4") overrides.push_back({"output.compression", "lz4"}), configured = true;
    else if (arg == "--set") overrides.push_back(args.override_value()), configured = true;
    else if (arg == "--resume") resume_path = args.value();
    else if (arg == "--checkpoint-every") {
      const std::string v = args.value();
      char* end = nullptr;
      checkpoint_every = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end || !std::isfinite(checkpoint_every) || checkpoint_every < 0)
        args.refuse("--checkpoint-every takes seconds of sim time, 0 or more (0: no periodic checkpoint), got '" + v + "'");
    }
    else if (arg == "--out") out_dir = args.value();
    else if (arg == "--bag") bag_path = args.value();
    else if (arg == "--quiet") quiet = true;
    else if (arg == "--inject-nan") {  // a test of the step guards: STEP:BEAD
      const std::string v = args.value();
      if (std::sscanf(v.c_str(), "%llu:%d", &inject_step, &inject_bead) != 2 || inject_step == 0 || inject_bead < 0)
        args.refuse("--inject-nan takes STEP:BEAD (step >= 1, bead >= 0), got '" + v + "'");
    }
    else args.refuse("unknown option '" + arg + "'");
  }

  tribo::RunOptions options;
  options.inject_nan_step = inject_step;
  options.inject_nan_bead = inject_bead;
  options.checkpoint_every = checkpoint_every;
  if (!resume_path.empty() && configured)
    args.refuse("--resume takes the configuration from the checkpoint: drop --config, --charging, --set, "
                "--bed-mass, --duration, --seed and --lz4");
  try {
    if (resume_path.empty()) {
      options.checkpoint.rig_name = rig_file;
      options.checkpoint.rig_yaml = read_text(rig_file);
      options.checkpoint.charging_name = charging_file;
      options.checkpoint.charging_yaml = charging_file.empty() ? "" : read_text(charging_file);
      options.checkpoint.overrides = overrides;
      options.config = tribo::load_config(rig_file, charging_file, overrides);
    } else {
      options.checkpoint = tribo::parse_run_checkpoint(read_text(resume_path), resume_path, options.resume_state);
      const tribo::RunCheckpoint& c = options.checkpoint;
      options.config = tribo::load_config_trees(YAML::Load(c.rig_yaml), c.rig_name + " (as kept in " + resume_path + ")",
                                                c.charging_yaml.empty() ? YAML::Node() : YAML::Load(c.charging_yaml),
                                                c.charging_name + " (as kept in " + resume_path + ")", c.overrides);
      if (out_dir.empty() && bag_path.empty()) {
        const auto slash = resume_path.rfind('/');
        out_dir = slash == std::string::npos ? std::string(".") : resume_path.substr(0, slash);
      }
    }
    const std::string warnings = tribo::validate(options.config);
    if (!warnings.empty() && !quiet) std::fputs(warnings.c_str(), stderr);
  } catch (const tribo::ConfigError& e) {
    std::fprintf(stderr, "tribo_run: configuration refused: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {  // an unreadable file, a malformed checkpoint
    std::fprintf(stderr, "tribo_run: %s\n", e.what());
    return 1;
  }

  std::string summary_path;
  if (bag_path.empty() && !out_dir.empty()) {
    std::error_code error;
    std::filesystem::create_directories(out_dir, error);
    if (error) {
      std::fprintf(stderr, "tribo_run: cannot make the output directory %s: %s\n", out_dir.c_str(),
                   error.message().c_str());
      return 1;
    }
    bag_path = out_dir + "/run.bag";
    // a resumed run goes into the next bag of the run: run_2.bag, run_3.bag, ... (never over one)
    for (int part = options.checkpoint.progress.bags + 1; !resume_path.empty(); ++part) {
      bag_path = out_dir + "/run_" + std::to_string(part) + ".bag";
      if (!std::filesystem::exists(bag_path)) break;
    }
  }
  if (!bag_path.empty()) {
    const auto slash = bag_path.rfind('/');
    const std::string directory = slash == std::string::npos ? std::string(".") : bag_path.substr(0, slash);
    summary_path = directory + "/summary.yaml";
    options.fault_checkpoint = directory + "/checkpoint.before_fault";
    options.checkpoint_path = directory + "/checkpoint";
  }
  options.bag_path = bag_path;
  options.progress = !quiet;
  options.stop = &g_stop;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  tribo::RunResult result;
  try {
    result = tribo::run_experiment(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tribo_run: run failed: %s\n", e.what());
    return 1;
  }
  if (!result.fault.empty()) {
    std::fprintf(stderr, "tribo_run: stopped by a guard: %s\n", result.fault.c_str());
    if (!result.fault_checkpoint.empty())
      std::fprintf(stderr, "tribo_run: the state one step before: %s\n", result.fault_checkpoint.c_str());
  }
  const std::string summary = tribo::summary_yaml(options, result);
  if (!summary_path.empty()) {
    std::ofstream(summary_path) << summary;
    std::fprintf(stderr, "[tribo_run] %s: bag %s, summary %s%s%s\n",
                 result.interrupted ? "interrupted, bag closed" : "done", bag_path.c_str(), summary_path.c_str(),
                 result.interrupted && !result.checkpoint.empty() ? "; go on with tribo_run --resume " : "",
                 result.interrupted && !result.checkpoint.empty() ? result.checkpoint.c_str() : "");
  } else {
    std::fputs(summary.c_str(), stdout);
  }
  if (!result.fault.empty()) return 1;
  return result.interrupted ? 130 : 0;
}
