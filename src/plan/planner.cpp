// The hybrid A* planner over the N-trailer configuration (include/ntrailer/plan/planner.hpp).
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/plan/planner.hpp>

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <queue>
#include <unordered_map>

namespace ntrailer {
namespace {

using Q = StateVector<double, kDynamic>;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = Constants<double>::pi();

double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double wrap(double a) {
  return std::remainder(a, 2 * kPi);
}

/// How one direction of travel is driven (see the header comment).
struct Driver {
  bool last_trailer{false};  ///< u_N = [kappa, sigma] (else u_0 = [kappa, sigma])
  std::vector<double> kappas;
};

struct Node {
  std::size_t state;  // offset into the state pool
  int parent{-1};
  int direction{0};      // of the primitive that led here (0 at the start)
  double kappa_from{0};  // the driver's curvature at the primitive's start
  double kappa{0};       // and at its end
  double g{0};
};

class Search {
 public:
  Search(const PlanRequest& rq, const PlannerParams& pp)
      : rq_(rq), pp_(pp), n_(rq.model.trailer_count()), dim_(n_ + 3) {
    for (int i = 0; i < n_; ++i) {
      const double own = rq.model.trailer(i).joint_limit;
      limits_.push_back(
          std::min(std::isfinite(own) ? own : pp.max_joint_angle, pp.max_joint_angle) -
          pp.joint_reserve);
    }
    const double lim = *std::min_element(limits_.begin(), limits_.end());
    double k_turn = kInf;
    for (const double sigma : {1.0, -1.0}) {
      Driver& d = drivers_[sigma > 0 ? 0 : 1];
      d.last_trailer = true;
      for (int i = 0; i < n_; ++i)
        d.last_trailer = d.last_trailer && sigma * rq.model.hitch_offsets()[i] < 0;
      const double kN = pp.curvature_fraction * max_steady_curvature(rq.model, sigma, lim);
      k_turn = std::min(k_turn, kN);
      double k = kN;
      if (!d.last_trailer) {
        // The tractor's curvature in the steady turn of the last trailer's largest one.
        const SteadyTurn<double, kDynamic> t = steady_turn(rq.model, kN, sigma, lim);
        k = t.feasible ? std::abs(t.tractor[0] / t.tractor[1]) : kN;
      }
      const int m = std::max(1, pp.curvatures / 2);
      for (int j = -m; j <= m; ++j) d.kappas.push_back(k * double(j) / m);
    }
    rho_ = 1.0 / k_turn;
    space_ = std::make_shared<ompl::base::ReedsSheppStateSpace>(rho_);
  }

