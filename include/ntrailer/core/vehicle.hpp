// The nSNT vehicle model (Section 2.1): a differentially driven tractor and N off-axle hitched
// trailers. Immutable once built; the parameters are validated when it is built.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/types.hpp>

#include <cassert>
#include <cmath>
#include <optional>

namespace ntrailer {

/// Tractor parameters.
template <typename Scalar>
struct TractorParams {
  Scalar wheel_radius{Scalar(0.0293)};  ///< r [m], > 0
  Scalar wheel_base{Scalar(0.15)};      ///< b [m], > 0 (distance between the wheels)
  /// omega_w,max [rad/s], > 0; +infinity means the wheels are not limited (no scaling).
  Scalar max_wheel_speed{Constants<Scalar>::infinity()};

  bool has_wheel_limit() const noexcept { return std::isfinite(max_wheel_speed); }
};

/// Parameters of trailer i (1-based in the paper; 0-based in arrays).
template <typename Scalar>
struct TrailerParams {
  Scalar length{Scalar(0.229)};  ///< L_i [m], > 0: hitch point to the trailer's axle midpoint
  /// L_hi [m], != 0: hitch point to the preceding segment's axle midpoint, > 0 behind that axle,
  /// < 0 in front of it (footnote 1).
  Scalar hitch_offset{Scalar(0.048)};
  /// beta_i,max [rad], > 0: the joint's mechanical limit, |beta_i| <= beta_i,max; +infinity
  /// (the default) means none. Only the joint-limit guard (joint_guard.hpp) uses it.
  Scalar joint_limit{Constants<Scalar>::infinity()};
};

/// Checks the tractor's parameters: r > 0, b > 0, omega_w,max > 0 (or +infinity); all finite.
template <typename Scalar>
CheckResult check_tractor(const TractorParams<Scalar>& t) noexcept {
  using std::isfinite;
  if (!isfinite(t.wheel_radius) || !(t.wheel_radius > 0))
    return CheckResult::fail("tractor", -1, "wheel_radius", double(t.wheel_radius),
                             "must be a finite number > 0");
  if (!isfinite(t.wheel_base) || !(t.wheel_base > 0))
    return CheckResult::fail("tractor", -1, "wheel_base", double(t.wheel_base),
                             "must be a finite number > 0");
  if (std::isnan(t.max_wheel_speed) || !(t.max_wheel_speed > 0))
    return CheckResult::fail("tractor", -1, "max_wheel_speed", double(t.max_wheel_speed),
                             "must be > 0");
  return CheckResult::pass();
}

/// Checks trailer `index` (0-based): L_i > 0 and L_hi != 0, both finite.
template <typename Scalar>
CheckResult check_trailer(const TrailerParams<Scalar>& p, int index) noexcept {
  using std::isfinite;
  if (!isfinite(p.length) || !(p.length > 0))
    return CheckResult::fail("trailers", index, "length", double(p.length),
                             "must be a finite number > 0");
  if (!isfinite(p.hitch_offset))
    return CheckResult::fail("trailers", index, "hitch_offset", double(p.hitch_offset),
                             "must be a finite number");
  if (p.hitch_offset == 0)
    return CheckResult::fail("trailers", index, "hitch_offset", double(p.hitch_offset),
                             "must be non-zero for a non-standard N-trailer");
  if (std::isnan(p.joint_limit) || !(p.joint_limit > 0))
    return CheckResult::fail("trailers", index, "joint_limit", double(p.joint_limit),
                             "must be > 0 (or absent for no limit)");
  return CheckResult::pass();
}

/// The vehicle: tractor and N trailers (N fixed at compile time, or kDynamic).
/// Only the parameters: no run-time state. Sized once, at construction.
template <typename Scalar, int N = kDynamic>
class Vehicle {
  static_assert(N == kDynamic || N >= 1, "a vehicle has at least one trailer");

 public:
  using Joints = JointVector<Scalar, N>;

  /// Builds a vehicle from any container of TrailerParams (size() and operator[]); for a fixed N
  /// its size must be N. Throws InvalidParameter when a parameter breaks its rule.
  template <typename Trailers>
  Vehicle(const TractorParams<Scalar>& tractor, const Trailers& trailers) {
    const CheckResult check = assign(tractor, trailers);
    if (!check) detail::raise(check);
  }

