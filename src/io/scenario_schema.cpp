#include "scenario_schema.hpp"

#include <ntrailer/plan/map.hpp>

#include "csv_input.hpp"

#include <ntrailer/io/input.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>

namespace ntrailer::detail {
namespace {

// --- fields -------------------------------------------------------------------------------

/// A rule on one number; `ok == nullptr` means none beyond being a finite number.
struct Rule {
  bool (*ok)(double){nullptr};
  const char* text{""};
};
constexpr Rule kAny{};
constexpr Rule kPositive{[](double v) { return v > 0; }, "must be > 0"};
constexpr Rule kNonNegative{[](double v) { return v >= 0; }, "must be >= 0"};

template <class S>
using Member =
    std::variant<double S::*, int S::*, bool S::*, std::string S::*, std::optional<double> S::*>;

/// One key of a section: where it lives in the struct, its unit and its rule. A field that is not
/// required takes its default from the struct's own initialiser.
template <class S>
struct Field {
  const char* key;
  Member<S> member;
  const char* unit;
  Rule rule{};
  bool required{false};
  double lo{0}, hi{0};  ///< int fields: the inclusive range
};

template <class S>
using Table = std::vector<Field<S>>;

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

/// The keys of a section: the table's, with `more` after its first `after` keys (the order in
/// which "known keys" messages list them).
template <class S>
std::vector<std::string> keys_of(const Table<S>& table, std::vector<std::string> more = {},
                                 std::size_t after = std::size_t(-1)) {
  std::vector<std::string> k;
  for (const Field<S>& f : table) k.emplace_back(f.key);
  k.insert(k.begin() + std::ptrdiff_t(std::min(after, k.size())), more.begin(), more.end());
  return k;
}

std::string integer_range(double lo, double hi) {
  return "must be an integer in [" + got_number(lo) + ", " + got_number(hi) + "]";
}

template <class S>
void read_field(const Section& sec, const Field<S>& f, S& s, bool overlay) {
  if (!sec.has(f.key)) {
    if (f.required && !overlay) sec.node(f.key);  // throws "is required"
    return;
  }
  const std::string path = sec.child_path(f.key);
  auto checked = [&](double v) {
    if (f.rule.ok && !f.rule.ok(v)) fail(path, f.rule.text, got_number(v));
    return v;
  };
  std::visit(Overloaded{
                 [&](double S::*m) { s.*m = checked(sec.number(f.key)); },
                 [&](std::optional<double> S::*m) { s.*m = checked(sec.number(f.key)); },
                 [&](int S::*m) {
                   const double v = sec.number(f.key);
                   if (v != std::floor(v) || v < f.lo || v > f.hi)
                     fail(path, integer_range(f.lo, f.hi), got_number(v));
                   s.*m = int(v);
                 },
                 [&](bool S::*m) { s.*m = parse_flag(sec.node(f.key), path); },
                 [&](std::string S::*m) { s.*m = sec.text(f.key); },
             },
             f.member);
}

template <class S>
void read_fields(const Section& sec, const Table<S>& table, S& s, bool overlay) {
  for (const Field<S>& f : table) read_field(sec, f, s, overlay);
}

// Not inlined: GCC 12 inlines every table's writer into scenario_tree and then reports a false
// -Wmaybe-uninitialized inside nlohmann's to_json (a temporary it cannot follow).
template <class S>
[[gnu::noinline]] void write_fields(Tree& t, const Table<S>& table, const S& s) {
  for (const Field<S>& f : table)
    std::visit(Overloaded{
                   [&](double S::*m) {
                     if (std::isfinite(s.*m)) t[f.key] = s.*m;  // infinite: no limit, absent
                   },
                   [&](std::optional<double> S::*m) {
                     if (s.*m) t[f.key] = *(s.*m);
                   },
                   [&](int S::*m) { t[f.key] = s.*m; },
                   [&](bool S::*m) { t[f.key] = s.*m; },
                   [&](std::string S::*m) { t[f.key] = s.*m; },
               },
               f.member);
}

// --- tables -------------------------------------------------------------------------------

using T = TractorParams<double>;
const Table<T> kTractor{
    {"wheel_radius", &T::wheel_radius, "m", kAny, true},
    {"wheel_base", &T::wheel_base, "m", kAny, true},
    {"max_wheel_speed", &T::max_wheel_speed, "rad/s"},
};

using Tr = TrailerParams<double>;
const Table<Tr> kTrailer{
    {"length", &Tr::length, "m", kAny, true},
    {"hitch_offset", &Tr::hitch_offset, "m", kAny, true},
    {"joint_limit", &Tr::joint_limit, "rad"},
};

// A body's shape (vehicle.tractor.footprint, vehicle.trailers[i].footprint), around its axle
// midpoint; front + rear > 0 is checked after the table.
const Table<Footprint> kFootprint{
    {"front", &Footprint::front, "m", kAny, true},
    {"rear", &Footprint::rear, "m", kAny, true},
    {"width", &Footprint::width, "m", kPositive, true},
};

using V = VfoParams<double>;
const Table<V> kVfo{
    {"k_a", &V::k_a, "1/s", kAny, true},
    {"k_p", &V::k_p, "1/s", kAny, true},
    {"sigma", &V::sigma, "1", kAny, true},
    {"epsilon", &V::epsilon, "m/s"},
};
// Set-point (and the path's cusps and goal) only.
const Table<V> kVfoSetPoint{{"eta", &V::eta, "1/s", kAny, true}};
using C = ControllerParams<double>;
const Table<C> kStopRule{
    {"w", &C::w, "1", kAny, true},
    {"delta", &C::delta, "1", kAny, true},
};

// The comparators' blocks (compare/params.hpp); each rule as in the field's comment there.
using Np = NmpcParams;
const Table<Np> kNmpc{
    {"horizon", &Np::horizon, "1", kAny, false, 1, 500},
    {"step", &Np::step, "s", kPositive},
    {"rk4_substeps", &Np::rk4_substeps, "1", kAny, false, 1, 100},
    {"q_position", &Np::q_position, "1/m^2/s", kNonNegative},
    {"q_orientation", &Np::q_orientation, "1/rad^2/s", kNonNegative},
    {"q_joint", &Np::q_joint, "1/rad^2/s", kNonNegative},
    {"r_omega", &Np::r_omega, "1", kNonNegative},
    {"r_v", &Np::r_v, "1", kNonNegative},
    {"r_domega", &Np::r_domega, "1", kNonNegative},
    {"r_dv", &Np::r_dv, "1", kNonNegative},
    {"terminal_weight", &Np::terminal_weight, "1", kNonNegative},
    {"max_iterations", &Np::max_iterations, "1", kAny, false, 1, 10000},
    {"max_cpu_time", &Np::max_cpu_time, "s", kPositive},
    {"tolerance", &Np::tolerance, "1", kPositive},
    {"joint_limit_margin", &Np::joint_limit_margin, "rad", kNonNegative},
    {"solve_every", &Np::solve_every, "1", kAny, false, 1, 1e6},
    {"jackknife_limit", &Np::jackknife_limit, "rad",
     Rule{[](double v) { return v > 0 && v <= Constants<double>::pi(); },
          "must lie in (0, pi] (pi: off)"}},
};
using Lq = LqrParams;
const Table<Lq> kLqr{
    {"q_position", &Lq::q_position, "1", kNonNegative},
    {"q_orientation", &Lq::q_orientation, "1", kNonNegative},
    {"q_joint", &Lq::q_joint, "1", kNonNegative},
    {"r_omega", &Lq::r_omega, "1", kPositive},
    {"r_v", &Lq::r_v, "1", kPositive},
    {"terminal_weight", &Lq::terminal_weight, "1", kNonNegative},
};
using Pp = PurePursuitParams;
const Table<Pp> kPurePursuit{
    {"lookahead_time", &Pp::lookahead_time, "s", kPositive},
    {"min_lookahead", &Pp::min_lookahead, "m", kPositive},
    {"max_lookahead", &Pp::max_lookahead, "m", kPositive},
    {"regulated_min_radius", &Pp::regulated_min_radius, "m", kNonNegative},
    {"k_along", &Pp::k_along, "1/s", kNonNegative},
};
using Cp = ComparatorParams;
const Table<Cp> kPathDwell{{"path_dwell", &Cp::path_dwell, "s", kNonNegative}};

/// A key whose value is one of `names` (an enum's values in order): its index, or a refusal that
/// lists them, with a did-you-mean for a near miss.
std::size_t read_choice(const Section& sec, const std::string& key,
                        const std::vector<std::string>& names) {
  const std::string v = sec.text(key);
  for (std::size_t i = 0; i < names.size(); ++i)
    if (v == names[i]) return i;
  std::string rule = "must be ";
  for (std::size_t i = 0; i < names.size(); ++i)
    rule += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  if (const auto best = closest_name(v, names)) rule += "; did you mean '" + *best + "'?";
  fail(sec.child_path(key), rule, "'" + one_line(v) + "'");
}

const std::vector<std::string> kControllerTypes{"vfo", "nmpc", "lqr", "pure_pursuit"};
const std::vector<std::string> kNmpcHessians{"exact", "limited_memory"};
const std::vector<std::string> kNmpcTerminals{"riccati", "stage"};

void read_comparator(const Section& ctl, ComparatorParams& cp, bool path_task, bool overlay) {
  if (ctl.has("type")) cp.type = ControllerType(read_choice(ctl, "type", kControllerTypes));
  if (path_task)
    read_fields(ctl, kPathDwell, cp, overlay);
  else if (ctl.has("path_dwell"))
    fail(ctl.child_path("path_dwell"), "applies to the path task only",
         shown(ctl.node("path_dwell")));
  if (ctl.has("nmpc")) {
    std::vector<std::string> keys = keys_of(kNmpc, {"hessian"}, 14);
    keys.insert(keys.begin() + 10, "terminal_cost");
    const Section n = ctl.section("nmpc", keys);
    read_fields(n, kNmpc, cp.nmpc, overlay);
    if (n.has("hessian")) cp.nmpc.hessian = NmpcHessian(read_choice(n, "hessian", kNmpcHessians));
    if (n.has("terminal_cost"))
      cp.nmpc.terminal_cost = NmpcTerminal(read_choice(n, "terminal_cost", kNmpcTerminals));
  }
  if (ctl.has("lqr")) read_fields(ctl.section("lqr", keys_of(kLqr)), kLqr, cp.lqr, overlay);
  if (ctl.has("pure_pursuit"))
    read_fields(ctl.section("pure_pursuit", keys_of(kPurePursuit)), kPurePursuit, cp.pure_pursuit,
                overlay);
}

void write_comparator(Tree& t, const ComparatorParams& cp, bool path_task) {
  if (path_task) write_fields(t, kPathDwell, cp);
  Tree& n = t["nmpc"];
  for (const Field<Np>& f : kNmpc) {
    if (std::string(f.key) == "terminal_weight")
      n["terminal_cost"] = kNmpcTerminals[std::size_t(cp.nmpc.terminal_cost)];
    write_fields(n, Table<Np>{f}, cp.nmpc);
    if (std::string(f.key) == "tolerance")
      n["hessian"] = kNmpcHessians[std::size_t(cp.nmpc.hessian)];
  }
  write_fields(t["lqr"], kLqr, cp.lqr);
  write_fields(t["pure_pursuit"], kPurePursuit, cp.pure_pursuit);
}

using G = JointGuardParams<double>;
const Table<G> kJointGuard{
    {"guard", &G::guard, ""},
    {"recovery", &G::recovery, ""},
    {"block_factor", &G::block_factor, "1"},
    {"block_time", &G::block_time, "s"},
    {"release_fraction", &G::release_fraction, "1"},
    {"pull_up_speed", &G::pull_up_speed, "m/s"},
    {"max_pull_up_time", &G::max_pull_up_time, "s"},
    {"pull_up_alignment", &G::pull_up_alignment, "rad"},
    {"pull_up_gain", &G::pull_up_gain, "1/s"},
    {"pull_up_turn_fraction", &G::pull_up_turn_fraction, "1"},
    {"approach_distance", &G::approach_distance, "m"},
    {"approach_offset", &G::approach_offset, "m"},
    {"predictive_release", &G::predictive_release, ""},
    {"release_horizon", &G::release_horizon, "s"},
    {"release_check_interval", &G::release_check_interval, "s"},
    {"reserve", &G::reserve, "rad"},
};
// mode: filter only (written only then, so that a scale guard's echo is what it always was).
const Table<G> kJointGuardFilter{
    {"filter_rate", &G::filter_rate, "1/s", kPositive},
    {"filter_turn_length", &G::filter_turn_length, "m", kPositive},
};
const std::vector<std::string> kJointGuardLaws{"scale", "filter"};

using P = Posture<double>;
const Table<P> kPosture{
    {"theta", &P::theta, "rad", kAny, true},
    {"x", &P::x, "m", kAny, true},
    {"y", &P::y, "m", kAny, true},
};
const Table<P> kPostureOptional{
    {"theta", &P::theta, "rad"},
    {"x", &P::x, "m"},
    {"y", &P::y, "m"},
};

using E = EllipseTrajectory<double>;
const Table<E> kEllipse{
    {"ax", &E::ax, "m", {[](double v) { return v > 0; }, "must be > 0"}, true},
    {"ay", &E::ay, "m", {[](double v) { return v > 0; }, "must be > 0"}, true},
    {"omega",
     &E::omega,
     "rad/s",
     {[](double v) { return v != 0; },
      "must be non-zero for a persistently exciting reference (A2)"},
     true},
    {"phase", &E::phase, "rad"},
    {"cx", &E::cx, "m"},
    {"cy", &E::cy, "m"},
};
constexpr Rule kNonZero{[](double v) { return v != 0; }, "must be non-zero"};
using Li = LissajousTrajectory<double>;
const Table<Li> kLissajous{
    {"ax", &Li::ax, "m", kPositive, true},
    {"ay", &Li::ay, "m", kPositive, true},
    {"wx", &Li::wx, "rad/s", kNonZero, true},
    {"wy", &Li::wy, "rad/s", kNonZero, true},
    {"px", &Li::px, "rad"},
    {"py", &Li::py, "rad"},
    {"cx", &Li::cx, "m"},
    {"cy", &Li::cy, "m"},
};
using Ln = LineTrajectory<double>;
const Table<Ln> kLine{
    {"x0", &Ln::x0, "m"},
    {"y0", &Ln::y0, "m"},
    {"heading", &Ln::heading, "rad", kAny, true},
    {"speed",
     &Ln::speed,
     "m/s",
     {[](double v) { return v > 0; }, "must be > 0 for a persistently exciting reference (A2)"},
     true},
};
using Ci = CircleTrajectory<double>;
const Table<Ci> kCircle{
    {"cx", &Ci::cx, "m"},
    {"cy", &Ci::cy, "m"},
    {"radius", &Ci::radius, "m", kPositive, true},
    {"omega",
     &Ci::omega,
     "rad/s",
     {[](double v) { return v != 0; },
      "must be non-zero for a persistently exciting reference (A2)"},
     true},
    {"phase", &Ci::phase, "rad"},
};

using PL = PathLimits<double>;
const Table<PL> kPathLimits{
    {"max_speed", &PL::max_speed, "m/s"},
    {"min_speed", &PL::min_speed, "m/s"},
    {"max_acceleration", &PL::max_acceleration, "m/s^2"},
    {"max_lateral_acceleration", &PL::max_lateral_acceleration, "m/s^2"},
    {"max_curvature", &PL::max_curvature, "1/m"},
    {"wheel_speed_fraction", &PL::wheel_speed_fraction, "1"},
    {"max_joint_angle", &PL::max_joint_angle, "rad"},
    {"cusp_angle", &PL::cusp_angle, "rad"},
    {"resolution", &PL::resolution, "m"},
    {"min_spacing", &PL::min_spacing, "m"},
};
using PF = PathFollowerParams;
const Table<PF> kPathFollower{{"settle_timeout", &PF::settle_timeout, "s", kPositive}};

using Si = SimulationParams<double>;
const Table<Si> kSimulation{
    {"duration", &Si::duration, "s", kAny, true},
    {"control_period", &Si::control_period, "s"},
    {"substeps", &Si::substeps, "1", kAny, false, 1, 1e6},
};

using SO = SummaryOptions;
const Table<SO> kSummary{
    {"folding_angle", &SO::folding_angle, "rad", kPositive},
    {"feedback_error", &SO::feedback_error, ""},
};
// The tracking task's keys (set-point runs use controller.w and delta).
const Table<SO> kSummaryTracking{
    {"settling_time", &SO::settling_time, "s"},
    {"tracking_tolerance", &SO::tracking_tolerance, "m", kPositive},
    {"evaluation_window", &SO::evaluation_window, "s", kPositive},
    {"w", &SO::w, "1", {[](double v) { return v > 0 && v <= 1; }, "must lie in (0, 1]"}},
};

using Vi = VisionParams<double>;
const Table<Vi> kVision{
    {"enabled", &Vi::enabled, ""},
    {"latency", &Vi::latency, "s", kNonNegative},
    {"position_resolution", &Vi::position_resolution, "m", kNonNegative},
    {"orientation_resolution", &Vi::orientation_resolution, "rad", kNonNegative},
    {"position_noise", &Vi::position_noise, "m", kNonNegative},
    {"orientation_noise", &Vi::orientation_noise, "rad", kNonNegative},
    {"dropout", &Vi::dropout_probability, "1", kNonNegative},
};
using JE = JointEncoderParams<double>;
const Table<JE> kJointEncoders{
    {"enabled", &JE::enabled, ""},
    {"bits", &JE::bits, "1", kAny, false, 0, 32},
    {"noise", &JE::noise, "rad", kNonNegative},
    // An offset of a turn or more is a reading modulo 2 pi; past the double range of the
    // quantiser's x / step it would read NaN.
    {"offset",
     &JE::offset,
     "rad",
     {[](double v) { return std::abs(v) <= 2 * Constants<double>::pi(); },
      "must lie in [-2 pi, 2 pi]"}},
};
using WE = WheelEncoderParams<double>;
const Table<WE> kWheelEncoders{
    {"enabled", &WE::enabled, ""},
    {"pulses_per_revolution", &WE::pulses_per_revolution, "1", kAny, false, 1, double(1 << 30)},
    {"wheel_radius", &WE::wheel_radius, "m", kPositive},
    {"track", &WE::track, "m", kPositive},
};
using Es = EstimatorParams<double>;
const Table<Es> kEstimation{
    {"enabled", &Es::enabled, ""},
    {"vision_weight",
     &Es::vision_weight,
     "1",
     {[](double v) { return v >= 0 && v <= 1; }, "must lie in [0, 1] (w_1 + w_2 = 1, Eq. 42)"}},
    {"latency_compensation", &Es::latency_compensation, ""},
    {"angular_rate_noise", &Es::angular_rate_noise, "rad/s", kNonNegative},
    {"speed_noise", &Es::speed_noise, "m/s", kNonNegative},
    {"initial_orientation_std", &Es::initial_orientation_std, "rad", kPositive},
    {"initial_position_std", &Es::initial_position_std, "m", kPositive},
};
using Ac = ActuatorParams<double>;
const Table<Ac> kActuators{
    {"enabled", &Ac::enabled, ""},
    {"time_constant", &Ac::time_constant, "s", kNonNegative},
    {"max_wheel_speed", &Ac::max_wheel_speed, "rad/s", kPositive},
};
struct SpeedFactor {
  double right{1}, left{1};
};
const Table<SpeedFactor> kSpeedFactor{
    {"right", &SpeedFactor::right, "1", kPositive},
    {"left", &SpeedFactor::left, "1", kPositive},
};

// The physics plant (plant.hpp); plant.model, plant.trailer_masses and plant.file are read
// beside the table.
using Pl = PlantParams;
const Table<Pl> kPlant{
    {"timestep", &Pl::timestep, "s", kPositive},
    {"tractor_mass", &Pl::tractor_mass, "kg", kPositive},
    {"tractor_inertia", &Pl::tractor_inertia, "kg m^2", kPositive},
    {"trailer_mass", &Pl::trailer_mass, "kg", kPositive},
    {"trailer_inertia", &Pl::trailer_inertia, "kg m^2", kPositive},
    {"wheel_mass", &Pl::wheel_mass, "kg", kPositive},
    {"friction", &Pl::friction, "1", kPositive},
    {"motor_torque", &Pl::motor_torque, "N m", kPositive},
    {"motor_speed", &Pl::motor_speed, "rad/s", kPositive},
    {"motor_gain", &Pl::motor_gain, "N m s/rad", kPositive},
    {"support_offset", &Pl::support_offset, "m", kPositive},
};
const std::vector<std::string> kPlantModels{"kinematic", "mujoco"};
const std::vector<std::string> kPlantIntegrators{"implicit", "euler"};

// --- lists --------------------------------------------------------------------------------

bool is_elements(const YAML::Node& n) {
  return n.IsMap() && n.Tag() == kElementsTag;
}

/// The elements of the list at `path` that an edit addresses: "*" for all, else one index.
std::vector<std::size_t> addressed(const std::string& key, std::size_t size,
                                   const std::string& path) {
  std::vector<std::size_t> out;
  if (key == "*") {
    for (std::size_t i = 0; i < size; ++i) out.push_back(i);
    return out;
  }
  const std::size_t i = std::strtoull(key.c_str(), nullptr, 10);
  if (i >= size)
    throw ScenarioError(path + "[" + key + "]: index " + key + " is past the end of '" +
                        path.substr(path.find_last_of('.') + 1) + "' (" + std::to_string(size) +
                        " entries)");
  out.push_back(i);
  return out;
}

/// A list of numbers: a whole list, or (an edit) some of its elements.
void read_numbers(const Section& sec, const std::string& key, std::vector<double>& v,
                  bool overlay) {
  if (!sec.has(key)) return;
  const YAML::Node n = sec.node(key);
  if (!(overlay && is_elements(n))) {
    v = sec.numbers(key);
    return;
  }
  for (const auto& kv : n)
    for (std::size_t i : addressed(kv.first.Scalar(), v.size(), sec.child_path(key)))
      v[i] = parse_number(kv.second, sec.child_path(key) + "[" + std::to_string(i) + "]");
}

// --- sections -----------------------------------------------------------------------------

// A body's `footprint` in its section, when it has one (an edit changes the keys it gives).
void read_footprint(const Section& body, std::optional<Footprint>& f, bool overlay) {
  if (!body.has("footprint")) return;
  const Section s = body.section("footprint", keys_of(kFootprint));
  const bool edit = overlay && f.has_value();
  Footprint v = f.value_or(Footprint{});
  read_fields(s, kFootprint, v, edit);
  if (!(v.front + v.rear > 0))
    fail(s.child_path("front"),
         "must lie ahead of the rear end (front + rear > 0, rear = " + got_number(v.rear) + ")",
         got_number(v.front));
  f = v;
}

void write_footprint(Tree& t, const std::optional<Footprint>& f) {
  if (f) write_fields(t["footprint"], kFootprint, *f);
}

void read_vehicle(const Section& veh, Scenario& sc, bool overlay) {
  if (veh.has("tractor")) {
    const Section t = veh.section("tractor", keys_of(kTractor, {"footprint"}));
    read_fields(t, kTractor, sc.tractor, overlay);
    read_footprint(t, sc.tractor_footprint, overlay);
  } else if (!overlay) {
    veh.node("tractor");
  }
  if (!veh.has("trailers")) {
    if (!overlay) veh.node("trailers");
    return;
  }
  const YAML::Node trailers = veh.node("trailers");
  if (overlay && is_elements(trailers)) {
    for (const auto& kv : trailers)
      for (std::size_t i : addressed(kv.first.Scalar(), sc.trailers.size(), "vehicle.trailers")) {
        const Section t(kv.second, "vehicle.trailers[" + std::to_string(i) + "]",
                        keys_of(kTrailer, {"footprint"}));
        read_fields(t, kTrailer, sc.trailers[i], true);
        sc.trailer_footprints.resize(sc.trailers.size());
        read_footprint(t, sc.trailer_footprints[i], true);
      }
    return;
  }
  if (!trailers.IsSequence() || trailers.size() == 0)
    fail("vehicle.trailers", "must be a list of at least 1 trailer", shown(trailers));
  if (trailers.size() > std::size_t(kMaxScenarioTrailers))
    fail("vehicle.trailers",
         "must list at most " + std::to_string(kMaxScenarioTrailers) + " trailers",
         std::to_string(trailers.size()) + " trailers");
  sc.trailers.clear();
  sc.trailer_footprints.clear();
  for (std::size_t i = 0; i < trailers.size(); ++i) {
    TrailerParams<double> p;
    const Section t(trailers[i], "vehicle.trailers[" + std::to_string(i) + "]",
                    keys_of(kTrailer, {"footprint"}));
    read_fields(t, kTrailer, p, false);
    sc.trailers.push_back(p);
    std::optional<Footprint> f;
    read_footprint(t, f, false);
    sc.trailer_footprints.push_back(f);
  }
}

void write_vehicle(Tree& t, const Scenario& sc) {
  write_fields(t["tractor"], kTractor, sc.tractor);
  write_footprint(t["tractor"], sc.tractor_footprint);
  Tree& list = t["trailers"] = Tree::array();
  for (std::size_t i = 0; i < sc.trailers.size(); ++i) {
    Tree e = Tree::object();
    write_fields(e, kTrailer, sc.trailers[i]);
    if (i < sc.trailer_footprints.size()) write_footprint(e, sc.trailer_footprints[i]);
    list.push_back(e);
  }
}

// The task decides which keys apply: path runs use the set-point keys at cusps and the goal.
enum class TaskKind { set_point, tracking, path };
TaskKind task_of(const Scenario& sc) {
  return sc.path                                     ? TaskKind::path
         : sc.controller.vfo.task == Task::set_point ? TaskKind::set_point
                                                     : TaskKind::tracking;
}
const char* task_name(TaskKind k) {
  return k == TaskKind::path ? "path" : k == TaskKind::set_point ? "set_point" : "tracking";
}

void read_controller(const Section& ctl, Scenario& sc, TaskKind& task, bool overlay) {
  if (ctl.has("task") || !overlay) {
    const std::string name = ctl.text("task");
    if (name == "set_point")
      task = TaskKind::set_point;
    else if (name == "tracking")
      task = TaskKind::tracking;
    else if (name == "path")
      task = TaskKind::path;
    else
      fail("controller.task", "must be set_point, tracking or path", "'" + name + "'");
    sc.controller.vfo.task = task == TaskKind::set_point ? Task::set_point : Task::tracking;
  }
  // With a path, sigma may be left out: a plan sets each segment's direction, and resolve_scenario
  // requires it for waypoints.
  Table<V> vfo = kVfo;
  if (task == TaskKind::path)
    for (Field<V>& f : vfo)
      if (std::string(f.key) == "sigma") f.required = false;
  if (task == TaskKind::path && !overlay) sc.controller.vfo.sigma = 0;  // unset
  read_fields(ctl, vfo, sc.controller.vfo, overlay);
  if (task != TaskKind::tracking) {
    read_fields(ctl, kVfoSetPoint, sc.controller.vfo, overlay);
    read_fields(ctl, kStopRule, sc.controller, overlay);
  } else {
    for (const char* key : {"eta", "w", "delta"})
      if (ctl.has(key))
        fail(ctl.child_path(key), "applies to the set_point task only", shown(ctl.node(key)));
  }
  read_numbers(ctl, "lengths", sc.model_lengths, overlay);
  read_numbers(ctl, "hitch_offsets", sc.model_hitch_offsets, overlay);
  for (const char* key : {"wheel_radius", "wheel_base"}) {
    if (!ctl.has(key)) continue;
    const double v = ctl.number(key);
    if (!(v > 0)) fail(ctl.child_path(key), "must be > 0", got_number(v));
    (std::string(key) == "wheel_radius" ? sc.model_wheel_radius : sc.model_wheel_base) = v;
  }
  if (ctl.has("joint_guard")) {
    std::vector<std::string> keys = keys_of(kJointGuard, {"mode"});
    for (const Field<G>& f : kJointGuardFilter) keys.emplace_back(f.key);
    const Section g = ctl.section("joint_guard", keys);
    read_fields(g, kJointGuard, sc.joint_guard, overlay);
    if (g.has("mode")) sc.joint_guard.law = JointGuardLaw(read_choice(g, "mode", kJointGuardLaws));
    read_fields(g, kJointGuardFilter, sc.joint_guard, overlay);
  }
  read_comparator(ctl, sc.comparator, task == TaskKind::path, overlay);
}

const std::vector<std::string> kControllerKeys{
    "type",       "task",        "k_a",        "k_p",     "eta",           "sigma",
    "epsilon",    "w",           "delta",      "lengths", "hitch_offsets", "wheel_radius",
    "wheel_base", "joint_guard", "path_dwell", "nmpc",    "lqr",           "pure_pursuit"};

void write_controller(Tree& t, const Scenario& sc) {
  const TaskKind task = task_of(sc);
  t["type"] = to_string(sc.comparator.type);
  t["task"] = task_name(task);
  write_fields(t, kVfo, sc.controller.vfo);
  if (task != TaskKind::tracking) {
    write_fields(t, kVfoSetPoint, sc.controller.vfo);
    write_fields(t, kStopRule, sc.controller);
  }
  if (!sc.model_lengths.empty()) t["lengths"] = sc.model_lengths;
  if (!sc.model_hitch_offsets.empty()) t["hitch_offsets"] = sc.model_hitch_offsets;
  if (sc.model_wheel_radius) t["wheel_radius"] = *sc.model_wheel_radius;
  if (sc.model_wheel_base) t["wheel_base"] = *sc.model_wheel_base;
  write_fields(t["joint_guard"], kJointGuard, sc.joint_guard);
  if (sc.joint_guard.law == JointGuardLaw::filter) {
    t["joint_guard"]["mode"] = kJointGuardLaws[std::size_t(sc.joint_guard.law)];
    write_fields(t["joint_guard"], kJointGuardFilter, sc.joint_guard);
  }
  write_comparator(t, sc.comparator, task == TaskKind::path);
}

// reference.trajectory: its type picks the table (closed-form kinds) or the data reader.
const char* const kTrajectoryTypes = "ellipse, lissajous, line, circle, unicycle or samples";

template <class K>
void read_kind(const YAML::Node& n, const std::string& path, const Table<K>& table,
               ReferenceSpec& spec, bool same_kind, bool overlay) {
  K k = same_kind ? std::get<K>(spec) : K{};
  read_fields(Section(n, path, keys_of(table, {"type"}, 0)), table, k, overlay && same_kind);
  spec = k;
}

std::vector<UnicycleInputSample<double>> read_input_list(const YAML::Node& list,
                                                         const std::string& where) {
  if (!list.IsSequence()) fail(where, "must be a list of [t, omega, v]", shown(list));
  std::vector<UnicycleInputSample<double>> samples;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = where + "[" + std::to_string(i) + "]";
    if (!list[i].IsSequence() || list[i].size() != 3)
      fail(item, "must be [t, omega, v]", shown(list[i]));
    samples.push_back({parse_number(list[i][0], item + ".t"),
                       parse_number(list[i][1], item + ".omega"),
                       parse_number(list[i][2], item + ".v")});
  }
  return samples;
}

void read_unicycle(const YAML::Node& n, const std::string& path, ReferenceSpec& spec,
                   bool same_kind, bool overlay, const std::string& base_dir) {
  const Section s(n, path, {"type", "start", "inputs", "file", "segments", "blend"});
  UnicycleSpec u = same_kind ? std::get<UnicycleSpec>(spec) : UnicycleSpec{};
  const bool edit = overlay && same_kind;
  if (s.has("start"))
    read_fields(s.section("start", keys_of(kPosture)), kPosture, u.start, edit);
  else if (!edit)
    s.node("start");
  const int forms = int(s.has("inputs")) + int(s.has("file")) + int(s.has("segments"));
  if (forms > 1 || (forms == 0 && !edit))
    fail(path,
         "needs exactly one of inputs (a list of [t, omega, v]), file (a CSV with columns t, "
         "omega, v) or segments (a list of [duration, omega, v])",
         forms == 0 ? "none" : std::to_string(forms) + " of them");
  if (s.has("blend") && !s.has("segments") && !(edit && !u.segments.empty()))
    fail(s.child_path("blend"), "applies to segments only", shown(s.node("blend")));
  if (s.has("inputs")) {
    u.inputs = read_input_list(s.node("inputs"), s.child_path("inputs"));
    u.segments.clear();
    u.file.clear();
  } else if (s.has("file")) {
    const std::string where = s.child_path("file");
    u.file = resolve_file(base_dir, s.text("file"));
    auto cols = read_csv_columns(u.file, where, {"t", "omega", "v"}, {});
    u.inputs.clear();
    for (std::size_t i = 0; i < cols["t"].size(); ++i)
      u.inputs.push_back({cols["t"][i], cols["omega"][i], cols["v"][i]});
    u.segments.clear();
  } else if (s.has("segments")) {
    const std::string where = s.child_path("segments");
    const YAML::Node list = s.node("segments");
    if (!list.IsSequence() || list.size() == 0)
      fail(where, "must be a list of [duration, omega, v]", shown(list));
    u.segments.clear();
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = where + "[" + std::to_string(i) + "]";
      if (!list[i].IsSequence() || list[i].size() != 3)
        fail(item, "must be [duration, omega, v]", shown(list[i]));
      u.segments.push_back({parse_number(list[i][0], item + ".duration"),
                            parse_number(list[i][1], item + ".omega"),
                            parse_number(list[i][2], item + ".v")});
    }
    u.inputs.clear();
    u.file.clear();
    if (!s.has("blend") && !edit) u.blend = 1;
  }
  if (s.has("blend")) {
    u.blend = s.number("blend");
    if (!(u.blend > 0)) fail(s.child_path("blend"), "must be > 0", got_number(u.blend));
  }
  spec = u;
}