  PlanResult run() {
    const double t0 = cpu_seconds();
    PlanResult out;
    const Q& start = rq_.start;
    if (!joints_within_limits(rq_.model, start, pp_))
      throw PlanError("start", "must have every |beta_i| within its joint limit minus the reserve",
                      "beta = " + joints_text(start));
    if (!configuration_free(rq_, start, pp_.clearance))
      throw PlanError("start",
                      "must keep every body's footprint " + format_number(pp_.clearance) +
                          " m (clearance) from the map's obstacles",
                      "a body in collision at x = " + format_number(start[n_ + 1]) +
                          ", y = " + format_number(start[n_ + 2]));
    // The goal: the last trailer alone must fit there (its joints are free).
    if (!footprint_free(rq_.map, rq_.trailers.back(), rq_.goal, pp_.clearance))
      throw PlanError(
          "goal",
          "must leave room for the last trailer's footprint with " + format_number(pp_.clearance) +
              " m clearance",
          "an obstacle at x = " + format_number(rq_.goal.x) + ", y = " + format_number(rq_.goal.y));
    build_distance_to_goal();
    if (!std::isfinite(grid_h(start[n_ + 1], start[n_ + 2])))
      throw PlanError("goal", "cannot be reached from initial: no free corridor joins them",
                      "no 2-D path for the last trailer");

    pool_.insert(pool_.end(), start.data(), start.data() + dim_);
    nodes_.push_back(Node{0, -1, 0, 0, 0, 0});
    closed_.push_back(0);
    push(0);
    long expansions = 0;
    int goal_node = -1;
    std::vector<Q> shot;
    Q q(dim_);
    while (!open_.empty()) {
      const auto [f, seq, id] = open_.top();
      (void)f, (void)seq;
      open_.pop();
      if (closed_[std::size_t(id)]) continue;
      closed_[std::size_t(id)] = 1;
      if (++expansions > pp_.max_expansions)
        throw PlanError("time_limit",
                        "no path found within " + std::to_string(pp_.max_expansions) +
                            " expansions (the search's cap)",
                        format_number(cpu_seconds() - t0) + " s of CPU");
      if ((expansions & 63) == 0 && cpu_seconds() - t0 > pp_.time_limit)
        throw PlanError("time_limit",
                        "no path found within " + format_number(pp_.time_limit) + " s of CPU",
                        std::to_string(expansions) + " expansions");
      const Node node = nodes_[id];
      const Q qn = Eigen::Map<const Q>(&pool_[node.state], dim_);  // a copy: the pool grows
      if (near_goal(qn)) {
        goal_node = id;
        break;
      }
      if (try_shot(qn, shot)) {
        goal_node = id;
        out.shot = true;
        break;
      }
      for (const int dir : {1, -1}) {
        const Driver& d = drivers_[dir > 0 ? 0 : 1];
        // Where the last trailer drives, its curvature changes at most by the rate limit along a
        // primitive (a jump would swing the front joints far beyond their steady angles); it
        // starts from what it is: the end of the parent primitive, or after a cusp or at the
        // start the last trailer's curvature under the tractor's curvature kept (Eq. 11).
        const double k_start = !d.last_trailer         ? 0.0
                               : node.direction == dir ? node.kappa
                                                       : implied_curvature(qn, dir, node);
        targets_.clear();
        if (d.last_trailer) {
          const double dk = pp_.max_curvature_rate * pp_.step, kmax = d.kappas.back();
          for (const double j : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
            const double k = std::clamp(k_start + j * dk, -kmax, kmax);
            if (std::find(targets_.begin(), targets_.end(), k) == targets_.end())
              targets_.push_back(k);
          }
        } else {
          targets_ = d.kappas;
        }
        for (const double kappa : targets_) {
          q = qn;
          const double k_from = d.last_trailer ? k_start : kappa;
          if (!simulate(q, dir, k_from, kappa, d, pp_.step, nullptr)) continue;
          double g = node.g + pp_.step * (dir < 0 ? pp_.reverse_cost : 1.0) +
                     pp_.steer_cost * std::abs(kappa - node.kappa);
          if (node.direction != 0 && dir != node.direction) g += pp_.cusp_cost;
          const std::uint64_t key = cell_key(q, dir);
          const auto it = best_.find(key);
          if (it != best_.end() && !(g < it->second.first)) continue;
          if (it != best_.end() && closed_[std::size_t(it->second.second)]) continue;
          const double h = heuristic(q);
          if (!std::isfinite(h)) continue;
          const std::size_t off = pool_.size();
          pool_.insert(pool_.end(), q.data(), q.data() + dim_);
          nodes_.push_back(Node{off, id, dir, k_from, kappa, g});
          closed_.push_back(0);
          const int child = int(nodes_.size()) - 1;
          best_[key] = {g, child};
          push(child, h);
        }
      }
    }
    if (goal_node < 0)
      throw PlanError("goal",
                      "cannot be reached from initial with these footprints, clearance and "
                      "joint limits",
                      std::to_string(expansions) + " configurations explored");
    assemble(goal_node, shot, out);
    out.expansions = expansions;
    out.cpu_time = cpu_seconds() - t0;
    return out;
  }

