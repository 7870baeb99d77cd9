#include "yaml_reader.hpp"

#include <ntrailer/io/input.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace ntrailer::detail {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

void check_scenario_text(const std::string& text, const std::string& source) {
  std::size_t line = 1, column = 0;
  int depth = 0;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    ++column;
    if (c == 0)
      throw ScenarioError(source + ": is binary (a NUL byte at offset " + std::to_string(i) +
                          "); expected a YAML text file");
    if (c >= 0x80) {
      // One UTF-8 sequence: a lead byte and 1-3 continuation bytes (no overlongs, <= U+10FFFF).
      const int extra = (c >= 0xc2 && c <= 0xdf)   ? 1
                        : (c >= 0xe0 && c <= 0xef) ? 2
                        : (c >= 0xf0 && c <= 0xf4) ? 3
                                                   : -1;
      bool valid = extra > 0 && i + std::size_t(extra) < text.size();
      for (int k = 1; valid && k <= extra; ++k)
        valid = (static_cast<unsigned char>(text[i + std::size_t(k)]) & 0xc0) == 0x80;
      if (valid && extra == 2 && c == 0xe0) valid = static_cast<unsigned char>(text[i + 1]) >= 0xa0;
      // no UTF-16 surrogates (U+D800..U+DFFF): ED A0..BF
      if (valid && extra == 2 && c == 0xed) valid = static_cast<unsigned char>(text[i + 1]) < 0xa0;
      if (valid && extra == 3 && c == 0xf0) valid = static_cast<unsigned char>(text[i + 1]) >= 0x90;
      if (valid && extra == 3 && c == 0xf4) valid = static_cast<unsigned char>(text[i + 1]) < 0x90;
      if (!valid) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", unsigned(c));
        throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                            ": is not UTF-8 text (byte " + hex + ")");
      }
      i += std::size_t(extra);
      continue;
    }
    if (c == '\n') {
      ++line, column = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == '\\' && quote == '"')
        ++i, ++column;
      else if (c == static_cast<unsigned char>(quote))
        quote = 0;
      continue;
    }
    if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n'))
      comment = true;
    else if (c == '"' || c == '\'')
      quote = char(c);
    else if (c == '[' || c == '{') {
      if (++depth > kMaxScenarioDepth)
        throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                            ": is nested more than " + std::to_string(kMaxScenarioDepth) +
                            " levels deep; a scenario needs 4");
    } else if ((c == ']' || c == '}') && depth > 0)
      --depth;
  }
}

std::string shown(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar: {
      std::string s = one_line(n.Scalar());
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return s.empty() ? "an empty string" : s;
    }
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "nothing";
  }
}

[[noreturn]] void fail(const std::string& path, const std::string& rule, const std::string& got) {
  // A key path or a value may be as long as the file that holds it: messages quote a bounded
  // part of each.
  constexpr std::size_t kMaxPathBytes = 200;
  constexpr std::size_t kMaxValueBytes = 200;
  throw ScenarioError(shorten(path, kMaxPathBytes) + ": " + rule + " (got " +
                      shorten(got, kMaxValueBytes) + ")");
}

void require(const CheckResult& c, const std::string& prefix) {
  if (!c) throw ScenarioError(check_message(c, prefix));
}

std::string got_number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  return format_number(v);
}

double parse_number(const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) fail(path, "must be a number", shown(n));
  const std::string& s = n.Scalar();
  const std::string got = s.empty() ? "an empty string" : "'" + one_line(s) + "'";
  // YAML's own spellings of the special values.
  for (const char* inf : {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf",
                          "-.INF", ".nan", ".NaN", ".NAN"})
    if (s == inf) fail(path, "must be a finite number", one_line(s));
  // A plain decimal number, as YAML's core schema writes it: optional sign, digits, point,
  // exponent. No hex, no "inf"/"nan" words, no thousands separators.
  const char* first = s.data();
  const char* last = s.data() + s.size();
  if (first != last && *first == '+' && last - first > 1 && first[1] != '-') ++first;
  if (first == last ||
      !(std::isdigit(static_cast<unsigned char>(*first)) || *first == '.' || *first == '-'))
    fail(path, "must be a number", got);
  double value = 0;
  const auto res = std::from_chars(first, last, value, std::chars_format::general);
  if (res.ec == std::errc::result_out_of_range)
    fail(path, "must be a finite number within the range of double", got);
  if (res.ec != std::errc() || res.ptr != last) fail(path, "must be a number", got);
  if (!std::isfinite(value)) fail(path, "must be a finite number", got);
  return value;
}

bool parse_flag(const YAML::Node& n, const std::string& path) {
  if (n.IsScalar()) {
    const std::string& s = n.Scalar();
    if (s == "true" || s == "True" || s == "TRUE" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "False" || s == "FALSE" || s == "no" || s == "off") return false;
  }
  fail(path, "must be true or false", shown(n));
}

