// A new scenario file from a built-in one (`ntrailer new`): a text edit of the built-in's file, so
// that its comments stay, with the two keys that name the run replaced.
#include <ntrailer/core/error.hpp>
#include <ntrailer/io/scenario.hpp>

#include <sstream>
#include <string>

namespace ntrailer {
namespace {

// A YAML double-quoted scalar: backslash and quote escaped, control characters as \xNN.
std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      static const char* hex = "0123456789abcdef";
      q += "\\x";
      q += hex[(c >> 4) & 0xf];
      q += hex[c & 0xf];
    } else {
      q += c;
    }
  }
  return q + "\"";
}

bool starts_with(const std::string& line, const char* key) {
  return line.rfind(key, 0) == 0;
}

}  // namespace

std::string derived_scenario_yaml(const std::string& builtin, const std::string& name) {
  const BuiltinScenario* b = find_builtin_scenario(builtin);
  if (!b)
    throw Error(ErrorKind::invalid_input, "--from",
                "must name a built-in scenario (`ntrailer scenarios` lists them)",
                "'" + builtin + "'");
  if (name.empty())
    throw Error(ErrorKind::invalid_input, "FILE", "must have a file name to name the scenario",
                "''");
  const std::string name_line = "name: " + quoted(name);
  const std::string description_line =
      "description: " + quoted(std::string("derived from ") + b->name + ": " + b->description);
  std::string out = std::string("# Derived from the built-in scenario ") + b->name +
                    " (ntrailer new); the notes below describe " + b->name + ".\n";
  std::istringstream in(b->yaml);
  bool named = false, described = false;
  for (std::string line; std::getline(in, line);) {
    // Top-level keys only: an indented "name:" belongs to another section.
    if (starts_with(line, "name:")) {
      line = name_line, named = true;
      if (!described) line += "\n" + description_line, described = true;
    } else if (starts_with(line, "description:")) {
      if (described) continue;
      line = description_line, described = true;
    }
    out += line + "\n";
  }
  if (!named) out = name_line + "\n" + out;
  if (!described) out = description_line + "\n" + out;
  return out;
}

}  // namespace ntrailer