 private:
  std::string joints_text(const Q& q) const {
    std::string s = "[";
    for (int i = 0; i < n_; ++i) s += (i ? ", " : "") + format_number(q[i]);
    return s + "]";
  }

  // Integrates one primitive in place; checks every substep; appends the samples to *trace.
  // The driver's curvature goes linearly from k_from to k_to over the primitive.
  bool simulate(Q& q, int dir, double k_from, double k_to, const Driver& d, double length,
                std::vector<Q>* trace) const {
    const int steps = std::max(1, int(std::ceil(length / pp_.substep)));
    const double h = length / steps;
    Q k1(dim_), k2(dim_), k3(dim_), k4(dim_), tmp(dim_);
    auto f = [&](const Q& x, double s, Q& dx) {
      const double kappa = k_from + (k_to - k_from) * (s / length);
      const Velocity<double> u{kappa, double(dir)};
      const Velocity<double> u0 =
          d.last_trailer ? propagate_from_last_trailer(rq_.model, x.head(n_), u) : u;
      state_derivative(rq_.model, x, u0, dx);
    };
    for (int s = 0; s < steps; ++s) {
      const double s0 = s * h;
      f(q, s0, k1);
      tmp = q + h / 2 * k1;
      f(tmp, s0 + h / 2, k2);
      tmp = q + h / 2 * k2;
      f(tmp, s0 + h / 2, k3);
      tmp = q + h * k3;
      f(tmp, s0 + h, k4);
      q += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
      if (!q.allFinite() || !joints_within_limits(rq_.model, q, pp_)) return false;
      // The bodies move up to about one substep between checks: half of it more clearance.
      if (!configuration_free(rq_, q, pp_.clearance + h)) return false;
      if (trace) trace->push_back(q);
    }
    return true;
  }

  // The last trailer's curvature in direction dir when the tractor moves that way with the
  // curvature it had (0 at the start or after a primitive where the last trailer drove).
  double implied_curvature(const Eigen::Ref<const Q>& q, int dir, const Node& node) const {
    const bool tractor_drove =
        node.direction != 0 && !drivers_[node.direction > 0 ? 0 : 1].last_trailer;
    const Velocity<double> u0{tractor_drove ? node.kappa : 0.0, double(dir)};
    const Velocity<double> uN = propagate_from_tractor(rq_.model, q.head(n_), u0);
    const double kmax = drivers_[dir > 0 ? 0 : 1].kappas.back() / pp_.curvature_fraction;
    if (!(std::abs(uN[1]) > 0)) return 0;
    return std::clamp(uN[0] / std::abs(uN[1]), -kmax, kmax);
  }

  bool near_goal(const Eigen::Ref<const Q>& q) const {
    return std::hypot(q[n_ + 1] - rq_.goal.x, q[n_ + 2] - rq_.goal.y) <=
               pp_.goal_position_tolerance &&
           std::abs(wrap(q[n_] - rq_.goal.theta)) <= pp_.goal_heading_tolerance;
  }

  double rs_distance(const Eigen::Ref<const Q>& q) const {
    ompl::base::ScopedState<ompl::base::ReedsSheppStateSpace> a(space_), b(space_);
    a->setXY(q[n_ + 1], q[n_ + 2]);
    a->setYaw(wrap(q[n_]));
    b->setXY(rq_.goal.x, rq_.goal.y);
    b->setYaw(wrap(rq_.goal.theta));
    return space_->distance(a.get(), b.get());
  }