  /// Non-throwing construction: std::nullopt and `why` filled in when a parameter is invalid.
  template <typename Trailers>
  static std::optional<Vehicle> create(const TractorParams<Scalar>& tractor,
                                       const Trailers& trailers, CheckResult* why = nullptr) {
    Vehicle v;
    const CheckResult check = v.assign(tractor, trailers);
    if (why) *why = check;
    if (!check) return std::nullopt;
    return v;
  }

  /// Number of trailers N.
  int trailer_count() const noexcept { return int(length_.size()); }
  const TractorParams<Scalar>& tractor() const noexcept { return tractor_; }
  TrailerParams<Scalar> trailer(int i) const noexcept {
    return {length_[i], hitch_offset_[i], joint_limit_[i]};
  }
  /// L_1..L_N [m] (dim N).
  const Joints& lengths() const noexcept { return length_; }
  /// L_h1..L_hN [m] (dim N).
  const Joints& hitch_offsets() const noexcept { return hitch_offset_; }
  /// beta_1,max..beta_N,max [rad] (dim N), +infinity where a joint has no limit.
  const Joints& joint_limits() const noexcept { return joint_limit_; }
  /// Whether any joint has a finite limit.
  bool has_joint_limits() const noexcept {
    return (joint_limit_.array() < Constants<Scalar>::infinity()).any();
  }

  /// Eq. 41: |omega_0| <= 2 r / b omega_w,max [rad/s] under the scaling (+inf without a limit).
  Scalar max_angular_velocity() const noexcept {
    return Scalar(2) * tractor_.wheel_radius / tractor_.wheel_base * tractor_.max_wheel_speed;
  }
  /// Eq. 41: |v_0| <= r omega_w,max [m/s] under the scaling (+inf without a limit).
  Scalar max_linear_velocity() const noexcept {
    return tractor_.wheel_radius * tractor_.max_wheel_speed;
  }

  /// The same vehicle at another scalar type (e.g. a double scenario run in float).
  template <typename Other>
  Vehicle<Other, N> cast() const {
    TractorParams<Other> t{Other(tractor_.wheel_radius), Other(tractor_.wheel_base),
                           Other(tractor_.max_wheel_speed)};
    JointVector<Other, N> l = length_.template cast<Other>();
    JointVector<Other, N> h = hitch_offset_.template cast<Other>();
    JointVector<Other, N> m = joint_limit_.template cast<Other>();
    return Vehicle<Other, N>(t, l, h, m, Vehicle<Other, N>::kTrusted);
  }

 private:
  template <typename, int>
  friend class Vehicle;
  struct Trusted {};
  static constexpr Trusted kTrusted{};

  Vehicle() = default;
  Vehicle(const TractorParams<Scalar>& t, const Joints& l, const Joints& h, const Joints& m,
          Trusted)
      : tractor_(t), length_(l), hitch_offset_(h), joint_limit_(m) {}

  template <typename Trailers>
  CheckResult assign(const TractorParams<Scalar>& tractor, const Trailers& trailers) {
    const int n = int(trailers.size());
    if (n < 1)
      return CheckResult::fail("trailers", -1, "", double(n), "must list at least 1 trailer");
    if (N != kDynamic && n != N)
      return CheckResult::fail("trailers", -1, "", double(n),
                               "must list exactly as many trailers as the compile-time N");
    if (CheckResult c = check_tractor(tractor); !c) return c;
    for (int i = 0; i < n; ++i)
      if (CheckResult c = check_trailer(trailers[i], i); !c) return c;
    tractor_ = tractor;
    length_.resize(n);
    hitch_offset_.resize(n);
    joint_limit_.resize(n);
    for (int i = 0; i < n; ++i) {
      length_[i] = trailers[i].length;
      hitch_offset_[i] = trailers[i].hitch_offset;
      joint_limit_[i] = trailers[i].joint_limit;
    }
    return CheckResult::pass();
  }

  TractorParams<Scalar> tractor_{};
  Joints length_;
  Joints hitch_offset_;
  Joints joint_limit_;
};

}  // namespace ntrailer
