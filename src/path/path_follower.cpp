#include <ntrailer/path/path_follower.hpp>

#include <ntrailer/path/joint_reference.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer {
namespace {

constexpr int kBackward = 0, kForward = 1;
// Grid step of the tractor reference on pulling segments [s] (beta_r integrated by RK4 on it).
constexpr double kGuidanceStep = 0.02;
// update_plan: projections nearer by less than this [m] are a tie (the first candidate wins).
constexpr double kProjectionTie = 1e-9;
// update_plan: a new profile slower than the current reference speed by more than this share
// counts as a restart from rest (the same profile again agrees to rounding).
constexpr double kSpeedMatch = 1e-6;
int direction_index(double sigma) {
  return sigma > 0 ? kForward : kBackward;
}

const std::vector<std::string>& known_parameters() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const ParameterName& p : path_follower_parameters()) out.emplace_back(p.name);
    return out;
  }();
  return names;
}

class ParameterReader {
 public:
  explicit ParameterReader(const Parameters& p) : p_(p) {
    for (const auto& kv : p_) {
      const auto& known = known_parameters();
      if (std::find(known.begin(), known.end(), kv.first) != known.end()) continue;
      const auto best = closest_name(kv.first, known);
      throw ConfigurationError(kv.first + ": is not a known parameter" +
                               (best ? "; did you mean '" + *best + "'?" : std::string()) +
                               " (got '" + kv.first + "')");
    }
  }
  double number(const std::string& name) const {
    const auto it = p_.find(name);
    if (it == p_.end()) throw ConfigurationError(name + ": is required (got nothing)");
    return as_number(name, it->second);
  }
  double number_or(const std::string& name, double fallback) const {
    const auto it = p_.find(name);
    return it == p_.end() ? fallback : as_number(name, it->second);
  }
  std::vector<double> numbers(const std::string& name) const {
    const auto it = p_.find(name);
    if (it == p_.end()) throw ConfigurationError(name + ": is required (got nothing)");
    if (const auto* v = std::get_if<std::vector<double>>(&it->second)) return *v;
    throw ConfigurationError(name + ": must be a list of numbers (got a number)");
  }

 private:
  static double as_number(const std::string& name, const ParameterValue& v) {
    if (const auto* d = std::get_if<double>(&v)) {
      if (std::isnan(*d)) throw ConfigurationError(name + ": must be a number (got nan)");
      return *d;
    }
    throw ConfigurationError(name + ": must be a number (got a list)");
  }
  const Parameters& p_;
};

}  // namespace

const std::vector<ParameterName>& path_follower_parameters() {
  static const std::vector<ParameterName> names{
      {"wheel_radius", false},
      {"wheel_base", false},
      {"max_wheel_speed", false},
      {"trailer_lengths", true},
      {"hitch_offsets", true},
      {"k_a", false},
      {"k_p", false},
      {"eta", false},
      {"epsilon", false},
      {"w", false},
      {"delta", false},
      {"sigma", false},
      {"settle_timeout", false},
      {"max_speed", false},
      {"min_speed", false},
      {"max_acceleration", false},
      {"max_lateral_acceleration", false},
      {"max_curvature", false},
      {"wheel_speed_fraction", false},
      {"max_joint_angle", false},
      {"cusp_angle", false},
      {"resolution", false},
      {"min_spacing", false},
  };
  return names;
}

CheckResult check_path_follower(const PathFollowerParams& p) noexcept {
  if (!(p.first_sigma == 1.0 || p.first_sigma == -1.0))
    return CheckResult::fail("", -1, "sigma", p.first_sigma,
                             "must be -1 (backward) or +1 (forward)");
  ControllerParams<double> c = p.controller;
  c.vfo.sigma = p.first_sigma;
  c.vfo.task = Task::tracking;
  if (const CheckResult r = check_controller(c); !r) return r;
  c.vfo.task = Task::set_point;
  if (const CheckResult r = check_controller(c); !r) return r;
  if (const CheckResult r = check_path_limits(p.limits); !r) return r;
  if (!std::isfinite(p.settle_timeout) || !(p.settle_timeout > 0))
    return CheckResult::fail("", -1, "settle_timeout", p.settle_timeout,
                             "must be a finite number > 0");
  return CheckResult::pass();
}