  // A Reeds-Shepp path for the last trailer whose pieces all run in a direction where the last
  // trailer drives, simulated through the chain.
  bool try_shot(const Eigen::Ref<const Q>& q0, std::vector<Q>& shot) {
    const double dist = std::hypot(q0[n_ + 1] - rq_.goal.x, q0[n_ + 2] - rq_.goal.y);
    if (dist > pp_.shot_distance) return false;
    ompl::base::ScopedState<ompl::base::ReedsSheppStateSpace> a(space_), b(space_);
    a->setXY(q0[n_ + 1], q0[n_ + 2]);
    a->setYaw(wrap(q0[n_]));
    b->setXY(rq_.goal.x, rq_.goal.y);
    b->setYaw(wrap(rq_.goal.theta));
    const ompl::base::ReedsSheppStateSpace::ReedsSheppPath path =
        space_->reedsShepp(a.get(), b.get());
    int dir = 0;
    for (int k = 0; k < 5; ++k) {
      const double len = path.length_[k];
      if (std::abs(len) < 1e-9 || path.type_[k] == ompl::base::ReedsSheppStateSpace::RS_NOP)
        continue;
      const int dk = len > 0 ? 1 : -1;
      if (dir != 0 && dk != dir) return false;
      dir = dk;
    }
    if (dir == 0 || !drivers_[dir > 0 ? 0 : 1].last_trailer) return false;
    Driver d;
    d.last_trailer = true;
    std::vector<Q> trace;
    Q q = q0;
    for (int k = 0; k < 5; ++k) {
      const double len = path.length_[k];
      if (std::abs(len) < 1e-9 || path.type_[k] == ompl::base::ReedsSheppStateSpace::RS_NOP)
        continue;
      // OMPL's pieces (unit radius): L turns the heading by +len, R by -len, S keeps it, over an
      // arc |len| rho long: dtheta/ds = +-sign(len) / rho = +-dir / rho per unit travel.
      const double kappa = path.type_[k] == ompl::base::ReedsSheppStateSpace::RS_LEFT    ? 1 / rho_
                           : path.type_[k] == ompl::base::ReedsSheppStateSpace::RS_RIGHT ? -1 / rho_
                                                                                         : 0.0;
      if (!simulate(q, dir, kappa * dir, kappa * dir, d, std::abs(len) * rho_, &trace))
        return false;
    }
    // The piece conventions are checked, not trusted: the shot must end on the goal.
    if (!(std::hypot(q[n_ + 1] - rq_.goal.x, q[n_ + 2] - rq_.goal.y) < 1e-3 &&
          std::abs(wrap(q[n_] - rq_.goal.theta)) < 1e-3))
      return false;
    shot_direction_ = dir;
    shot = std::move(trace);
    return true;
  }

  // 8-connected Dijkstra from the goal over the cells where the last trailer's axle midpoint
  // keeps half its width plus the clearance from the obstacles: a lower bound of its travel.
  void build_distance_to_goal() {
    const OccupancyGrid& m = rq_.map;
    const int W = m.width(), H = m.height();
    dist_.assign(std::size_t(W) * H, kInf);
    const double need = rq_.trailers.back().width / 2 + pp_.clearance;
    auto free = [&](int i, int j) {
      return m.distance(m.x0() + (i + 0.5) * m.resolution(), m.y0() + (j + 0.5) * m.resolution()) +
                 m.margin() >
             need;
    };
    const int gi = m.cell_x(rq_.goal.x), gj = m.cell_y(rq_.goal.y);
    if (gi < 0 || gj < 0 || gi >= W || gj >= H) return;
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    dist_[std::size_t(gj) * W + gi] = 0;
    pq.push({0, gj * W + gi});
    const double r = m.resolution(), diag = std::sqrt(2.0) * r;
    while (!pq.empty()) {
      const auto [d, c] = pq.top();
      pq.pop();
      if (d > dist_[c]) continue;
      const int i = c % W, j = c / W;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (!di && !dj) continue;
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= W || b >= H || !free(a, b)) continue;
          const double nd = d + (di && dj ? diag : r);
          if (nd < dist_[std::size_t(b) * W + a]) {
            dist_[std::size_t(b) * W + a] = nd;
            pq.push({nd, b * W + a});
          }
        }
    }
  }