void read_samples(const YAML::Node& n, const std::string& path, ReferenceSpec& spec, bool same_kind,
                  bool overlay, const std::string& base_dir) {
  const Section s(n, path, {"type", "file", "samples", "smoothing"});
  SamplesSpec m = same_kind ? std::get<SamplesSpec>(spec) : SamplesSpec{};
  const bool edit = overlay && same_kind;
  if (s.has("file") && s.has("samples"))
    fail(path, "needs one of file (a CSV with columns t, x, y[, theta]) or samples", "both");
  if (s.has("file")) {
    const std::string where = s.child_path("file");
    m.file = resolve_file(base_dir, s.text("file"));
    auto cols = read_csv_columns(m.file, where, {"t", "x", "y"}, {"theta"});
    m.t = cols["t"], m.x = cols["x"], m.y = cols["y"], m.theta = cols["theta"];
  } else if (s.has("samples")) {
    const std::string where = s.child_path("samples");
    const YAML::Node list = s.node("samples");
    if (!list.IsSequence()) fail(where, "must be a list of [t, x, y] or [t, x, y, theta]", "x");
    m = SamplesSpec{{}, {}, {}, {}, m.smoothing, {}};
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = where + "[" + std::to_string(i) + "]";
      const std::size_t k = list[i].IsSequence() ? list[i].size() : 0;
      if (k != 3 && k != 4) fail(item, "must be [t, x, y] or [t, x, y, theta]", shown(list[i]));
      if (i > 0 && (k == 4) != !m.theta.empty())
        fail(item, "must have theta like the samples before", shown(list[i]));
      m.t.push_back(parse_number(list[i][0], item + ".t"));
      m.x.push_back(parse_number(list[i][1], item + ".x"));
      m.y.push_back(parse_number(list[i][2], item + ".y"));
      if (k == 4) m.theta.push_back(parse_number(list[i][3], item + ".theta"));
    }
    if (m.t.size() < 2) fail(where, "must hold at least 2 samples", std::to_string(m.t.size()));
  } else if (!edit) {
    s.node("file");  // "is required"
  }
  if (s.has("smoothing")) {
    m.smoothing = s.number("smoothing");
    if (!(m.smoothing >= 0))
      fail(s.child_path("smoothing"), "must be >= 0", got_number(m.smoothing));
  } else if (!edit) {
    m.smoothing = 0;
  }
  spec = m;
}

