// Writing a scenario back: the tree of scenario_schema.cpp as YAML (scenario.yaml) or JSON
// (Python's to_dict, summary.json's echo).
#include <ntrailer/io/scenario.hpp>

#include "scenario_schema.hpp"

#include <string>

namespace ntrailer {
namespace detail {
namespace {

bool is_scalar(const Tree& t) {
  return !t.is_object() && !t.is_array();
}

bool flat(const Tree& t) {
  for (const Tree& e : t)
    if (!is_scalar(e)) return false;
  return true;
}

std::string scalar(const Tree& t) {
  if (t.is_number_float()) return format_number(t.get<double>());
  if (t.is_string()) return t.dump();  // JSON's escapes are YAML's double-quoted escapes
  return t.dump();                     // integers, booleans, null
}

std::string flow(const Tree& t) {
  if (is_scalar(t)) return scalar(t);
  if (t.is_object()) {
    std::string s = "{";
    for (const auto& [key, value] : t.items())
      s += (s.size() > 1 ? ", " : "") + key + ": " + flow(value);
    return s + "}";
  }
  std::string s = "[";
  for (std::size_t i = 0; i < t.size(); ++i) s += (i ? ", " : "") + flow(t[i]);
  return s + "]";
}

// A list element written on one line: a small mapping of scalars ({x: 0, y: 1}).
bool one_line_item(const Tree& t) {
  constexpr std::size_t kMaxInlineKeys = 4;
  return t.is_object() && !t.empty() && t.size() <= kMaxInlineKeys && flat(t);
}

void emit(std::string& out, const Tree& t, int indent);

// A value after "key:" or "- ": inline when it is a scalar or a list of scalars.
void emit_value(std::string& out, const Tree& v, int indent) {
  if (is_scalar(v) || (v.is_array() && flat(v))) {
    out += " " + flow(v) + "\n";
  } else if (v.empty()) {
    out += v.is_object() ? " {}\n" : " []\n";
  } else {
    out += "\n";
    emit(out, v, indent + 2);
  }
}

void emit(std::string& out, const Tree& t, int indent) {
  const std::string pad(std::size_t(indent), ' ');
  if (t.is_object()) {
    for (const auto& [key, value] : t.items()) {
      out += pad + key + ":";
      emit_value(out, value, indent);
    }
    return;
  }
  for (const Tree& e : t) {
    if (one_line_item(e)) {
      out += pad + "- " + flow(e) + "\n";
    } else if (e.is_object() && !e.empty()) {
      // "- " then the mapping's first key on the same line, the others aligned below it.
      std::string item;
      emit(item, e, indent + 2);
      out += pad + "- " + item.substr(std::size_t(indent) + 2);
    } else if (e.is_array() && !flat(e)) {
      out += pad + "-\n";
      emit(out, e, indent + 2);
    } else {
      out += pad + "- " + flow(e) + "\n";
    }
  }
}

}  // namespace

std::string tree_to_yaml(const Tree& tree) {
  std::string out;
  emit(out, tree, 0);
  return out;
}

}  // namespace detail

std::string scenario_to_yaml(const Scenario& scenario) {
  return std::string(
             "# ntrailer scenario, resolved: every default written out, data files inline\n") +
         detail::tree_to_yaml(detail::scenario_tree(scenario));
}

std::string scenario_to_json(const Scenario& scenario) {
  return detail::scenario_tree(scenario).dump();
}

}  // namespace ntrailer