PathFollower::PathFollower(const Vehicle<double>& model, const PathFollowerParams& params) {
  install(model, params);
}

void PathFollower::install(const Vehicle<double>& model, const PathFollowerParams& params) {
  if (const CheckResult c = check_path_follower(params); !c) detail::raise(c);
  params_ = params;
  model_ = model;
  for (const int d : {kBackward, kForward}) {
    ControllerParams<double> c = params.controller;
    c.vfo.sigma = d == kForward ? 1.0 : -1.0;
    c.vfo.task = Task::tracking;
    tracker_[d].emplace(model, c);
    c.vfo.task = Task::set_point;
    settler_[d].emplace(model, c);
  }
  plan_ = PathPlan<double>{};
  samplers_.clear();
  tractor_refs_.clear();
  q_work_.setZero(model.trailer_count() + 3);
  poses_.assign(std::size_t(model.trailer_count() + 1), SegmentPose<double>{});
  has_plan_ = false;
  active_ = false;
  restart();
}

PathFollower::TractorReference PathFollower::tractor_reference(
    const PathSegment<double>& seg) const {
  TractorReference tr;
  const Vehicle<double>& m = *model_;
  const int n = m.trailer_count();
  if (segment_guidance(seg.sigma, m, params_.tractor_guidance) != Guidance::tractor) return tr;
  tr.guidance = Guidance::tractor;
  tr.sigma = seg.sigma;
  const PathTrajectory<double>& traj = seg.trajectory;
  const double T = traj.duration();
  const int K = std::max(4, int(std::ceil(T / kGuidanceStep)));
  const double dt = T / K;
  // theta_Nr on the grid, forward in time so that it stays on one branch.
  ReferenceSampler<double> sampler(Reference<double>(traj), seg.sigma);
  std::vector<ReferenceSample<double>> ref(std::size_t(K + 1));
  for (int k = 0; k <= K; ++k) ref[k] = sampler.sample(k * dt);
  // Joint dynamics under u_Nr (Eq. 9, 12), integrated backward in time from the steady turn on
  // the segment's end curvature.
  const ReferenceSample<double>& last = ref[std::size_t(K)];
  const double speed = std::abs(last.unicycle[1]);
  const SteadyTurn<double, kDynamic> steady = steady_turn(
      m, speed > 0 ? last.unicycle[0] / speed : 0.0, seg.sigma, params_.limits.max_joint_angle);
  const Eigen::VectorXd end_beta = steady.feasible ? steady.beta : Eigen::VectorXd::Zero(n);
  const std::vector<Eigen::VectorXd> beta = integrate_joint_reference(
      m, [&](double t) { return unicycle_velocity(traj.evaluate(t), seg.sigma); }, 0.0, dt, K,
      end_beta, JointIntegration::backward);
  // The tractor's posture along the segment (Fig. 1 geometry), made C2 by a spline.
  std::vector<double> ts(std::size_t(K + 1)), xs(ts.size()), ys(ts.size());
  Eigen::VectorXd q(n + 3);
  std::vector<SegmentPose<double>> poses(std::size_t(n + 1));
  for (int k = 0; k <= K; ++k) {
    q.head(n) = beta[std::size_t(k)];
    q[n] = ref[k].posture.theta;
    q[n + 1] = ref[k].posture.x;
    q[n + 2] = ref[k].posture.y;
    segment_poses(m, q, poses);
    ts[k] = k * dt;
    xs[k] = poses[0].posture.x;
    ys[k] = poses[0].posture.y;
    if (k == K) tr.end = poses[0].posture;
  }
  tr.sampler.emplace(Reference<double>(SampledTrajectory<double>(ts, xs, ys)), seg.sigma);
  return tr;
}

