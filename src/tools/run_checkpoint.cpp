#include "tools/run_checkpoint.h"

#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace tribo {
namespace {

constexpr const char* kMagic = "tribo_run_checkpoint 1";

void put_text(std::ostringstream& out, const char* name, const std::string& text) {
  out << name << ' ' << text.size() << '\n' << text << '\n';
}

void put_numbers(std::ostringstream& out, const char* name, const std::vector<double>& values) {
  out << name << ' ' << values.size();
  char buf[32];
  for (double v : values) {
    std::snprintf(buf, sizeof buf, " %.17g", v);
    out << buf;
  }
  out << '\n';
}

class Reader {
 public:
  Reader(const std::string& text, const std::string& name) : text_(text), name_(name) {}
  std::string line() {
    const std::size_t end = text_.find('\n', at_);
    if (end == std::string::npos) fail("cut short");
    std::string l = text_.substr(at_, end - at_);
    at_ = end + 1;
    return l;
  }
  std::size_t count_after(const std::string& l, const char* name) {
    std::istringstream words(l);
    std::string got;
    long long n = -1;
    if (!(words >> got >> n) || got != name || n < 0) fail(std::string("expected '") + name + " <count>', found '" + l + "'");
    return static_cast<std::size_t>(n);
  }
  std::string text(const char* name) {
    const std::size_t n = count_after(line(), name);
    if (at_ + n + 1 > text_.size() || text_[at_ + n] != '\n') fail(std::string("record '") + name + "' is cut short");
    std::string t = text_.substr(at_, n);
    at_ += n + 1;
    return t;
  }
  std::vector<double> numbers(const char* name, std::size_t expected = SIZE_MAX) {
    const std::string l = line();
    const std::size_t n = count_after(l, name);
    if (expected != SIZE_MAX && n != expected)
      fail(std::string("record '") + name + "' has " + std::to_string(n) + " values, expected " + std::to_string(expected));
    std::istringstream words(l);
    std::string skip;
    words >> skip >> skip;
    std::vector<double> v;
    for (std::size_t k = 0; k < n; ++k) {
      std::string word;
      if (!(words >> word)) fail(std::string("record '") + name + "' is cut short");
      try {
        v.push_back(std::stod(word));
      } catch (const std::exception&) {
        fail(std::string("record '") + name + "' holds '" + word + "', not a number");
      }
    }
    return v;
  }
  std::string rest() const { return text_.substr(at_); }
  [[noreturn]] void fail(const std::string& why) const {
    throw std::runtime_error(name_ + ": not a whole tribo_run checkpoint: " + why);
  }

 private:
  const std::string& text_;
  const std::string& name_;
  std::size_t at_ = 0;
};

}  // namespace

std::string run_checkpoint_text(const RunCheckpoint& run, const DemSystem& system) {
  std::ostringstream out;
  out << kMagic << '\n';
  put_text(out, "rig_name", run.rig_name);
  put_text(out, "rig_yaml", run.rig_yaml);
  put_text(out, "charging_name", run.charging_name);
  put_text(out, "charging_yaml", run.charging_yaml);
  out << "overrides " << run.overrides.size() << '\n';
  for (const Override& o : run.overrides) {
    put_text(out, "key", o.key);
    put_text(out, "value", o.value);
  }
  const RunProgress& p = run.progress;
  put_numbers(out, "progress",
              {double(p.step), double(p.bags), double(p.beads), p.settle.settled ? 1.0 : 0.0, p.settle.duration,
               p.settle.rms_speed, double(p.settle.steps), p.settled.mean, p.settled.p95, p.settled.max,
               p.height_sum.mean, p.height_sum.p95, p.height_sum.max, double(p.height_samples), double(p.messages),
               p.wall_seconds});
  put_numbers(out, "collision_window", p.window);
  system.save(out);
  return out.str();
}

RunCheckpoint parse_run_checkpoint(const std::string& text, const std::string& name, std::string& state) {
  Reader in(text, name);
  if (in.line() != kMagic) in.fail("the first line is not '" + std::string(kMagic) + "'");
  RunCheckpoint run;
  run.rig_name = in.text("rig_name");
  run.rig_yaml = in.text("rig_yaml");
  run.charging_name = in.text("charging_name");
  run.charging_yaml = in.text("charging_yaml");
  const std::size_t overrides = in.count_after(in.line(), "overrides");
  if (overrides > 10000) in.fail("more than 10000 overrides");
  for (std::size_t k = 0; k < overrides; ++k) {
    Override o;
    o.key = in.text("key");
    o.value = in.text("value");
    run.overrides.push_back(o);
  }
  const std::vector<double> v = in.numbers("progress", 16);
  for (double x : v)
    if (!(x == x)) in.fail("a progress value is NaN");
  RunProgress& p = run.progress;
  p.step = static_cast<std::uint64_t>(v[0]);
  p.bags = static_cast<int>(v[1]);
  p.beads = static_cast<int>(v[2]);
  p.settle.settled = v[3] != 0;
  p.settle.duration = v[4];
  p.settle.rms_speed = v[5];
  p.settle.steps = static_cast<std::uint64_t>(v[6]);
  p.settled = {v[7], v[8], v[9]};
  p.height_sum = {v[10], v[11], v[12]};
  p.height_samples = static_cast<std::uint64_t>(v[13]);
  p.messages = static_cast<std::uint64_t>(v[14]);
  p.wall_seconds = v[15];
  if (v[0] < 0 || v[1] < 1 || v[1] > 1e6 || v[2] < 0) in.fail("the progress record is out of range");
  p.window = in.numbers("collision_window");
  state = in.rest();
  return run;
}

}  // namespace tribo