void read_trajectory(const Section& ref, Scenario& sc, bool overlay, const std::string& base_dir) {
  const YAML::Node n = ref.node("trajectory");
  const std::string path = ref.child_path("trajectory");
  if (!n.IsMap()) fail(path, "must be a mapping", shown(n));
  static const char* const kinds[] = {"",       "ellipse",  "lissajous", "line",
                                      "circle", "unicycle", "samples"};
  const std::size_t current = sc.reference_spec.index();
  std::string type;
  if (n["type"]) {
    type = n["type"].IsScalar() ? n["type"].Scalar() : shown(n["type"]);
  } else if (overlay && current > 0) {
    type = kinds[current];
  } else {
    fail(path + ".type", std::string("is required (") + kTrajectoryTypes + ")", "nothing");
  }
  const auto same = [&](std::size_t k) { return current == k; };
  if (type == "ellipse") return read_kind(n, path, kEllipse, sc.reference_spec, same(1), overlay);
  if (type == "lissajous")
    return read_kind(n, path, kLissajous, sc.reference_spec, same(2), overlay);
  if (type == "line") return read_kind(n, path, kLine, sc.reference_spec, same(3), overlay);
  if (type == "circle") return read_kind(n, path, kCircle, sc.reference_spec, same(4), overlay);
  if (type == "unicycle")
    return read_unicycle(n, path, sc.reference_spec, same(5), overlay, base_dir);
  if (type == "samples")
    return read_samples(n, path, sc.reference_spec, same(6), overlay, base_dir);
  fail(path + ".type", "must be one of: ellipse, lissajous, line, circle, unicycle, samples",
       "'" + type + "'");
}