ControlOutput<double> PathFollower::guide_tractor(
    const TractorReference& tr, const ReferenceSample<double>& ref0, Task task,
    const ReferenceSample<double>& ref_N, const Posture<double>& q_N,
    const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  ControlOutput<double> out;
  const int n = model_->trailer_count();
  if (!(std::isfinite(q_N.theta) && std::isfinite(q_N.x) && std::isfinite(q_N.y) &&
        beta.allFinite())) {
    out.status = ControlStatus::invalid_input;
    return out;
  }
  q_work_.head(n) = beta;
  q_work_[n] = q_N.theta;
  q_work_[n + 1] = q_N.x;
  q_work_[n + 2] = q_N.y;
  segment_poses(*model_, q_work_, poses_);
  VfoParams<double> p = params_.controller.vfo;
  p.task = task;
  p.sigma = tr.sigma;
  // The outer loop on the tractor: a cascade of length 0, Phi = u_0 (Eq. 23).
  const VfoOutput<double> vfo = vfo_control(p, ref0, poses_[0].posture, tractor_memory_);
  out.error = posture_error(ref_N.posture, q_N);
  out.weighted_error_norm = weighted_error_norm(out.error, params_.controller.w);
  out.theta_a = vfo.theta_a;
  out.theta_a_dot = vfo.theta_a_dot;
  out.in_envelope = vfo.in_envelope;
  if (task == Task::set_point &&
      within_precision(vfo.error, params_.controller.w, params_.controller.delta)) {
    out.status = ControlStatus::goal_reached;  // Eq. 43 on the tractor's set-point
    return out;
  }
  const ScaledCommand<double> scaled = scale_command(model_->tractor(), vfo.phi);
  if (!(scaled.command.allFinite() && std::isfinite(scaled.wheels.right) &&
        std::isfinite(scaled.wheels.left))) {
    out.status = ControlStatus::numerical_failure;
    return out;
  }
  out.phi = vfo.phi;
  out.nominal = vfo.phi;
  out.command = scaled.command;
  out.wheels = scaled.wheels;
  out.scale = scaled.scale;
  out.saturated = scaled.saturated;
  return out;
}