  double grid_h(double x, double y) const {
    const OccupancyGrid& m = rq_.map;
    const int i = m.cell_x(x), j = m.cell_y(y);
    if (i < 0 || j < 0 || i >= m.width() || j >= m.height()) return kInf;
    // One cell diagonal less: the cells' centres, not the points, were joined.
    return std::max(0.0, dist_[std::size_t(j) * m.width() + i] - 2 * m.margin());
  }

  double heuristic(const Eigen::Ref<const Q>& q) const {
    const double g2 = grid_h(q[n_ + 1], q[n_ + 2]);
    if (!std::isfinite(g2)) return kInf;
    return pp_.heuristic_weight * std::max(g2, rs_distance(q));
  }

  std::uint64_t cell_key(const Eigen::Ref<const Q>& q, int dir) const {
    auto bin = [](double v, double cell) { return std::int64_t(std::floor(v / cell)); };
    std::uint64_t k = 1469598103934665603ull;
    auto mix = [&](std::int64_t v) {
      k ^= std::uint64_t(v) + 0x9e3779b97f4a7c15ull + (k << 6) + (k >> 2);
    };
    mix(bin(q[n_ + 1], pp_.cell));
    mix(bin(q[n_ + 2], pp_.cell));
    mix(bin(wrap(q[n_]) + kPi, pp_.heading_cell));
    for (int i = 0; i < n_; ++i) mix(bin(q[i], pp_.joint_cell));
    mix(dir);
    return k;
  }

  void push(int id, double h = -1) {
    if (h < 0) h = heuristic(Eigen::Map<const Q>(&pool_[nodes_[id].state], dim_));
    open_.push({nodes_[id].g + h, seq_++, id});
  }

  // The chain of nodes from the start, each primitive integrated again to sample it, then the
  // shot; waypoints every waypoint_spacing of the last trailer's travel, theta at the ends and
  // cusps.
  void assemble(int goal_node, const std::vector<Q>& shot, PlanResult& out) const {
    std::vector<int> chain;
    for (int id = goal_node; id >= 0; id = nodes_[id].parent) chain.push_back(id);
    std::reverse(chain.begin(), chain.end());
    std::vector<Q> states{rq_.start};
    std::vector<int> dirs{chain.size() > 1 ? nodes_[chain[1]].direction : shot_direction_};
    for (std::size_t k = 1; k < chain.size(); ++k) {
      const Node& nd = nodes_[chain[k]];
      Q q = states.back();
      std::vector<Q> trace;
      simulate(q, nd.direction, nd.kappa_from, nd.kappa, drivers_[nd.direction > 0 ? 0 : 1],
               pp_.step, &trace);
      for (Q& x : trace) states.push_back(std::move(x)), dirs.push_back(nd.direction);
    }
    for (const Q& x : shot) states.push_back(x), dirs.push_back(shot_direction_);
    if (dirs.size() > 1) dirs[0] = dirs[1];
    // Samples, segments and the last trailer's length.
    int seg = 0;
    double s = 0;
    for (std::size_t k = 0; k < states.size(); ++k) {
      if (k > 0 && dirs[k] != dirs[k - 1]) ++seg;
      if (k > 0) s += pp_.substep;
      out.s.push_back(s);
      out.direction.push_back(dirs[k]);
      out.segment.push_back(seg);
      out.states.push_back(states[k]);
      if (k > 0)
        out.length += std::hypot(states[k][n_ + 1] - states[k - 1][n_ + 1],
                                 states[k][n_ + 2] - states[k - 1][n_ + 2]);
    }
    out.cusps = seg;
    // Waypoints: the start, every waypoint_spacing of travel, the last sample before each cusp
    // (the cusp itself) and the goal.
    auto wp = [&](std::size_t k, bool with_theta) {
      Waypoint<double> w;
      w.x = states[k][n_ + 1];
      w.y = states[k][n_ + 2];
      if (with_theta) w.theta = states[k][n_];
      return w;
    };
    out.waypoints.push_back(wp(0, true));
    double since = 0;
    for (std::size_t k = 1; k < states.size(); ++k) {
      since += std::hypot(states[k][n_ + 1] - states[k - 1][n_ + 1],
                          states[k][n_ + 2] - states[k - 1][n_ + 2]);
      const bool cusp = k + 1 < states.size() && dirs[k + 1] != dirs[k];
      const bool last = k + 1 == states.size();
      if (last) break;
      if (cusp && since > 2e-3) {
        out.waypoints.push_back(wp(k, true));
        since = 0;
      } else if (!cusp && since >= pp_.waypoint_spacing) {
        out.waypoints.push_back(wp(k, false));
        since = 0;
      }
    }
    // The path ends where the planned motion ends: on the goal after a shot, else within the
    // goal tolerances of it. Bending the last centimetres onto the goal instead would ask for a
    // curvature no primitive has and leave that stretch unchecked against the map.
    const Q& end = states.back();
    Waypoint<double> g;
    g.x = end[n_ + 1], g.y = end[n_ + 2], g.theta = end[n_];
    const Waypoint<double>& prev = out.waypoints.back();
    if (out.waypoints.size() > 1 && !prev.theta &&
        std::hypot(prev.x - g.x, prev.y - g.y) < pp_.waypoint_spacing / 2)
      out.waypoints.pop_back();
    out.waypoints.push_back(g);
  }