Tree trajectory_tree(const ReferenceSpec& spec) {
  Tree t = Tree::object();
  if (const auto* e = std::get_if<EllipseTrajectory<double>>(&spec)) {
    t["type"] = "ellipse";
    write_fields(t, kEllipse, *e);
  } else if (const auto* l = std::get_if<LissajousTrajectory<double>>(&spec)) {
    t["type"] = "lissajous";
    write_fields(t, kLissajous, *l);
  } else if (const auto* ln = std::get_if<LineTrajectory<double>>(&spec)) {
    t["type"] = "line";
    write_fields(t, kLine, *ln);
  } else if (const auto* c = std::get_if<CircleTrajectory<double>>(&spec)) {
    t["type"] = "circle";
    write_fields(t, kCircle, *c);
  } else if (const auto* u = std::get_if<UnicycleSpec>(&spec)) {
    t["type"] = "unicycle";
    write_fields(t["start"], kPosture, u->start);
    if (!u->segments.empty()) {
      Tree& segs = t["segments"] = Tree::array();
      for (const auto& s : u->segments) segs.push_back({s.duration, s.omega, s.v});
      t["blend"] = u->blend;
    } else {
      Tree& in = t["inputs"] = Tree::array();
      for (const auto& s : u->inputs) in.push_back({s.t, s.omega, s.v});
    }
  } else if (const auto* m = std::get_if<SamplesSpec>(&spec)) {
    t["type"] = "samples";
    Tree& list = t["samples"] = Tree::array();
    for (std::size_t i = 0; i < m->t.size(); ++i) {
      Tree row = {m->t[i], m->x[i], m->y[i]};
      if (!m->theta.empty()) row.push_back(m->theta[i]);
      list.push_back(row);
    }
    t["smoothing"] = m->smoothing;
  }
  return t;
}