void PathFollower::configure(const Parameters& parameters) {
  if (active_) throw LifecycleError("configure: not allowed while active; deactivate() first");
  const ParameterReader r(parameters);
  TractorParams<double> tractor;
  tractor.wheel_radius = r.number("wheel_radius");
  tractor.wheel_base = r.number("wheel_base");
  tractor.max_wheel_speed = r.number_or("max_wheel_speed", Constants<double>::infinity());
  const std::vector<double> lengths = r.numbers("trailer_lengths");
  const std::vector<double> offsets = r.numbers("hitch_offsets");
  if (lengths.size() != offsets.size())
    throw ConfigurationError("hitch_offsets: must list one value per trailer (" +
                             std::to_string(lengths.size()) + ") (got " +
                             std::to_string(offsets.size()) + " values)");
  std::vector<TrailerParams<double>> trailers;
  for (std::size_t i = 0; i < lengths.size(); ++i) trailers.push_back({lengths[i], offsets[i]});
  CheckResult why;
  const std::optional<Vehicle<double>> model = Vehicle<double>::create(tractor, trailers, &why);
  if (!model) {
    // Name the parameters as the node declares them.
    std::string name = why.member;
    if (std::string(why.group) == "trailers") {
      name = std::string(why.member) == "length" ? "trailer_lengths" : "hitch_offsets";
      if (why.index >= 0) name += "[" + std::to_string(why.index) + "]";
      if (!*why.member) name = "trailer_lengths";
    }
    throw ConfigurationError(name + ": " + why.rule + " (got " + format_number(why.value) + ")");
  }
  PathFollowerParams p;
  VfoParams<double>& vfo = p.controller.vfo;
  vfo.k_a = r.number("k_a");
  vfo.k_p = r.number("k_p");
  vfo.eta = r.number_or("eta", 0.8 * vfo.k_p);
  vfo.epsilon = r.number_or("epsilon", 0.0);
  p.controller.w = r.number_or("w", p.controller.w);
  p.controller.delta = r.number_or("delta", p.controller.delta);
  p.first_sigma = r.number_or("sigma", -1.0);
  p.settle_timeout = r.number_or("settle_timeout", p.settle_timeout);
  PathLimits<double>& l = p.limits;
  l.max_speed = r.number_or("max_speed", l.max_speed);
  l.min_speed = r.number_or("min_speed", l.min_speed);
  l.max_acceleration = r.number_or("max_acceleration", l.max_acceleration);
  l.max_lateral_acceleration = r.number_or("max_lateral_acceleration", l.max_lateral_acceleration);
  l.max_curvature = r.number_or("max_curvature", l.max_curvature);
  l.wheel_speed_fraction = r.number_or("wheel_speed_fraction", l.wheel_speed_fraction);
  l.max_joint_angle = r.number_or("max_joint_angle", l.max_joint_angle);
  l.cusp_angle = r.number_or("cusp_angle", l.cusp_angle);
  l.resolution = r.number_or("resolution", l.resolution);
  l.min_spacing = r.number_or("min_spacing", l.min_spacing);
  if (const CheckResult c = check_path_follower(p); !c)  // named as the parameter, no group
    throw ConfigurationError(std::string(c.member) + ": " + c.rule + " (got " +
                             format_number(c.value) + ")");
  install(*model, p);
}

void PathFollower::require_configured(const char* call) const {
  if (!model_) throw LifecycleError(std::string(call) + ": not allowed before configure()");
}

void PathFollower::activate() {
  require_configured("activate");
  if (active_) throw LifecycleError("activate: already active");
  active_ = true;
  resume_ = started_;
}

void PathFollower::deactivate() {
  if (!active_) throw LifecycleError("deactivate: not active");
  active_ = false;
}

void PathFollower::cleanup() {
  if (active_) throw LifecycleError("cleanup: not allowed while active; deactivate() first");
  require_configured("cleanup");
  model_.reset();
  for (auto& c : tracker_) c.reset();
  for (auto& c : settler_) c.reset();
  plan_ = PathPlan<double>{};
  samplers_.clear();
  tractor_refs_.clear();
  has_plan_ = false;
  restart();
}

PathLimits<double> PathFollower::plan_limits() const {
  PathLimits<double> limits = params_.limits;
  limits.max_speed *= speed_fraction_;
  limits.min_speed = std::min(limits.min_speed, limits.max_speed);
  return limits;
}

void PathFollower::set_plan(const Plan& plan) {
  require_configured("set_plan");
  set_plan(build_path(plan, params_.first_sigma, plan_limits(), *model_));
}

void PathFollower::set_plan(PathPlan<double> plan) {
  require_configured("set_plan");
  adopt(std::move(plan));
  restart();
}

