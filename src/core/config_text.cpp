// What is generated from the schema (config_schema.cpp): the committed YAML files, the table of
// docs/configuration.md and the command line's listing. ConfigSchemaTest checks that the committed
// files are what these functions write.
#include <algorithm>
#include <set>
#include <stdexcept>

#include "core/config_schema.h"

namespace tribo {
namespace {

const char* kGeneratedNote =
    "# Every key at its default, then: unit, allowed values: meaning. Generated from src/core/config_schema.cpp by\n"
    "# scripts/generate_config_docs: change a default or a range there; to run with other values, use a copy of\n"
    "# this file or --set KEY=VALUE.\n";

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::size_t start = 0, dot;
  while ((dot = path.find('.', start)) != std::string::npos) {
    parts.push_back(path.substr(start, dot - start));
    start = dot + 1;
  }
  parts.push_back(path.substr(start));
  return parts;
}

std::string join_path(const std::vector<std::string>& parts, std::size_t count) {
  std::string path;
  for (std::size_t k = 0; k < count; ++k) path += (k == 0 ? "" : ".") + parts[k];
  return path;
}

std::string section_note(ConfigFile file, const std::string& path) {
  for (const ConfigSection& s : config_sections())
    if (s.file == file && s.path == path) return s.note;
  return "";
}

// "unit, allowed values: meaning"
std::string key_comment(const ConfigKey& k) {
  return (k.unit.empty() ? "" : k.unit + ", ") + k.range_text() + ": " + k.meaning;
}

struct YamlLine {
  std::string text, comment;  // the comment without "# "; empty: none
};

}  // namespace

std::string config_yaml(ConfigFile file) {
  // the lines first, then the comments aligned one column past the longest line
  std::vector<YamlLine> lines;
  std::vector<std::string> open;  // the sections the previous key was in
  std::set<std::string> closed;   // sections left: a key may not come back to one
  for (const ConfigKey& k : config_schema()) {
    if (k.file != file) continue;
    const std::vector<std::string> parts = split_path(k.path);
    const std::size_t depth = parts.size() - 1;
    std::size_t same = 0;
    while (same < open.size() && same < depth && open[same] == parts[same]) ++same;
    for (std::size_t d = same; d < open.size(); ++d) closed.insert(join_path(open, d + 1));
    open.resize(same);
    for (std::size_t d = same; d < depth; ++d) {
      const std::string path = join_path(parts, d + 1);
      if (closed.count(path))
        throw std::logic_error("config schema: " + k.path + " comes back to section " + path + " after others");
      lines.push_back({std::string(2 * d, ' ') + parts[d] + ":", section_note(file, path)});
      open.push_back(parts[d]);
    }
    const std::string indent(2 * depth, ' ');
    if (!k.heading.empty()) lines.push_back({indent + "# " + k.heading, ""});
    lines.push_back({indent + parts.back() + ": " + k.default_text, key_comment(k)});
  }
  std::size_t column = 0;
  for (const YamlLine& l : lines)
    if (!l.comment.empty()) column = std::max(column, l.text.size() + 2);
  std::string out = config_file_header(file) + kGeneratedNote;
  for (const YamlLine& l : lines) {
    out += l.text;
    if (!l.comment.empty()) out += std::string(column - l.text.size(), ' ') + "# " + l.comment;
    out += "\n";
  }
  return out;
}

namespace {

std::string markdown_cell(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out.empty() ? "–" : out;
}

}  // namespace

std::string config_markdown() {
  std::string out = std::string(kGeneratedBegin) +
                    "\n<!-- from src/core/config_schema.cpp: scripts/generate_config_docs rewrites this part -->\n";
  for (ConfigFile file : {ConfigFile::rig, ConfigFile::charging}) {
    out += std::string("\n`") + config_file_name(file) + "`" +
           (file == ConfigFile::charging ? " (on the command line: `--set charging.KEY=VALUE`)" : "") + ":\n\n" +
           "| key | type | default | unit | allowed | meaning |\n|---|---|---|---|---|---|\n";
    for (const ConfigKey& k : config_schema())
      if (k.file == file)
        out += "| " + markdown_cell(k.path) + " | " + k.type_name() + " | " + markdown_cell(k.default_text) + " | " +
               markdown_cell(k.unit) + " | " + markdown_cell(k.range_text()) + " | " + markdown_cell(k.meaning) +
               " |\n";
  }
  return out + "\n" + kGeneratedEnd + "\n";
}

std::string config_help() {
  std::string out =
      "Configuration keys, with type, default, unit and allowed values, then the meaning. Set one on the command\n"
      "line with --set KEY=VALUE; charging.yaml's keys are charging.KEY there.\n";
  for (ConfigFile file : {ConfigFile::rig, ConfigFile::charging}) {
    out += std::string("\n") + config_file_name(file) + ":\n";
    for (const ConfigKey& k : config_schema())
      if (k.file == file)
        out += "  " + k.override_key() + ": " + k.type_name() + ", default " + k.default_text +
               (k.unit.empty() ? "" : " " + k.unit) + ", " + k.range_text() + "\n      " + k.meaning + "\n";
  }
  return out;
}

std::string with_generated_block(const std::string& document, const std::string& block) {
  const std::size_t begin = document.find(kGeneratedBegin);
  const std::size_t end = begin == std::string::npos ? begin : document.find(kGeneratedEnd, begin);
  if (end == std::string::npos)
    throw std::runtime_error(std::string("no '") + kGeneratedBegin + "' followed by '" + kGeneratedEnd + "'");
  std::size_t after = end + std::string(kGeneratedEnd).size();
  if (after < document.size() && document[after] == '\n') ++after;  // the block ends with its own newline
  return document.substr(0, begin) + block + document.substr(after);
}

}  // namespace tribo