std::vector<Waypoint<double>> read_waypoint_list(const Section& p) {
  const YAML::Node list = p.node("waypoints");
  if (!list.IsSequence())
    fail(p.child_path("waypoints"), "must be a list of waypoints", shown(list));
  std::vector<Waypoint<double>> wps;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = p.child_path("waypoints") + "[" + std::to_string(i) + "]";
    Waypoint<double> w;
    if (list[i].IsSequence()) {
      if (list[i].size() != 2 && list[i].size() != 3)
        fail(item, "must be [x, y], [x, y, theta] or a mapping {x, y, theta, time}",
             "a list of " + std::to_string(list[i].size()));
      w.x = parse_number(list[i][0], item + "[0]");
      w.y = parse_number(list[i][1], item + "[1]");
      if (list[i].size() == 3) w.theta = parse_number(list[i][2], item + "[2]");
    } else {
      const Section m(list[i], item, {"x", "y", "theta", "time"});
      w.x = m.number("x");
      w.y = m.number("y");
      if (m.has("theta")) w.theta = m.number("theta");
      if (m.has("time")) w.time = m.number("time");
    }
    wps.push_back(w);
  }
  return wps;
}

void read_path(const Section& ref, Scenario& sc, bool overlay, const std::string& base_dir) {
  const Section p = ref.section("path", {"waypoints", "file", "limits", "settle_timeout"});
  if (!sc.path) sc.path.emplace();
  PathScenario& ps = *sc.path;
  const bool edit = overlay && !ps.waypoints.empty();
  if (p.has("waypoints") && p.has("file"))
    fail(p.child_path("waypoints"),
         "exactly one of waypoints (a list) or file (a CSV with columns x, y[, theta][, time]) "
         "is needed",
         "both");
  if (p.has("waypoints")) {
    ps.waypoints = read_waypoint_list(p);
  } else if (p.has("file")) {
    auto cols = read_csv_columns(resolve_file(base_dir, p.text("file")), p.child_path("file"),
                                 {"x", "y"}, {"theta", "time"});
    ps.waypoints.clear();
    for (std::size_t i = 0; i < cols["x"].size(); ++i) {
      Waypoint<double> w;
      w.x = cols["x"][i];
      w.y = cols["y"][i];
      if (!cols["theta"].empty()) w.theta = cols["theta"][i];
      if (!cols["time"].empty()) w.time = cols["time"][i];
      ps.waypoints.push_back(w);
    }
  } else if (!edit) {
    fail(p.child_path("waypoints"),
         "exactly one of waypoints (a list) or file (a CSV with columns x, y[, theta][, time]) "
         "is needed",
         "neither");
  }
  if (p.has("limits")) {
    const Section s = p.section("limits", keys_of(kPathLimits));
    read_fields(s, kPathLimits, ps.follower.limits, overlay);
    require(check_path_limits(ps.follower.limits), s.child_path(""));
  }
  read_fields(p, kPathFollower, ps.follower, overlay);
}