  const PlanRequest& rq_;
  const PlannerParams& pp_;
  int n_, dim_;
  std::vector<double> limits_;
  std::vector<double> targets_;
  Driver drivers_[2];  // forward, backward
  double rho_{1};
  std::shared_ptr<ompl::base::ReedsSheppStateSpace> space_;
  std::vector<double> dist_;
  std::vector<double> pool_;
  std::vector<Node> nodes_;
  std::unordered_map<std::uint64_t, std::pair<double, int>> best_;
  std::vector<char> closed_;
  using Entry = std::tuple<double, long, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open_;
  long seq_{0};
  int shot_direction_{1};
};

}  // namespace

bool joints_within_limits(const Vehicle<double>& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const PlannerParams& params) noexcept {
  for (int i = 0; i < model.trailer_count(); ++i) {
    const double own = model.trailer(i).joint_limit;
    const double lim =
        std::min(std::isfinite(own) ? own : params.max_joint_angle, params.max_joint_angle) -
        params.joint_reserve;
    if (!(std::abs(q[i]) <= lim)) return false;
  }
  return true;
}

bool configuration_free(const PlanRequest& request, const Eigen::Ref<const Eigen::VectorXd>& q,
                        double clearance) noexcept {
  const int n = request.model.trailer_count();
  SegmentPose<double> poses[64];
  std::vector<SegmentPose<double>> many;
  SegmentPose<double>* p = poses;
  if (n + 1 > 64) {
    many.resize(std::size_t(n) + 1);
    p = many.data();
  }
  segment_poses(request.model, q, p);
  if (!footprint_free(request.map, request.tractor, p[0].posture, clearance)) return false;
  for (int i = 1; i <= n; ++i)
    if (!footprint_free(request.map, request.trailers[std::size_t(i - 1)], p[i].posture, clearance))
      return false;
  return true;
}

PlanResult plan(const PlanRequest& request, const PlannerParams& params) {
  const int n = request.model.trailer_count();
  if (int(request.trailers.size()) != n)
    throw PlanError("trailers", "must give one footprint per trailer (" + std::to_string(n) + ")",
                    std::to_string(request.trailers.size()) + " footprints");
  if (request.start.size() != n + 3)
    throw PlanError("start", "must have N + 3 entries", std::to_string(request.start.size()));
  Search search(request, params);
  return search.run();
}

}  // namespace ntrailer
