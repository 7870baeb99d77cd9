// Reading YAML for the scenario and sweep loaders: the text check before parsing, one number
// parser, one flag parser, and Section, a mapping read key by key that refuses keys it was not
// built with (with a did-you-mean). Every message is "<key path>: <rule> (got <value>)".
#pragma once

#include <ntrailer/io/scenario.hpp>

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace ntrailer::detail {

/// Refuses, before parsing, what is not a scenario text: binary data, bytes that are not UTF-8,
/// and flow collections nested beyond kMaxScenarioDepth.
void check_scenario_text(const std::string& text, const std::string& source);

/// How a node is shown after "got": the scalar as written (shortened), else its kind.
std::string shown(const YAML::Node& n);

/// Integral values as integers ("1000000", not "1e+06"), others in their shortest form.
std::string got_number(double v);

[[noreturn]] void fail(const std::string& path, const std::string& rule, const std::string& got);

/// Throws the check's message (with `prefix` before its path) when it failed.
void require(const CheckResult& c, const std::string& prefix = "");

/// The one number parser: a plain decimal as YAML's core schema writes it, finite.
double parse_number(const YAML::Node& n, const std::string& path);

/// The one flag parser: true/True/TRUE/yes/on or false/False/FALSE/no/off.
bool parse_flag(const YAML::Node& n, const std::string& path);

/// "a.b" + "c" -> "a.b.c"; "" + "c" -> "c".
inline std::string child_path(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

/// A mapping of the scenario, read key by key; keys it was not built with are refused.
class Section {
 public:
  Section(const YAML::Node& node, std::string path, std::vector<std::string> allowed);

  bool has(const std::string& key) const { return bool(node_[key]); }
  std::string child_path(const std::string& key) const { return detail::child_path(path_, key); }
  const std::string& path() const noexcept { return path_; }
  const YAML::Node& yaml() const noexcept { return node_; }
  YAML::Node node(const std::string& key) const;
  Section section(const std::string& key, std::vector<std::string> allowed) const {
    return Section(node(key), child_path(key), std::move(allowed));
  }

  double number(const std::string& key) const { return parse_number(node(key), child_path(key)); }
  double number_or(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }
  std::string text(const std::string& key) const;
  std::string text_or(const std::string& key, const std::string& fallback) const {
    return has(key) ? text(key) : fallback;
  }
  bool flag_or(const std::string& key, bool fallback) const {
    return has(key) ? parse_flag(node(key), child_path(key)) : fallback;
  }
  std::vector<double> numbers(const std::string& key) const;

 private:
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> allowed_;
};

/// `text` with each UTF-16 surrogate pair escaped in a double-quoted scalar ("\\ud83d\\ude9c",
/// as JSON writers escape a character beyond U+FFFF) written as the one escape of the character
/// it encodes ("\\U0001F69C"); a lone surrogate is left for the parser to refuse. JSON and
/// YAML 1.2 both define the pair as that character; yaml-cpp 0.7 decodes each half alone.
std::string join_surrogate_escapes(const std::string& text);

/// Parses YAML text that check_scenario_text accepted; syntax errors become ScenarioError with
/// `source:line:column`.
YAML::Node load_yaml(const std::string& text, const std::string& source);

}  // namespace ntrailer::detail