Tree path_tree(const PathScenario& ps) {
  Tree t = Tree::object();
  Tree& wps = t["waypoints"] = Tree::array();
  for (const Waypoint<double>& w : ps.waypoints) {
    Tree x = {{"x", w.x}, {"y", w.y}};
    if (w.theta) x["theta"] = *w.theta;
    if (w.time) x["time"] = *w.time;
    wps.push_back(x);
  }
  write_fields(t["limits"], kPathLimits, ps.follower.limits);
  write_fields(t, kPathFollower, ps.follower);
  return t;
}

// reference.plan: a path planned at load time from a map and obstacles to the goal.
const Table<PlanSpec> kPlan{
    {"clearance", &PlanSpec::clearance, "m", kNonNegative},
    // Bounded, like every run's cost: an hour of CPU at most (the search is also capped in
    // expansions).
    {"time_limit",
     &PlanSpec::time_limit,
     "s",
     {[](double v) { return v > 0 && v <= 3600; }, "must lie in (0, 3600]"}},
    {"resolution", &PlanSpec::resolution, "m", kPositive},
};
const std::vector<std::string> kPlanKeys{"map",        "obstacles",  "goal",   "clearance",
                                         "time_limit", "resolution", "limits", "settle_timeout"};

std::vector<std::vector<Vec2<double>>> read_obstacles(const Section& p) {
  const std::string where = p.child_path("obstacles");
  const YAML::Node list = p.node("obstacles");
  if (!list.IsSequence())
    fail(where, "must be a list of polygons, each a list of [x, y]", shown(list));
  std::vector<std::vector<Vec2<double>>> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item = where + "[" + std::to_string(i) + "]";
    if (!list[i].IsSequence() || list[i].size() < 3)
      fail(item, "must be a polygon of at least 3 vertices [x, y]", shown(list[i]));
    std::vector<Vec2<double>> poly;
    for (std::size_t k = 0; k < list[i].size(); ++k) {
      const std::string v = item + "[" + std::to_string(k) + "]";
      if (!list[i][k].IsSequence() || list[i][k].size() != 2)
        fail(v, "must be [x, y]", shown(list[i][k]));
      poly.emplace_back(parse_number(list[i][k][0], v + "[0]"),
                        parse_number(list[i][k][1], v + "[1]"));
    }
    out.push_back(std::move(poly));
  }
  return out;
}

void read_plan(const Section& ref, Scenario& sc, bool overlay, const std::string& base_dir) {
  const Section p = ref.section("plan", kPlanKeys);
  if (!sc.path) sc.path.emplace();
  PathScenario& ps = *sc.path;
  const bool edit = overlay && ps.plan_spec.has_value();
  if (!ps.plan_spec) ps.plan_spec.emplace();
  PlanSpec& spec = *ps.plan_spec;
  if (p.has("map")) {
    spec.map = resolve_file(base_dir, p.text("map"));
    spec.map_grid =
        std::make_shared<const OccupancyGrid>(read_ros_map(spec.map, p.child_path("map")));
  }
  if (p.has("obstacles")) spec.obstacles = read_obstacles(p);
  if (!edit && spec.map.empty() && spec.obstacles.empty())
    fail(p.path(), "needs a map (a map_server YAML file) or obstacles (polygons), or both",
         "neither");
  if (p.has("goal"))
    read_fields(p.section("goal", keys_of(kPosture)), kPosture, spec.goal, edit);
  else if (!edit)
    p.node("goal");
  read_fields(p, kPlan, spec, edit);
  if (p.has("limits")) {
    const Section s = p.section("limits", keys_of(kPathLimits));
    read_fields(s, kPathLimits, ps.follower.limits, overlay);
    require(check_path_limits(ps.follower.limits), s.child_path(""));
  }
  read_fields(p, kPathFollower, ps.follower, overlay);
}