PlanUpdate PathFollower::update_plan(const Plan& waypoints) {
  require_configured("update_plan");
  PlanUpdate r;
  if (!has_plan_ || !started_) {
    set_plan(waypoints);
    return r;
  }
  if (phase_ == FollowerMode::goal_reached) {
    // The goal stays reached if the new plan ends there (a replan after arrival); another goal
    // is a new start.
    const Posture<double> goal = plan_.segments.back().end;
    PathPlan<double> candidate = build_path(waypoints, params_.first_sigma, plan_limits(), *model_);
    const Posture<double> end = candidate.segments.back().end;
    if (!(std::hypot(end.x - goal.x, end.y - goal.y) <= params_.limits.min_spacing)) {
      set_plan(std::move(candidate));
      return r;
    }
    adopt(std::move(candidate));
    segment_ = int(plan_.segments.size()) - 1;
    r.kept_progress = true;
    r.segment = segment_;
    r.settling = true;
    return r;
  }
  const double sigma_now = plan_.segments[std::size_t(segment_)].sigma;
  const bool settling = phase_ == FollowerMode::settling;
  const Vec2<double> here{last_reference_.posture.x, last_reference_.posture.y};
  const PathLimits<double> limits = plan_limits();
  // Candidates: the plan read with the configured first sigma (the same plan again) and with the
  // current one (a plan from where the vehicle is), once when they agree. On a tie the first is
  // kept.
  std::optional<PathPlan<double>> best_plan;
  double best_first = 0;
  int best_segment = -1;
  PathProjection<double> best;
  std::optional<PathError> error;
  for (const double first : {params_.first_sigma, sigma_now}) {
    std::optional<PathPlan<double>> candidate;
    try {
      candidate = build_path(waypoints, first, limits, *model_);
    } catch (const PathError& e) {
      if (!error) error = e;
      continue;
    }
    bool better = false;
    for (std::size_t k = 0; k < candidate->segments.size(); ++k) {
      if (candidate->segments[k].sigma != sigma_now) continue;
      const PathProjection<double> p = project_onto_segment(candidate->segments[k], here);
      if (p.distance < best.distance - kProjectionTie)
        best = p, best_segment = int(k), better = true;
    }
    if (better) best_plan = std::move(candidate), best_first = first;
    if (first == sigma_now) break;
  }
  if (!best_plan) {
    if (error) throw *error;
    set_plan(waypoints);  // nothing runs in the current direction: a new start
    return r;
  }
  const PathTrajectory<double>* traj = &best_plan->segments[std::size_t(best_segment)].trajectory;
  double tau = time_at_parameter(*traj, best.u);
  const bool at_end = !(tau < traj->duration());
  // A plan that starts where the vehicle is would start at min_speed: build it to start at the
  // current reference speed instead.
  const double v_now = std::abs(last_reference_.unicycle[1]);
  if (!settling && best_segment == 0 && !best_plan->timed && !at_end) {
    const double v_new = std::abs(traj->evaluate(tau).velocity.norm());
    if (v_new < v_now * (1 - kSpeedMatch)) {
      best_plan = build_path(waypoints, best_first, limits, *model_, v_now);
      traj = &best_plan->segments[0].trajectory;
      tau = time_at_parameter(*traj, best.u);  // the geometry does not depend on the profile
      r.start_speed = v_now;
    }
  }
  adopt(std::move(*best_plan));
  r.kept_progress = true;
  r.segment = best_segment;
  r.offset = best.distance;
  segment_ = best_segment;
  const int d = direction_index(sigma_now);
  TractorReference& tr = tractor_refs_[std::size_t(segment_)];
  if (settling && at_end) {
    r.settling = true;
    r.segment_time = last_time_ - phase_start_;
    return r;  // phase_ and phase_start_ unchanged: the time held so far counts
  }
  if (settling) {
    tracker_[d]->reset();
    tractor_memory_ = VfoMemory<double>{};
  }
  phase_ = FollowerMode::tracking;
  phase_start_ = last_time_ - tau;
  r.segment_time = tau;
  if (!settling) samplers_[std::size_t(segment_)].continue_from(last_reference_.posture.theta);
  if (tr.sampler && has_tractor_theta_ && !settling) tr.sampler->continue_from(last_tractor_theta_);
  return r;
}

