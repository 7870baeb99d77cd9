// Sensor models of the paper's testbed (Section 4.1): the external camera that measures the
// last trailer's posture, the absolute joint encoders and the incremental wheel encoders on the
// last trailer. Each model is a parameter struct (validated once) plus noexcept, allocation-free
// measurement kernels; noise comes from a seeded Random (random.hpp).
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/testbed/random.hpp>

#include <cmath>

namespace ntrailer {

/// step * round(x / step): a mid-tread quantizer of resolution `step`; step = 0 passes x.
template <typename Scalar>
inline Scalar quantize(Scalar x, Scalar step) noexcept {
  using std::round;
  return step > 0 ? step * round(x / step) : x;
}

/// The camera (exteroceptive estimate q_Ne of Section 4.2). A frame is taken every T_d = m T_p
/// (the paper: m = 4, T_d = 0.04 s) of the true posture, corrupted by Gaussian noise, quantized
/// to the resolution, and delivered `latency` later (at the first control instant at or after
/// capture + latency). A frame is lost with probability `dropout_probability`.
template <typename Scalar>
struct VisionParams {
  bool enabled{false};
  int period_steps{4};                                           ///< m >= 1: T_d = m T_p
  Scalar latency{Scalar(0.008)};                                 ///< [s], in [0, T_d)
  Scalar position_resolution{Scalar(0.0004)};                    ///< [m], >= 0 (0: not quantized)
  Scalar orientation_resolution{Scalar(0.0052359877559829887)};  ///< [rad] (0.3 deg), >= 0
  Scalar position_noise{0};       ///< std. dev. per coordinate [m], >= 0
  Scalar orientation_noise{0};    ///< std. dev. [rad], >= 0
  Scalar dropout_probability{0};  ///< in [0, 1)
};

/// Checks m >= 1, 0 <= latency < m T_p, resolutions and noises >= 0, dropout in [0, 1).
template <typename Scalar>
CheckResult check_vision(const VisionParams<Scalar>& v, Scalar control_period) noexcept {
  using std::isfinite;
  if (v.period_steps < 1)
    return CheckResult::fail("sensors.vision", -1, "period", double(v.period_steps),
                             "must be a positive multiple of simulation.control_period");
  if (!isfinite(v.latency) || !(v.latency >= 0) ||
      !(v.latency < Scalar(v.period_steps) * control_period))
    return CheckResult::fail("sensors.vision", -1, "latency", double(v.latency),
                             "must lie in [0, period)");
  const Scalar nonneg[4] = {v.position_resolution, v.orientation_resolution, v.position_noise,
                            v.orientation_noise};
  const char* names[4] = {"position_resolution", "orientation_resolution", "position_noise",
                          "orientation_noise"};
  for (int i = 0; i < 4; ++i)
    if (!isfinite(nonneg[i]) || !(nonneg[i] >= 0))
      return CheckResult::fail("sensors.vision", -1, names[i], double(nonneg[i]),
                               "must be a finite number >= 0");
  if (!(v.dropout_probability >= 0 && v.dropout_probability < 1))
    return CheckResult::fail("sensors.vision", -1, "dropout", double(v.dropout_probability),
                             "must lie in [0, 1)");
  return CheckResult::pass();
}

/// Control periods from capture to delivery: ceil(latency / T_p), 0 for no latency.
template <typename Scalar>
inline int vision_delay_steps(const VisionParams<Scalar>& v, Scalar control_period) noexcept {
  using std::ceil;
  // A latency that is a whole number of periods up to rounding counts as that number.
  const Scalar periods = v.latency / control_period;
  const Scalar tol = Scalar(1e3) * Constants<Scalar>::epsilon() * (Scalar(1) + periods);
  return int(ceil(periods - tol));
}

/// One camera measurement of the true posture: theta + noise, quantized and wrapped onto
/// [-pi, pi) as a camera reports it; x, y + noise, quantized. Draws from `noise` only for the
/// non-zero noise terms.
template <typename Scalar>
Posture<Scalar> measure_vision(const VisionParams<Scalar>& v, const Posture<Scalar>& truth,
                               Random& noise) noexcept {
  Posture<Scalar> m;
  m.theta = truth.theta + Scalar(noise.normal(0, double(v.orientation_noise)));
  m.x = truth.x + Scalar(noise.normal(0, double(v.position_noise)));
  m.y = truth.y + Scalar(noise.normal(0, double(v.position_noise)));
  m.theta = wrap_to_pi(quantize(wrap_to_pi(m.theta), v.orientation_resolution));
  m.x = quantize(m.x, v.position_resolution);
  m.y = quantize(m.y, v.position_resolution);
  return m;
}

/// Absolute joint encoders (the paper: 14-bit Hengstler AD36). Reading =
/// F(quantize(beta + offset + noise, 2 pi / 2^bits)): a mid-tread code, wrapped onto [-pi, pi)
/// since an absolute encoder reads modulo one turn.
template <typename Scalar>
struct JointEncoderParams {
  bool enabled{false};
  int bits{14};      ///< resolution 2 pi / 2^bits [rad], bits in [1, 32]; 0: not quantized
  Scalar noise{0};   ///< std. dev. [rad], >= 0
  Scalar offset{0};  ///< mounting offset added to every joint [rad] (per joint: see below)