Tree plan_tree(const PathScenario& ps) {
  const PlanSpec& spec = *ps.plan_spec;
  Tree t = Tree::object();
  if (!spec.map.empty()) t["map"] = spec.map;
  if (!spec.obstacles.empty()) {
    Tree& list = t["obstacles"] = Tree::array();
    for (const auto& poly : spec.obstacles) {
      Tree pt = Tree::array();
      for (const Vec2<double>& v : poly) pt.push_back({v.x(), v.y()});
      list.push_back(pt);
    }
  }
  write_fields(t["goal"], kPosture, spec.goal);
  write_fields(t, kPlan, spec);
  write_fields(t["limits"], kPathLimits, ps.follower.limits);
  write_fields(t, kPathFollower, ps.follower);
  return t;
}

void read_reference(const Section& ref, Scenario& sc, TaskKind task, bool overlay,
                    const std::string& base_dir) {
  if (task == TaskKind::path) {
    for (const char* key : {"set_point", "trajectory"})
      if (ref.has(key))
        fail(ref.child_path(key), "does not apply to the path task (reference.path)",
             shown(ref.node(key)));
    if (ref.has("path") && ref.has("plan"))
      fail("reference.plan", "excludes reference.path (give waypoints or a plan, not both)",
           "a plan");
    if (ref.has("plan")) {
      if (sc.path && !sc.path->plan_spec) sc.path.reset();  // a plan replaces waypoints
      read_plan(ref, sc, overlay, base_dir);
      return;
    }
    if (ref.has("path") && sc.path) sc.path->plan_spec.reset(), sc.path->planned.reset();
    if (ref.has("path") || !overlay) read_path(ref, sc, overlay, base_dir);
    return;
  }
  sc.path.reset();
  if (ref.has("plan"))
    fail("reference.plan", "applies to the path task only (controller.task: path)", "a plan");
  if (ref.has("path"))
    fail("reference.path", "applies to the path task only (controller.task: path)", "a path");
  if (task == TaskKind::set_point) {
    if (ref.has("trajectory"))
      fail("reference.trajectory", "applies to the tracking task only", "a trajectory");
    if (!ref.has("set_point") && overlay) return;
    const Section s = ref.section("set_point", keys_of(kPosture));
    SetPoint<double> sp;
    if (const auto* old = std::get_if<SetPoint<double>>(&sc.reference_spec)) sp = *old;
    read_fields(s, kPosture, sp.posture, overlay);
    sc.reference_spec = sp;
    return;
  }
  if (ref.has("set_point"))
    fail("reference.set_point", "applies to the set_point task only", "a set-point");
  if (!ref.has("trajectory") && overlay) return;
  read_trajectory(ref, sc, overlay, base_dir);
}

void write_reference(Tree& t, const Scenario& sc) {
  if (sc.path && sc.path->plan_spec) {
    t["plan"] = plan_tree(*sc.path);
  } else if (sc.path) {
    t["path"] = path_tree(*sc.path);
  } else if (const auto* sp = std::get_if<SetPoint<double>>(&sc.reference_spec)) {
    write_fields(t["set_point"], kPosture, sp->posture);
  } else {
    t["trajectory"] = trajectory_tree(sc.reference_spec);
  }
}

void read_initial(const Section& ini, Scenario& sc, bool overlay) {
  if (!overlay) ini.node("beta");
  read_numbers(ini, "beta", sc.initial_beta, overlay);
  read_fields(ini, kPosture, sc.initial_posture, overlay);
}

void write_initial(Tree& t, const Scenario& sc) {
  t["beta"] = sc.initial_beta;
  write_fields(t, kPosture, sc.initial_posture);
}

void read_summary(const Section& sum, Scenario& sc, TaskKind task, bool overlay) {
  if (task == TaskKind::set_point)
    for (const auto& f : kSummaryTracking)
      if (sum.has(f.key))
        fail(sum.child_path(f.key),
             "applies to the tracking task only (set-point uses controller.w and delta)",
             shown(sum.node(f.key)));
  read_fields(sum, kSummary, sc.summary, overlay);
  read_fields(sum, kSummaryTracking, sc.summary, overlay);
}

void write_summary(Tree& t, const Scenario& sc) {
  write_fields(t, kSummary, sc.summary);
  if (task_of(sc) != TaskKind::set_point) write_fields(t, kSummaryTracking, sc.summary);
}

// A model section present in the file is on unless it says `enabled: false`.
template <class S>
void read_model(const Section& parent, const std::string& key, const Table<S>& table,
                const std::vector<std::string>& keys, S& s, bool overlay) {
  if (!parent.has(key)) return;
  const Section sec = parent.section(key, keys);
  if (!overlay) s.enabled = true;
  read_fields(sec, table, s, overlay);
}

void read_sensors(const Section& sen, Scenario& sc, bool overlay) {
  TestbedParams<double>& tb = sc.testbed;
  if (sen.has("vision")) {
    const std::vector<std::string> keys = keys_of(kVision, {"period", "rate"}, 1);
    read_model(sen, "vision", kVision, keys, tb.vision, overlay);
    const Section v = sen.section("vision", keys);
    if (v.has("period") && v.has("rate"))
      fail(v.child_path("rate"), "excludes period (give one of them)", shown(v.node("rate")));
    for (const char* key : {"period", "rate"}) {
      if (!v.has(key)) continue;
      const double x = v.number(key);
      if (!(x > 0)) fail(v.child_path(key), "must be > 0", got_number(x));
      sc.vision_period.reset(), sc.vision_rate.reset();
      (std::string(key) == "period" ? sc.vision_period : sc.vision_rate) = x;
    }
  }
  if (sen.has("joint_encoders")) {
    const std::vector<std::string> keys = keys_of(kJointEncoders, {"offsets"});
    read_model(sen, "joint_encoders", kJointEncoders, keys, tb.joint_encoders, overlay);
    const Section j = sen.section("joint_encoders", keys);
    std::vector<double> offsets(tb.joint_offsets.data(),
                                tb.joint_offsets.data() + tb.joint_offsets.size());
    read_numbers(j, "offsets", offsets, overlay);
    tb.joint_offsets =
        Eigen::Map<const Eigen::VectorXd>(offsets.data(), Eigen::Index(offsets.size()));
  }
  if (sen.has("wheel_encoders"))
    read_model(sen, "wheel_encoders", kWheelEncoders, keys_of(kWheelEncoders), tb.wheel_encoders,
               overlay);
}

void write_sensors(Tree& t, const Scenario& sc) {
  const TestbedParams<double>& tb = sc.testbed;
  Tree& v = t["vision"];
  write_fields(v, kVision, tb.vision);
  v["period"] = double(tb.vision.period_steps) * sc.simulation.control_period;
  Tree& j = t["joint_encoders"];
  write_fields(j, kJointEncoders, tb.joint_encoders);
  if (tb.joint_offsets.size() > 0)
    j["offsets"] = std::vector<double>(tb.joint_offsets.data(),
                                       tb.joint_offsets.data() + tb.joint_offsets.size());
  write_fields(t["wheel_encoders"], kWheelEncoders, tb.wheel_encoders);
}

