// ROS map_server maps: the YAML file and its PGM image (P5 binary or P2 text), read with the
// bounded reader; every message is one line naming the file and the key or byte.
#include <ntrailer/io/input.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plan/map.hpp>

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <string>

namespace ntrailer {
namespace {

/// Largest image side [pixels]: 8192 x 8192 cells are 64 MB of grid and 256 MB of field.
constexpr long kMaxMapSide = 8192;

[[noreturn]] void map_fail(const std::string& where, const std::string& rule,
                           const std::string& got) {
  throw ScenarioError(where, rule, got);
}

double number_at(const YAML::Node& n, const std::string& where) {
  if (!n.IsScalar())
    map_fail(where, "must be a number", std::string("a ") + (n.IsMap() ? "mapping" : "list"));
  const std::string s = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    map_fail(where, "must be a finite number", "'" + shorten(one_line(s)) + "'");
  return v;
}

double map_number(const YAML::Node& root, const std::string& key, const std::string& file,
                  std::optional<double> fallback) {
  const YAML::Node n = root[key];
  if (!n) {
    if (fallback) return *fallback;
    map_fail(file + ": " + key, "is required", "nothing");
  }
  return number_at(n, file + ": " + key);
}

struct Pgm {
  long width{0}, height{0}, maxval{0};
  std::vector<int> pixels;  // row-major, row 0 at the top
};

Pgm read_pgm(const std::string& path, const std::string& where) {
  const std::string data = read_bounded_file(path, kMaxDataFileBytes, where);
  std::size_t pos = 0;
  auto fail_at = [&](const std::string& rule) {
    throw ScenarioError(path + ": " + rule + " (at byte " + std::to_string(pos) + ")");
  };
  auto skip_space = [&] {
    while (pos < data.size()) {
      if (std::isspace(static_cast<unsigned char>(data[pos]))) {
        ++pos;
      } else if (data[pos] == '#') {
        while (pos < data.size() && data[pos] != '\n') ++pos;
      } else {
        break;
      }
    }
  };
  auto integer = [&](long max) {
    skip_space();
    long v = 0;
    const std::size_t start = pos;
    while (pos < data.size() && std::isdigit(static_cast<unsigned char>(data[pos]))) {
      v = v * 10 + (data[pos] - '0');
      if (v > max) fail_at("a number exceeds " + std::to_string(max));
      ++pos;
    }
    if (pos == start) fail_at("expected a number");
    return v;
  };
  if (data.size() < 2 || data[0] != 'P' || (data[1] != '5' && data[1] != '2'))
    throw ScenarioError(path + ": must be a PGM image (P5 or P2)");
  const bool binary = data[1] == '5';
  pos = 2;
  Pgm p;
  p.width = integer(kMaxMapSide);
  p.height = integer(kMaxMapSide);
  p.maxval = integer(65535);
  if (p.width < 1 || p.height < 1 || p.maxval < 1) fail_at("width, height and maxval must be > 0");
  const std::size_t count = std::size_t(p.width) * std::size_t(p.height);
  p.pixels.resize(count);
  if (binary) {
    if (pos >= data.size() || !std::isspace(static_cast<unsigned char>(data[pos])))
      fail_at("expected one whitespace byte before the pixels");
    ++pos;
    const std::size_t bytes = p.maxval > 255 ? 2 : 1;
    if (data.size() - pos < count * bytes)
      fail_at("holds fewer pixels than " + std::to_string(p.width) + " x " +
              std::to_string(p.height));
    for (std::size_t k = 0; k < count; ++k) {
      const auto b = [&](std::size_t o) { return int(static_cast<unsigned char>(data[pos + o])); };
      p.pixels[k] = bytes == 2 ? b(2 * k) * 256 + b(2 * k + 1) : b(k);
    }
  } else {
    for (std::size_t k = 0; k < count; ++k) p.pixels[k] = int(integer(p.maxval));
  }
  return p;
}

}  // namespace

OccupancyGrid read_ros_map(const std::string& yaml_path, const std::string& key_path) {
  const std::string text = read_bounded_file(yaml_path, kMaxScenarioBytes, key_path);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(yaml_path + ": is not YAML (" + one_line(e.msg) + ")");
  }
  if (!root.IsMap()) throw ScenarioError(yaml_path + ": must be a map_server mapping");
  static const char* const keys[] = {"image",           "resolution",  "origin", "negate",
                                     "occupied_thresh", "free_thresh", "mode"};
  for (const auto& kv : root) {
    const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
    bool known = false;
    for (const char* x : keys) known = known || k == x;
    if (!known)
      map_fail(yaml_path + ": " + one_line(shorten(k)),
               "is not a map_server key (image, resolution, origin, negate, occupied_thresh, "
               "free_thresh, mode)",
               "a value");
  }
  if (!root["image"] || !root["image"].IsScalar())
    map_fail(yaml_path + ": image", "is required (a PGM file relative to this file)", "nothing");
  const double res = map_number(root, "resolution", yaml_path, std::nullopt);
  if (!(res > 0)) map_fail(yaml_path + ": resolution", "must be > 0", format_number(res));
  const double negate = map_number(root, "negate", yaml_path, 0.0);
  const double occ = map_number(root, "occupied_thresh", yaml_path, 0.65);
  const double free_t = map_number(root, "free_thresh", yaml_path, 0.196);
  if (!(free_t >= 0 && free_t <= occ && occ <= 1))
    map_fail(yaml_path + ": free_thresh", "must satisfy 0 <= free_thresh <= occupied_thresh <= 1",
             format_number(free_t));
  if (root["mode"] && !(root["mode"].IsScalar() && root["mode"].Scalar() == "trinary"))
    map_fail(yaml_path + ": mode", "must be trinary (the only mode read)",
             root["mode"].IsScalar() ? "'" + one_line(shorten(root["mode"].Scalar())) + "'"
                                     : "a collection");
  const YAML::Node origin = root["origin"];
  if (!origin || !origin.IsSequence() || origin.size() != 3)
    map_fail(yaml_path + ": origin", "must be [x, y, yaw]", origin ? "something else" : "nothing");
  double o[3];
  for (int i = 0; i < 3; ++i)
    o[i] = number_at(origin[i], yaml_path + ": origin[" + std::to_string(i) + "]");
  if (o[2] != 0)
    map_fail(yaml_path + ": origin[2]", "must be 0 (rotated maps are not read)",
             format_number(o[2]));
  const std::string dir =
      yaml_path.find('/') == std::string::npos ? "" : yaml_path.substr(0, yaml_path.rfind('/'));
  std::string image = root["image"].Scalar();
  if (!image.empty() && image[0] != '/' && !dir.empty()) image = dir + "/" + image;
  const Pgm pgm = read_pgm(image, yaml_path + ": image");
  OccupancyGrid grid(o[0], o[1], res, int(pgm.width), int(pgm.height));
  for (long r = 0; r < pgm.height; ++r)
    for (long c = 0; c < pgm.width; ++c) {
      const double v = double(pgm.pixels[std::size_t(r * pgm.width + c)]) / double(pgm.maxval);
      const double p = negate != 0 ? v : 1.0 - v;
      if (p > free_t) grid.set_occupied(int(c), int(pgm.height - 1 - r));  // occupied or unknown
    }
  return grid;
}

}  // namespace ntrailer
