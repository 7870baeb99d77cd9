// A planner that knows the trailers: a hybrid A* search over the whole configuration q = [beta_1
// .. beta_N, theta_N, x_N, y_N] whose motion primitives are the nSNT kinematics (Eq. 10)
// integrated at constant curvature, forward and backward, with cusps where the search turns back.
// Every body's footprint is checked against the map at every integration step, every |beta_i|
// against its limit minus a reserve. Allocating, not real-time; deterministic (no randomness:
// the same request gives the same plan, bit for bit, unless the time limit cuts the search).
//
// Which segment drives a primitive, per direction sigma: where Eq. 36 holds (sigma L_hi < 0 for
// every joint) the joints are stable under the last trailer's motion, and a primitive drives the
// last trailer at constant curvature kappa_N (u_N = [kappa_N, sigma] per unit arc length, u_0 from
// Eq. 12); elsewhere the tractor drives at constant curvature kappa_0 (u_0 = [kappa_0, sigma]) and
// the trailers follow it stably, as a pulled train does. Either way the joint angles stay bounded
// along every primitive instead of folding within a few hitch offsets.
//
// Heuristic: the larger of the last trailer's Reeds-Shepp distance to the goal (OMPL's
// ReedsSheppStateSpace, turning radius 1 / the largest primitive curvature) and an obstacle-aware
// 2-D distance (Dijkstra on the map from the goal over the cells the last trailer's axle midpoint
// may occupy), times heuristic_weight. Expansion to the goal: a Reeds-Shepp shot for the last
// trailer, taken when all of its pieces run in the direction where the last trailer drives,
// simulated through the chain and checked like a primitive; else a node within the goal
// tolerances ends the search, and the path ends there (the follower's goal is the planned end).
#pragma once

#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/path/path.hpp>
#include <ntrailer/plan/map.hpp>

#include <cstdint>
#include <vector>

namespace ntrailer {

/// What the search may do and how finely it looks.
struct PlannerParams {
  double clearance{0.03};   ///< [m] kept around every footprint
  double time_limit{5.0};   ///< [s] of CPU at most
  double joint_reserve{0};  ///< [rad] kept below every joint limit (the guard's reserve)
  /// Largest |beta_i| [rad] a plan may use where a trailer has no limit of its own.
  double max_joint_angle{1.0};
  /// Share of the largest steady-turn curvature the primitives use (the rest is the follower's).
  double curvature_fraction{0.75};
  int curvatures{5};  ///< primitive curvatures per direction (odd: 0 included)
  /// |d kappa_N / ds| [1/m^2] where the last trailer drives: its curvature ramps at most this
  /// fast along a primitive (continuous curvature; a step would swing the front joints).
  double max_curvature_rate{10};
  double step{0.12};                     ///< [m] the driving segment's travel per primitive
  double substep{0.01};                  ///< [m] integration and collision-check step
  double cell{0.08};                     ///< [m] position cell of the search's closed set
  double heading_cell{0.1};              ///< [rad] heading cell
  double joint_cell{0.2};                ///< [rad] joint-angle cell
  double reverse_cost{1.2};              ///< cost factor of backward travel
  double cusp_cost{0.6};                 ///< [m] added at every change of direction
  double steer_cost{0.05};               ///< [m per 1/m] per change of curvature
  double heuristic_weight{2.5};          ///< inflation of the heuristic (weighted A*)
  double goal_position_tolerance{0.03};  ///< [m] of the last trailer's axle midpoint
  double goal_heading_tolerance{0.05};   ///< [rad] of theta_N
  double shot_distance{2.0};  ///< [m] a Reeds-Shepp shot is tried within this of the goal
  long max_expansions{400000};
  double waypoint_spacing{0.04};  ///< [m] of the last trailer's travel between waypoints
};

/// A planning problem: the vehicle (the controller's model), its shapes, the map, the start
/// configuration and the last trailer's goal posture.
struct PlanRequest {
  Vehicle<double> model;
  Footprint tractor;
  std::vector<Footprint> trailers;      ///< one per trailer, trailer 1 first
  OccupancyGrid map;                    ///< with its distance field computed
  StateVector<double, kDynamic> start;  ///< q(0) = [beta, theta_N, x_N, y_N]
  Posture<double> goal;                 ///< theta_N, x_N, y_N
};

/// A plan: the path for the follower (waypoints of the last trailer with theta at the first
/// waypoint, the cusps and the goal) and the planned motion, sampled every substep.
struct PlanResult {
  std::vector<Waypoint<double>> waypoints;
  std::vector<double> s;                              ///< [m] driving segment's travel
  std::vector<int> direction;                         ///< +1 forward, -1 backward
  std::vector<int> segment;                           ///< 0-based, +1 at every cusp
  std::vector<StateVector<double, kDynamic>> states;  ///< q at each sample
  int cusps{0};
  double length{0};    ///< [m] of the last trailer's path
  double cpu_time{0};  ///< [s] of planning
  long expansions{0};
  bool shot{false};  ///< the goal was reached by a Reeds-Shepp shot (exactly)
  double first_direction() const noexcept { return direction.empty() ? 1 : direction.front(); }
};

/// Joint-limit feasibility: whether every |beta_i| lies within its limit (the trailer's
/// joint_limit, else max_joint_angle) minus the reserve.
bool joints_within_limits(const Vehicle<double>& model, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const PlannerParams& params) noexcept;

/// Whether every body (tractor and trailers) at configuration q keeps `clearance` from the map
/// (footprint_free for each).
bool configuration_free(const PlanRequest& request, const Eigen::Ref<const Eigen::VectorXd>& q,
                        double clearance) noexcept;

/// Plans a path from request.start to request.goal. Throws PlanError: "start: ..." when the
/// start is in collision or beyond the joint limits, "goal: ..." when the goal posture leaves no
/// room for the last trailer, "goal: cannot be reached ..." when the search exhausts the
/// reachable configurations, "time_limit: ..." when it runs out of CPU time or expansions.
PlanResult plan(const PlanRequest& request, const PlannerParams& params);

}  // namespace ntrailer