  Scalar resolution() const noexcept {
    return bits > 0 ? Constants<Scalar>::two_pi() / Scalar(std::ldexp(1.0, bits)) : Scalar(0);
  }
};

/// Checks 0 <= bits <= 32, noise >= 0 and a finite offset.
template <typename Scalar>
CheckResult check_joint_encoders(const JointEncoderParams<Scalar>& j) noexcept {
  if (j.bits < 0 || j.bits > 32)
    return CheckResult::fail("sensors.joint_encoders", -1, "bits", double(j.bits),
                             "must be an integer in [0, 32]");
  if (!std::isfinite(j.noise) || !(j.noise >= 0))
    return CheckResult::fail("sensors.joint_encoders", -1, "noise", double(j.noise),
                             "must be a finite number >= 0");
  if (!std::isfinite(j.offset))
    return CheckResult::fail("sensors.joint_encoders", -1, "offset", double(j.offset),
                             "must be a finite number");
  return CheckResult::pass();
}

/// Measured joint angles into `out` (dim N): out_i = reading of beta_i + offset + offsets_i.
/// `offsets` may be empty-sized (no per-joint offsets) or have N entries.
template <typename Scalar, typename Beta, typename Offsets, typename Out>
void measure_joints(const JointEncoderParams<Scalar>& j, const Eigen::MatrixBase<Beta>& beta,
                    const Eigen::MatrixBase<Offsets>& offsets, Random& noise,
                    Eigen::MatrixBase<Out>& out) noexcept {
  const Scalar step = j.resolution();
  const bool per_joint = offsets.size() == beta.size();
  for (Eigen::Index i = 0; i < beta.size(); ++i) {
    const Scalar raw = beta[i] + j.offset + (per_joint ? Scalar(offsets[i]) : Scalar(0)) +
                       Scalar(noise.normal(0, double(j.noise)));
    out[i] = wrap_to_pi(quantize(raw, step));
  }
}

/// Incremental encoders on the last trailer's wheels (the paper: 2000 pulses per revolution).
/// A count is floor(wheel angle / (2 pi / ppr)); the velocity over one control period follows
/// from the count differences (differential drive of the trailer axle).
template <typename Scalar>
struct WheelEncoderParams {
  bool enabled{false};
  int pulses_per_revolution{2000};      ///< counts per wheel turn, >= 1
  Scalar wheel_radius{Scalar(0.0293)};  ///< r_N of the last trailer's wheels [m], > 0
  Scalar track{Scalar(0.15)};           ///< distance between them [m], > 0
};

/// Checks ppr >= 1, radius > 0, track > 0.
template <typename Scalar>
CheckResult check_wheel_encoders(const WheelEncoderParams<Scalar>& w) noexcept {
  if (w.pulses_per_revolution < 1)
    return CheckResult::fail("sensors.wheel_encoders", -1, "pulses_per_revolution",
                             double(w.pulses_per_revolution), "must be an integer >= 1");
  if (!std::isfinite(w.wheel_radius) || !(w.wheel_radius > 0))
    return CheckResult::fail("sensors.wheel_encoders", -1, "wheel_radius", double(w.wheel_radius),
                             "must be a finite number > 0");
  if (!std::isfinite(w.track) || !(w.track > 0))
    return CheckResult::fail("sensors.wheel_encoders", -1, "track", double(w.track),
                             "must be a finite number > 0");
  return CheckResult::pass();
}

/// Counts of an incremental encoder at wheel angle `angle` [rad] (continuous, signed).
template <typename Scalar>
inline long long encoder_count(const WheelEncoderParams<Scalar>& w, Scalar angle) noexcept {
  using std::floor;
  return (long long)(floor(angle * Scalar(w.pulses_per_revolution) / Constants<Scalar>::two_pi()));
}

/// The last trailer's velocity u_N = [omega_N, v_N] from the count differences over dt [s]:
/// s_R,L = r_N 2 pi dcount_R,L / ppr, v_N = (s_R + s_L) / (2 dt), omega_N = (s_R - s_L) / (track
/// dt).
template <typename Scalar>
Velocity<Scalar> wheel_odometry(const WheelEncoderParams<Scalar>& w, long long d_right,
                                long long d_left, Scalar dt) noexcept {
  const Scalar per_count =
      w.wheel_radius * Constants<Scalar>::two_pi() / Scalar(w.pulses_per_revolution);
  const Scalar s_r = per_count * Scalar(d_right), s_l = per_count * Scalar(d_left);
  return {(s_r - s_l) / (w.track * dt), (s_r + s_l) / (Scalar(2) * dt)};
}

}  // namespace ntrailer
