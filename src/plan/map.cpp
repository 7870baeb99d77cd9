// The occupancy grid, its distance field and the footprint test (include/ntrailer/plan/map.hpp).
#include <ntrailer/plan/map.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ntrailer {
namespace {

// Felzenszwalb and Huttenlocher's 1-D squared distance transform (lower envelope of parabolas):
// d[q] = min_p (q - p)^2 + f[p], in O(n). f is +inf where there is no obstacle.
void transform_1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                  std::vector<double>& z) {
  const int n = int(f.size());
  constexpr double inf = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!std::isfinite(f[q])) continue;
    double s = -inf;
    while (k >= 0) {
      const int p = v[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -inf : s;
    z[k + 1] = inf;
  }
  if (k < 0) {
    std::fill(d.begin(), d.end(), inf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = double(q - v[j]);
    d[q] = dq * dq + f[v[j]];
  }
}

}  // namespace

OccupancyGrid::OccupancyGrid(double x0, double y0, double resolution, int width, int height)
    : x0_(x0), y0_(y0), resolution_(resolution), width_(width), height_(height) {
  if (!(std::isfinite(resolution) && resolution > 0))
    throw PlanError("map.resolution", "must be a finite number > 0", format_number(resolution));
  if (!(width > 0 && height > 0))
    throw PlanError("map", "must have at least one cell",
                    std::to_string(width) + " x " + std::to_string(height) + " cells");
  cells_.assign(std::size_t(width) * std::size_t(height), 0);
}

int OccupancyGrid::cell_x(double x) const noexcept {
  const double c = std::floor((x - x0_) / resolution_);
  return c < -1 ? -1 : c > width_ ? width_ : int(c);
}

int OccupancyGrid::cell_y(double y) const noexcept {
  const double c = std::floor((y - y0_) / resolution_);
  return c < -1 ? -1 : c > height_ ? height_ : int(c);
}

void OccupancyGrid::fill_polygon(const std::vector<Vec2<double>>& polygon) {
  const std::size_t n = polygon.size();
  if (n < 3) return;
  double lo_y = polygon[0].y(), hi_y = lo_y;
  for (const Vec2<double>& p : polygon) lo_y = std::min(lo_y, p.y()), hi_y = std::max(hi_y, p.y());
  // Cells whose centre is inside (even-odd rule on the row through the centres).
  for (int j = std::max(0, cell_y(lo_y)); j <= std::min(height_ - 1, cell_y(hi_y)); ++j) {
    const double yc = y0_ + (j + 0.5) * resolution_;
    std::vector<double> xs;
    for (std::size_t a = 0; a < n; ++a) {
      const Vec2<double>& p = polygon[a];
      const Vec2<double>& q = polygon[(a + 1) % n];
      if ((p.y() <= yc) != (q.y() <= yc))
        xs.push_back(p.x() + (yc - p.y()) / (q.y() - p.y()) * (q.x() - p.x()));
    }
    std::sort(xs.begin(), xs.end());
    for (std::size_t k = 0; k + 1 < xs.size(); k += 2)
      for (int i = std::max(0, cell_x(xs[k])); i <= std::min(width_ - 1, cell_x(xs[k + 1])); ++i) {
        const double xc = x0_ + (i + 0.5) * resolution_;
        if (xc >= xs[k] && xc <= xs[k + 1]) set_occupied(i, j);
      }
  }
  // Cells the boundary passes through (a polygon thinner than a cell has no centre inside):
  // points every eighth of a cell along each edge.
  for (std::size_t a = 0; a < n; ++a) {
    const Vec2<double>& p = polygon[a];
    const Vec2<double>& q = polygon[(a + 1) % n];
    const double len = (q - p).norm();
    const int steps = std::max(1, int(std::ceil(8 * len / resolution_)));
    if (steps > 100000000) continue;  // a map's edge is never that long; skip rather than hang
    for (int k = 0; k <= steps; ++k) {
      const Vec2<double> r = p + (q - p) * (double(k) / steps);
      set_occupied(cell_x(r.x()), cell_y(r.y()));
    }
  }
}

void OccupancyGrid::compute_distance_field() {
  // On the grid padded by one occupied cell all round (the outside is occupied).
  const int W = width_ + 2, H = height_ + 2;
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<double> g(std::size_t(W) * std::size_t(H));
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i) g[std::size_t(j) * W + i] = occupied(i - 1, j - 1) ? 0.0 : inf;
  const int m = std::max(W, H);
  std::vector<double> f(m), d(m), z(m + 1);
  std::vector<int> v(m);
  for (int i = 0; i < W; ++i) {  // columns
    f.resize(H), d.resize(H);
    for (int j = 0; j < H; ++j) f[j] = g[std::size_t(j) * W + i];
    transform_1d(f, d, v, z);
    for (int j = 0; j < H; ++j) g[std::size_t(j) * W + i] = d[j];
  }
  for (int j = 0; j < H; ++j) {  // rows
    f.resize(W), d.resize(W);
    for (int i = 0; i < W; ++i) f[i] = g[std::size_t(j) * W + i];
    transform_1d(f, d, v, z);
    for (int i = 0; i < W; ++i) g[std::size_t(j) * W + i] = d[i];
  }
  field_.assign(cells_.size(), 0.f);
  for (int j = 0; j < height_; ++j)
    for (int i = 0; i < width_; ++i)
      // Rounded down to float: never more than the true distance.
      field_[index(i, j)] =
          std::nextafter(float(std::sqrt(g[std::size_t(j + 1) * W + (i + 1)]) * resolution_), 0.f);
}

double OccupancyGrid::distance(double x, double y) const noexcept {
  const int i = cell_x(x), j = cell_y(y);
  if (i < 0 || j < 0 || i >= width_ || j >= height_ || field_.empty()) return 0;
  return field_[index(i, j)];
}

double OccupancyGrid::margin() const noexcept {
  return std::sqrt(2.0) * resolution_;
}

bool footprint_free(const OccupancyGrid& grid, const Footprint& f, const Posture<double>& pose,
                    double clearance) noexcept {
  // n discs on the centre line from -rear to front, centres spaced d = l / n with d <= w / 2; the
  // disc of radius sqrt((w/2)^2 + (d/2)^2) around each covers its d x w slice of the rectangle.
  const double l = f.front + f.rear, half_w = f.width / 2;
  const int n = std::max(1, int(std::ceil(l / half_w)));
  const double d = l / n;
  const double r = std::hypot(half_w, d / 2) + clearance + grid.margin();
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  for (int k = 0; k < n; ++k) {
    const double a = -f.rear + (k + 0.5) * d;
    if (!(grid.distance(pose.x + a * c, pose.y + a * s) > r)) return false;
  }
  return true;
}

}  // namespace ntrailer