void read_estimation(const Section& top, Scenario& sc, bool overlay) {
  EstimatorParams<double>& p = sc.testbed.estimator;
  const std::vector<std::string> keys = keys_of(kEstimation, {"method", "odometry"}, 1);
  std::vector<std::string> all = keys;
  all.emplace_back("initial_error");
  read_model(top, "estimation", kEstimation, all, p, overlay);
  if (!top.has("estimation")) return;
  const Section e = top.section("estimation", all);
  if (e.has("odometry") || !overlay) {
    const std::string odo = e.text_or("odometry", "pbe");
    if (odo == "pbe")
      p.source = OdometrySource::prediction;
    else if (odo == "mbe")
      p.source = OdometrySource::measurement;
    else
      fail(e.child_path("odometry"), "must be pbe or mbe", "'" + odo + "'");
  }
  if (e.has("method") || !overlay) {
    const std::string method = e.text_or("method", "complementary");
    if (method == "complementary")
      p.method = EstimationMethod::complementary;
    else if (method == "ekf")
      p.method = EstimationMethod::ekf;
    else
      fail(e.child_path("method"), "must be complementary or ekf", "'" + method + "'");
  }
  if (e.has("initial_error"))
    read_fields(e.section("initial_error", keys_of(kPostureOptional)), kPostureOptional,
                p.initial_error, overlay);
}

void write_estimation(Tree& t, const Scenario& sc) {
  const EstimatorParams<double>& p = sc.testbed.estimator;
  write_fields(t, kEstimation, p);
  t["method"] = p.method == EstimationMethod::ekf ? "ekf" : "complementary";
  t["odometry"] = p.source == OdometrySource::measurement ? "mbe" : "pbe";
  write_fields(t["initial_error"], kPostureOptional, p.initial_error);
}

void read_actuators(const Section& top, Scenario& sc, bool overlay) {
  ActuatorParams<double>& p = sc.testbed.actuators;
  const std::vector<std::string> keys = keys_of(kActuators, {"speed_factor"});
  read_model(top, "actuators", kActuators, keys, p, overlay);
  if (!top.has("actuators")) return;
  const Section a = top.section("actuators", keys);
  if (!a.has("speed_factor")) return;
  SpeedFactor f{p.right_speed_factor, p.left_speed_factor};
  if (a.node("speed_factor").IsMap()) {
    read_fields(a.section("speed_factor", keys_of(kSpeedFactor)), kSpeedFactor, f, overlay);
  } else {
    const double k = a.number("speed_factor");
    if (!(k > 0)) fail(a.child_path("speed_factor"), "must be > 0", got_number(k));
    f = {k, k};
  }
  p.right_speed_factor = f.right, p.left_speed_factor = f.left;
}

void write_actuators(Tree& t, const Scenario& sc) {
  const ActuatorParams<double>& p = sc.testbed.actuators;
  write_fields(t, kActuators, p);
  write_fields(t["speed_factor"], kSpeedFactor,
               SpeedFactor{p.right_speed_factor, p.left_speed_factor});
}

std::uint64_t read_seed(const Section& top) {
  const YAML::Node n = top.node("seed");
  const std::string s = n.IsScalar() ? n.Scalar() : "";
  const bool digits = !s.empty() && s.size() <= 20 &&
                      std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(s.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE) fail("seed", "must be an integer in [0, 2^64)", shown(n));
  return std::uint64_t(v);
}

void read_plant(const Section& top, Scenario& sc, bool overlay, const std::string& base_dir) {
  if (!top.has("plant")) return;
  const std::vector<std::string> keys = keys_of(kPlant, {"model", "integrator"}, 0);
  std::vector<std::string> all = keys;
  all.insert(all.end(), {"trailer_masses", "file"});
  const Section pl = top.section("plant", all);
  PlantParams& p = sc.plant;
  if (pl.has("model")) p.model = PlantModel(read_choice(pl, "model", kPlantModels));
  if (pl.has("integrator"))
    p.integrator = PlantIntegrator(read_choice(pl, "integrator", kPlantIntegrators));
  read_fields(pl, kPlant, p, overlay);
  read_numbers(pl, "trailer_masses", p.trailer_masses, overlay);
  if (pl.has("file")) {
    p.file = pl.text("file");
    p.xml =
        read_bounded_file(resolve_file(base_dir, p.file), kMaxDataFileBytes, pl.child_path("file"));
  }
  if (p.model == PlantModel::kinematic)
    for (const std::string& k : all)
      if (k != "model" && pl.has(k))
        fail(pl.child_path(k), "applies to plant.model: mujoco only", shown(pl.node(k)));
}

// The kinematic plant has no keys but its name; the physics plant all of them.
void write_plant(Tree& t, const Scenario& sc) {
  const PlantParams& p = sc.plant;
  t["model"] = kPlantModels[std::size_t(p.model)];
  if (p.model == PlantModel::kinematic) return;
  t["integrator"] = kPlantIntegrators[std::size_t(p.integrator)];
  write_fields(t, kPlant, p);
  if (!p.trailer_masses.empty()) t["trailer_masses"] = p.trailer_masses;
  if (!p.file.empty()) t["file"] = p.file;
}

const std::vector<std::string> kTopKeys{
    "name",    "description", "vehicle", "controller", "reference", "initial", "simulation",
    "summary", "seed",        "sensors", "estimation", "actuators", "plant"};

}  // namespace

void read_scenario_tree(const YAML::Node& root, Scenario& sc, const ReadContext& cx) {
  const bool overlay = cx.overlay;
  const Section top(root, "", kTopKeys);
  if (top.has("name")) sc.name = top.text("name");
  if (top.has("description")) sc.description = top.text("description");
  if (top.has("vehicle") || !overlay)
    read_vehicle(top.section("vehicle", {"tractor", "trailers"}), sc, overlay);
  TaskKind task = task_of(sc);
  if (top.has("controller") || !overlay)
    read_controller(top.section("controller", kControllerKeys), sc, task, overlay);
  if (task != TaskKind::path) sc.path.reset();
  if (top.has("reference") || !overlay)
    read_reference(top.section("reference", {"set_point", "trajectory", "path", "plan"}), sc, task,
                   overlay, cx.base_dir);
  if (top.has("initial") || !overlay)
    read_initial(top.section("initial", {"beta", "theta", "x", "y"}), sc, overlay);
  if (top.has("simulation") || !overlay)
    read_fields(top.section("simulation", keys_of(kSimulation)), kSimulation, sc.simulation,
                overlay);
  if (top.has("summary"))
    read_summary(top.section("summary", keys_of(kSummary, keys_of(kSummaryTracking))), sc, task,
                 overlay);
  if (top.has("seed")) sc.testbed.seed = read_seed(top);
  if (top.has("sensors"))
    read_sensors(top.section("sensors", {"vision", "joint_encoders", "wheel_encoders"}), sc,
                 overlay);
  read_estimation(top, sc, overlay);
  read_actuators(top, sc, overlay);
  read_plant(top, sc, overlay, cx.base_dir);
}

Tree scenario_tree(const Scenario& sc) {
  Tree t = Tree::object();
  t["name"] = sc.name;
  t["description"] = sc.description;
  write_vehicle(t["vehicle"], sc);
  write_controller(t["controller"], sc);
  write_reference(t["reference"], sc);
  write_initial(t["initial"], sc);
  write_fields(t["simulation"], kSimulation, sc.simulation);
  write_summary(t["summary"], sc);
  t["seed"] = sc.testbed.seed;
  write_sensors(t["sensors"], sc);
  write_estimation(t["estimation"], sc);
  write_actuators(t["actuators"], sc);
  write_plant(t["plant"], sc);
  return t;
}

std::shared_ptr<const PathPlan<double>> PlanCache::find(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = plans_.find(key);
  return it == plans_.end() ? nullptr : it->second;
}

void PlanCache::insert(const std::string& key, std::shared_ptr<const PathPlan<double>> plan) {
  std::lock_guard<std::mutex> lock(mutex_);
  plans_.emplace(key, std::move(plan));
}

}  // namespace ntrailer::detail
