// Maps for planning: an occupancy grid (a ROS map_server image, polygons rasterised onto it) and
// its distance field, and the conservative test of a body's footprint against it.
//
// Conservative by construction: an occupied cell is a square obstacle of side `resolution`, and
// the field holds, per cell, the distance from its centre to the nearest occupied cell's centre.
// A point p lies within sqrt(2)/2 res of its cell's centre, and every point of an occupied cell
// within sqrt(2)/2 res of that cell's centre, so the true distance from p to the obstacles is at
// least field(p) - sqrt(2) res; every test below subtracts that margin.
#pragma once

#include <ntrailer/core/error.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/plan/footprint.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace ntrailer {

/// A plan that cannot be made (ErrorKind::invalid_input). what() = "<key>: <rule> (got <value>)"
/// with the key relative to the plan's request ("goal", "start", "time_limit", "map", ...); the
/// scenario loader names the scenario's keys (reference.plan.goal, initial).
class PlanError : public Error {
 public:
  PlanError(const std::string& key, const std::string& rule, const std::string& got)
      : Error(ErrorKind::invalid_input, key, rule, got), key_(key) {}
  const std::string& key() const noexcept { return key_; }

 private:
  std::string key_;
};

/// An occupancy grid: cell (i, j) covers [x0 + i res, x0 + (i + 1) res) x [y0 + j res, ...).
/// Everything outside the grid counts as occupied.
class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  /// An all-free grid. Throws PlanError ("map") on a non-positive resolution or size.
  OccupancyGrid(double x0, double y0, double resolution, int width, int height);

  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }
  double resolution() const noexcept { return resolution_; }
  double x0() const noexcept { return x0_; }
  double y0() const noexcept { return y0_; }

  bool occupied(int i, int j) const noexcept {
    return i < 0 || j < 0 || i >= width_ || j >= height_ || cells_[index(i, j)] != 0;
  }
  void set_occupied(int i, int j) noexcept {
    if (i >= 0 && j >= 0 && i < width_ && j < height_) cells_[index(i, j)] = 1;
  }
  /// Marks every cell whose square meets the polygon (a closed ring of >= 3 vertices).
  void fill_polygon(const std::vector<Vec2<double>>& polygon);
  /// The cell holding (x, y); may lie outside the grid.
  int cell_x(double x) const noexcept;
  int cell_y(double y) const noexcept;

  /// Computes the distance field (exact Euclidean distance transform between cell centres, the
  /// grid's outside counted as occupied). Call after the last change of the cells.
  void compute_distance_field();
  /// The field at the cell holding (x, y) [m]; 0 outside the grid or on an occupied cell.
  double distance(double x, double y) const noexcept;
  /// The margin the conservative tests subtract: sqrt(2) resolution [m].
  double margin() const noexcept;

 private:
  std::size_t index(int i, int j) const noexcept {
    return std::size_t(j) * std::size_t(width_) + std::size_t(i);
  }
  double x0_{0}, y0_{0}, resolution_{0};
  int width_{0}, height_{0};
  std::vector<std::uint8_t> cells_;
  std::vector<float> field_;  ///< [m], per cell; empty until compute_distance_field()
};

/// Whether a footprint placed at `pose` keeps at least `clearance` [m] from every occupied cell,
/// by the grid's conservative test: the rectangle is covered by discs along its centre line
/// (spaced at most width / 2 apart), each of which must have field > radius + clearance +
/// grid.margin(). Needs compute_distance_field().
bool footprint_free(const OccupancyGrid& grid, const Footprint& f, const Posture<double>& pose,
                    double clearance) noexcept;

/// A ROS map_server map: the YAML file (image, resolution, origin, negate, occupied_thresh,
/// free_thresh, mode) and its image (PGM, P5 or P2, relative to the YAML file), both read with
/// the bounded reader. A pixel is occupied when its occupancy p = (255 - v) / 255 (v / 255 with
/// negate) exceeds occupied_thresh; unknown pixels (between the thresholds) count as occupied.
/// Image row 0 is the map's top (largest y), as map_server reads it; origin's yaw must be 0.
/// Errors are ScenarioError naming `key_path` (e.g. "reference.plan.map") or the file.
OccupancyGrid read_ros_map(const std::string& yaml_path, const std::string& key_path);

}  // namespace ntrailer