void PathFollower::adopt(PathPlan<double> plan) {
  std::vector<ReferenceSampler<double>> samplers;
  samplers.reserve(plan.segments.size());
  for (const PathSegment<double>& seg : plan.segments)
    samplers.emplace_back(Reference<double>(seg.trajectory), seg.sigma);
  std::vector<TractorReference> tractor_refs;
  for (const PathSegment<double>& seg : plan.segments)
    tractor_refs.push_back(tractor_reference(seg));
  plan_ = std::move(plan);
  samplers_ = std::move(samplers);
  tractor_refs_ = std::move(tractor_refs);
  has_plan_ = !plan_.segments.empty();
}

void PathFollower::start(const Plan& plan) {
  set_plan(plan);
  if (!active_) activate();
}

void PathFollower::set_speed_limit(double fraction) {
  if (!(fraction > 0 && fraction <= 1))
    throw ConfigurationError("speed_limit: must lie in (0, 1] (got " + format_number(fraction) +
                             ")");
  speed_fraction_ = fraction;
}

void PathFollower::restart() noexcept {
  phase_ = FollowerMode::tracking;
  segment_ = 0;
  started_ = false;
  resume_ = false;
  phase_start_ = 0;
  last_time_ = 0;
  cusps_passed_ = 0;
  cusp_timeouts_ = 0;
  last_distance_ = 0;
  last_position_error_ = 0;
  last_distance_to_goal_ = 0;
  last_reference_ = ReferenceSample<double>{};
  has_tractor_theta_ = false;
  for (auto& s : samplers_) s.reset();
  for (auto& tr : tractor_refs_)
    if (tr.sampler) tr.sampler->reset();
  tractor_memory_ = VfoMemory<double>{};
  for (auto& c : tracker_)
    if (c) c->reset();
  for (auto& c : settler_)
    if (c) c->reset();
}

void PathFollower::reset() noexcept {
  restart();
}

FollowerMode PathFollower::mode() const noexcept {
  if (!model_) return FollowerMode::unconfigured;
  if (!active_) return FollowerMode::inactive;
  if (!has_plan_) return FollowerMode::idle;
  return phase_;
}

bool PathFollower::is_goal_reached() const noexcept {
  return has_plan_ && phase_ == FollowerMode::goal_reached;
}

double PathFollower::completed_length() const noexcept {
  double s = 0;
  for (int k = 0; k < segment_; ++k) s += plan_.segments[k].trajectory.length();
  return s;
}