Section::Section(const YAML::Node& node, std::string path, std::vector<std::string> allowed)
    : node_(node), path_(std::move(path)), allowed_(std::move(allowed)) {
  if (!node_.IsMap()) fail(path_.empty() ? "scenario" : path_, "must be a mapping", shown(node_));
  std::vector<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar())
      fail(path_.empty() ? "scenario" : path_, "keys must be plain names", shown(kv.first));
    const std::string key = kv.first.Scalar();
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      fail(child_path(one_line(key)), "is given twice; each key may appear once",
           "a second '" + one_line(key) + "'");
    seen.push_back(key);
    if (std::find(allowed_.begin(), allowed_.end(), key) != allowed_.end()) continue;
    std::string rule = "is not a known key";
    if (const auto best = closest_name(key, allowed_))
      rule += "; did you mean '" + *best + "'?";
    else
      rule += " here; known keys: " + join(allowed_);
    fail(child_path(one_line(key)), rule, "'" + one_line(key) + "'");
  }
}

YAML::Node Section::node(const std::string& key) const {
  const YAML::Node n = node_[key];
  if (!n) fail(child_path(key), "is required", "nothing");
  return n;
}

std::string Section::text(const std::string& key) const {
  const YAML::Node n = node(key);
  if (!n.IsScalar()) fail(child_path(key), "must be a string", shown(n));
  return n.Scalar();
}

std::vector<double> Section::numbers(const std::string& key) const {
  const YAML::Node n = node(key);
  if (!n.IsSequence()) fail(child_path(key), "must be a list of numbers", shown(n));
  std::vector<double> v;
  v.reserve(n.size());
  for (std::size_t i = 0; i < n.size(); ++i)
    v.push_back(parse_number(n[i], child_path(key) + "[" + std::to_string(i) + "]"));
  return v;
}

namespace {

// The value of the 4 hex digits at text[i], or -1.
long hex4(const std::string& text, std::size_t i) {
  if (i + 4 > text.size()) return -1;
  long v = 0;
  for (std::size_t k = i; k < i + 4; ++k) {
    const char c = text[k];
    const int d = c >= '0' && c <= '9'   ? c - '0'
                  : c >= 'a' && c <= 'f' ? c - 'a' + 10
                  : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                         : -1;
    if (d < 0) return -1;
    v = v * 16 + d;
  }
  return v;
}

}  // namespace

std::string join_surrogate_escapes(const std::string& text) {
  if (text.find("\\u") == std::string::npos && text.find("\\U") == std::string::npos) return text;
  std::string out;
  out.reserve(text.size());
  bool in_double = false, in_single = false, comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (comment) {
      if (c == '\n') comment = false;
      out += c;
      continue;
    }
    if (in_single) {
      if (c == '\'') in_single = false;  // '' inside is two toggles: still right
      out += c;
      continue;
    }
    if (!in_double) {
      const char before = i == 0 ? '\n' : text[i - 1];
      const bool token_start = before == ' ' || before == '\t' || before == '\n' || before == ':' ||
                               before == '[' || before == '{' || before == ',' || before == '-';
      if (c == '#' && (before == ' ' || before == '\t' || before == '\n' || i == 0))
        comment = true;
      else if (c == '"' && token_start)
        in_double = true;
      else if (c == '\'' && token_start)
        in_single = true;
      out += c;
      continue;
    }
    if (c == '"') {
      in_double = false;
      out += c;
      continue;
    }
    if (c != '\\' || i + 1 >= text.size()) {
      out += c;
      continue;
    }
    // An escape: a high surrogate \uD800-\uDBFF followed by a low one \uDC00-\uDFFF is one
    // character, written as \UXXXXXXXX (which YAML and yaml-cpp decode); anything else is kept.
    const long hi = text[i + 1] == 'u' ? hex4(text, i + 2) : -1;
    const long lo = hi >= 0xd800 && hi <= 0xdbff && i + 7 < text.size() && text[i + 6] == '\\' &&
                            text[i + 7] == 'u'
                        ? hex4(text, i + 8)
                        : -1;
    if (lo >= 0xdc00 && lo <= 0xdfff) {
      const long cp = 0x10000 + ((hi - 0xd800) << 10) + (lo - 0xdc00);
      char buf[12];
      std::snprintf(buf, sizeof buf, "\\U%08lX", cp);
      out += buf;
      i += 11;
      continue;
    }
    out += c;
    out += text[i + 1];
    ++i;
  }
  return out;
}

YAML::Node load_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(join_surrogate_escapes(text));
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                        std::to_string(e.mark.column + 1) + ": not valid YAML: " +
                        // yaml-cpp reports its nesting limit (about 500 levels) as "bad file".
                        (e.msg == YAML::ErrorMsg::BAD_FILE
                             ? std::string("nested too deeply; a scenario needs 4 levels")
                             : one_line(e.msg)));
  }
}

}  // namespace ntrailer::detail