PathStep PathFollower::step(double t, const Posture<double>& q_N,
                            const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  PathStep out;
  out.mode = mode();
  if (out.mode == FollowerMode::unconfigured || out.mode == FollowerMode::inactive ||
      out.mode == FollowerMode::idle)
    return out;
  out.segment = segment_;
  out.sigma = plan_.segments[segment_].sigma;
  if (!std::isfinite(t) || beta.size() != model_->trailer_count()) {
    out.control.status = ControlStatus::invalid_input;
    return out;
  }
  if (!started_) {
    started_ = true;
    phase_start_ = t;
  } else if (resume_) {
    phase_start_ += t - last_time_;  // the time spent inactive does not count
  }
  resume_ = false;
  last_time_ = t;
  const PathSegment<double>& goal_seg = plan_.segments.back();
  if (std::isfinite(q_N.x) && std::isfinite(q_N.y))
    last_distance_to_goal_ = std::hypot(goal_seg.end.x - q_N.x, goal_seg.end.y - q_N.y);

  if (phase_ == FollowerMode::goal_reached) {
    out.control.status = ControlStatus::goal_reached;
    out.reference =
        ReferenceSample<double>::set_point(goal_seg.end.theta, goal_seg.end.x, goal_seg.end.y);
    out.control.error = posture_error(out.reference.posture, q_N);
    out.control.weighted_error_norm = weighted_error_norm(out.control.error, params_.controller.w);
    out.distance = plan_.length();
    out.guidance = tractor_refs_.back().guidance;
    return out;
  }
  // At most one change of segment per instant: the new segment's command is computed at once.
  for (int pass = 0; pass < 2; ++pass) {
    const PathSegment<double>& seg = plan_.segments[segment_];
    const int d = direction_index(seg.sigma);
    out.segment = segment_;
    out.sigma = seg.sigma;
    TractorReference& tr = tractor_refs_[std::size_t(segment_)];
    out.guidance = tr.guidance;
    if (phase_ == FollowerMode::tracking) {
      const double tau = t - phase_start_;
      if (tau < seg.trajectory.duration()) {
        out.reference = samplers_[segment_].sample(tau);
        last_reference_ = out.reference;
        if (tr.guidance == Guidance::tractor) {
          const ReferenceSample<double> ref0 = tr.sampler->sample(tau);
          last_tractor_theta_ = ref0.posture.theta;
          has_tractor_theta_ = true;
          out.control = guide_tractor(tr, ref0, Task::tracking, out.reference, q_N, beta);
        } else
          out.control = tracker_[d]->step(out.reference, q_N, beta);
        out.mode = FollowerMode::tracking;
        out.segment_time = tau;
        out.distance = completed_length() + seg.trajectory.distance(tau);
        break;
      }
      // The segment's trajectory has ended: hold its end posture (the cusp or the goal).
      phase_ = FollowerMode::settling;
      phase_start_ = t;
      settler_[d]->reset();
      tractor_memory_ = VfoMemory<double>{};
    }
    out.reference = ReferenceSample<double>::set_point(seg.end.theta, seg.end.x, seg.end.y);
    last_reference_ = out.reference;
    if (tr.guidance == Guidance::tractor)
      out.control =
          guide_tractor(tr, ReferenceSample<double>::set_point(tr.end.theta, tr.end.x, tr.end.y),
                        Task::set_point, out.reference, q_N, beta);
    else
      out.control = settler_[d]->step(out.reference, q_N, beta);
    out.mode = FollowerMode::settling;
    out.segment_time = t - phase_start_;
    out.distance = completed_length() + seg.trajectory.length();
    const bool reached = out.control.status == ControlStatus::goal_reached;
    const bool last = segment_ + 1 == int(plan_.segments.size());
    if (last) {
      if (reached) {
        phase_ = FollowerMode::goal_reached;
        out.mode = FollowerMode::goal_reached;
      }
      break;
    }
    if (!reached && t - phase_start_ < params_.settle_timeout) break;
    // Leave the cusp: the next segment starts now, in the other direction.
    if (!reached) ++cusp_timeouts_;
    ++cusps_passed_;
    ++segment_;
    phase_ = FollowerMode::tracking;
    phase_start_ = t;
    samplers_[segment_].reset();
    if (auto& next = tractor_refs_[std::size_t(segment_)].sampler) next->reset();
    tractor_memory_ = VfoMemory<double>{};
    tracker_[direction_index(plan_.segments[segment_].sigma)]->reset();
  }
  last_distance_ = out.distance;
  last_position_error_ = std::hypot(out.control.error[1], out.control.error[2]);
  return out;
}

VelocityCommand PathFollower::compute_velocity_command(
    const Posture<double>& estimate, const Eigen::Ref<const Eigen::VectorXd>& beta,
    double time) noexcept {
  const PathStep s = step(time, estimate, beta);
  VelocityCommand c;
  c.status = s.control.status;
  c.omega = s.control.command[0];
  c.v = s.control.command[1];
  c.mode = s.mode;
  c.segment = s.segment;
  return c;
}

Progress PathFollower::progress() const noexcept {
  Progress p;
  p.mode = mode();
  p.segment = has_plan_ ? segment_ : -1;
  p.segment_count = int(plan_.segments.size());
  p.cusps_passed = cusps_passed_;
  p.cusp_timeouts = cusp_timeouts_;
  p.distance_done = last_distance_;
  p.length = plan_.length();
  p.distance_to_goal = last_distance_to_goal_;
  p.position_error = last_position_error_;
  p.goal_reached = is_goal_reached();
  return p;
}

}  // namespace ntrailer
