// Cubic splines: the C2 building block of the sampled, unicycle-driven and waypoint references.
// Built once (allocating, at load time); evaluated noexcept without allocation (the knot, value
// and second-derivative storage is sized by the constructor).
//
// A spline is stored by its knots x_i, values y_i and second derivatives M_i (i = 0..n-1). On
// [x_i, x_(i+1)] with h = x_(i+1) - x_i, A = (x_(i+1) - x) / h, B = 1 - A:
//   y   = A y_i + B y_(i+1) + ((A^3 - A) M_i + (B^3 - B) M_(i+1)) h^2 / 6
//   y'  = (y_(i+1) - y_i) / h - (3 A^2 - 1) h M_i / 6 + (3 B^2 - 1) h M_(i+1) / 6
//   y'' = A M_i + B M_(i+1)
// so y, y' and y'' are continuous at the knots (C2) by construction. Outside [x_0, x_(n-1)] the
// first and last cubic pieces are continued.
#pragma once

#include <ntrailer/core/error.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// Value and derivatives of a spline at one point.
template <typename Scalar>
struct SplinePoint {
  Scalar value{0};
  Scalar d1{0};  ///< dy/dx
  Scalar d2{0};  ///< d2y/dx2
};

/// End condition of an interpolating cubic spline.
template <typename Scalar>
struct SplineEnd {
  std::optional<Scalar> slope;  ///< clamped end (y' given); empty: natural end (y'' = 0)
};

template <typename Scalar>
class CubicSpline {
 public:
  CubicSpline() = default;

  /// The C2 spline through (x_i, y_i), x strictly increasing, n >= 2; natural or clamped ends.
  /// Throws Error (ErrorKind::invalid_input) on fewer than 2 knots or knots that do not increase.
  static CubicSpline interpolate(std::vector<Scalar> x, std::vector<Scalar> y,
                                 SplineEnd<Scalar> start = {}, SplineEnd<Scalar> end = {}) {
    check_knots(x, y);
    const std::size_t n = x.size();
    if (n < 2) return {};  // unreachable after check_knots; keeps n - 2 >= 0 visible here
    // Tridiagonal system for M (continuity of y' at the interior knots, plus the end rows).
    std::vector<Scalar> lower(n), diag(n), upper(n), rhs(n);
    for (std::size_t i = 1; i + 1 < n; ++i) {
      const Scalar h0 = x[i] - x[i - 1], h1 = x[i + 1] - x[i];
      lower[i] = h0;
      diag[i] = Scalar(2) * (h0 + h1);
      upper[i] = h1;
      rhs[i] = Scalar(6) * ((y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0);
    }
    const Scalar h_first = x[1] - x[0], h_last = x[n - 1] - x[n - 2];
    if (start.slope) {
      diag[0] = Scalar(2) * h_first;
      upper[0] = h_first;
      rhs[0] = Scalar(6) * ((y[1] - y[0]) / h_first - *start.slope);
    } else {
      diag[0] = 1;
    }
    if (end.slope) {
      lower[n - 1] = h_last;
      diag[n - 1] = Scalar(2) * h_last;
      rhs[n - 1] = Scalar(6) * (*end.slope - (y[n - 1] - y[n - 2]) / h_last);
    } else {
      diag[n - 1] = 1;
    }
    CubicSpline s;
    s.m_ = solve_tridiagonal(lower, diag, upper, rhs);
    s.x_ = std::move(x);
    s.y_ = std::move(y);
    s.finish();
    return s;
  }

  /// The cubic smoothing spline (Reinsch): minimises sum (y_i - g(x_i))^2 + lambda int g''^2
  /// over C2 functions, natural ends. lambda = 0 interpolates; lambda -> inf tends to the
  /// least-squares line. lambda [units of y^2 x^3] >= 0. Throws Error (ErrorKind::invalid_input) on
  /// bad knots or a negative lambda.
  static CubicSpline smooth(std::vector<Scalar> x, std::vector<Scalar> y, Scalar lambda) {
    check_knots(x, y);
    if (!(lambda >= 0) || !std::isfinite(double(lambda)))
      detail::raise_invalid_input("smoothing must be a finite number >= 0");
    const std::size_t n = x.size();
    if (lambda == 0 || n < 3) return interpolate(std::move(x), std::move(y));
    // Green & Silverman, Sec. 2.3.3: (R + lambda Q^T Q) gamma = Q^T y, g = y - lambda Q gamma,
    // with Q (n x n-2) and R (n-2 x n-2) tridiagonal; the system is pentadiagonal, SPD.
    const std::size_t m = n - 2;
    std::vector<Scalar> h(n - 1);
    for (std::size_t i = 0; i + 1 < n; ++i) h[i] = x[i + 1] - x[i];
    // Column j of Q (j = 0..m-1) has q0 at row j, q1 at row j+1, q2 at row j+2.
    std::vector<Scalar> q0(m), q1(m), q2(m);
    for (std::size_t j = 0; j < m; ++j) {
      q0[j] = Scalar(1) / h[j];
      q1[j] = -Scalar(1) / h[j] - Scalar(1) / h[j + 1];
      q2[j] = Scalar(1) / h[j + 1];
    }
    // Band storage of the symmetric matrix: b0 diagonal, b1 first, b2 second super-diagonal.
    std::vector<Scalar> b0(m), b1(m, 0), b2(m, 0), rhs(m);
    for (std::size_t j = 0; j < m; ++j) {
      b0[j] =
          (h[j] + h[j + 1]) / Scalar(3) + lambda * (q0[j] * q0[j] + q1[j] * q1[j] + q2[j] * q2[j]);
      if (j + 1 < m)
        b1[j] = h[j + 1] / Scalar(6) + lambda * (q1[j] * q0[j + 1] + q2[j] * q1[j + 1]);
      if (j + 2 < m) b2[j] = lambda * q2[j] * q0[j + 2];
      rhs[j] = q0[j] * y[j] + q1[j] * y[j + 1] + q2[j] * y[j + 2];
    }
    const std::vector<Scalar> gamma = solve_pentadiagonal(b0, b1, b2, rhs);
    std::vector<Scalar> g = y;
    for (std::size_t j = 0; j < m; ++j) {
      g[j] -= lambda * q0[j] * gamma[j];
      g[j + 1] -= lambda * q1[j] * gamma[j];
      g[j + 2] -= lambda * q2[j] * gamma[j];
    }
    CubicSpline s;
    s.x_ = std::move(x);
    s.y_ = std::move(g);
    s.m_.assign(n, 0);
    for (std::size_t j = 0; j < m; ++j) s.m_[j + 1] = gamma[j];
    s.finish();
    return s;
  }

  /// Value, first and second derivative at x. noexcept, no allocation.
  SplinePoint<Scalar> evaluate(Scalar x) const noexcept {
    const std::size_t i = piece(x);
    const Scalar h = x_[i + 1] - x_[i];
    const Scalar A = (x_[i + 1] - x) / h, B = Scalar(1) - A;
    const Scalar mi = m_[i], mj = m_[i + 1];
    SplinePoint<Scalar> p;
    p.value = A * y_[i] + B * y_[i + 1] +
              ((A * A * A - A) * mi + (B * B * B - B) * mj) * h * h / Scalar(6);
    p.d1 = (y_[i + 1] - y_[i]) / h - (Scalar(3) * A * A - Scalar(1)) * h * mi / Scalar(6) +
           (Scalar(3) * B * B - Scalar(1)) * h * mj / Scalar(6);
    p.d2 = A * mi + B * mj;
    return p;
  }

  /// Third derivative on the piece that holds x (constant per piece; jumps at the knots).
  Scalar third_derivative(Scalar x) const noexcept {
    const std::size_t i = piece(x);
    return (m_[i + 1] - m_[i]) / (x_[i + 1] - x_[i]);
  }

  /// int_{x_0}^{x} y dx, exact for the cubic pieces. noexcept, no allocation.
  Scalar integral(Scalar x) const noexcept {
    const std::size_t i = piece(x);
    const Scalar h = x_[i + 1] - x_[i];
    const Scalar A = (x_[i + 1] - x) / h, B = Scalar(1) - A;
    const Scalar A2 = A * A, B2 = B * B;
    const Scalar part =
        y_[i] * h * (Scalar(1) - A2) / Scalar(2) + y_[i + 1] * h * B2 / Scalar(2) +
        h * h * h / Scalar(6) *
            (m_[i] * ((Scalar(1) - A2 * A2) / Scalar(4) - (Scalar(1) - A2) / Scalar(2)) +
             m_[i + 1] * (B2 * B2 / Scalar(4) - B2 / Scalar(2)));
    return cumulative_[i] + part;
  }

  std::size_t knot_count() const noexcept { return x_.size(); }
  const std::vector<Scalar>& knots() const noexcept { return x_; }
  const std::vector<Scalar>& values() const noexcept { return y_; }
  const std::vector<Scalar>& second_derivatives() const noexcept { return m_; }
  Scalar front() const noexcept { return x_.front(); }
  Scalar back() const noexcept { return x_.back(); }

  /// The same spline at another scalar type.
  template <typename Other>
  CubicSpline<Other> cast() const {
    CubicSpline<Other> s;
    s.x_.assign(x_.begin(), x_.end());
    s.y_.assign(y_.begin(), y_.end());
    s.m_.assign(m_.begin(), m_.end());
    s.finish();
    return s;
  }

 private:
  template <typename>
  friend class CubicSpline;

  static void check_knots(const std::vector<Scalar>& x, const std::vector<Scalar>& y) {
    if (x.size() != y.size()) detail::raise_invalid_input("as many values as knots are needed");
    if (x.size() < 2)
      detail::raise_invalid_input("at least 2 knots are needed (got " + std::to_string(x.size()) +
                                  ")");
    for (std::size_t i = 0; i < x.size(); ++i) {
      if (!std::isfinite(double(x[i])) || !std::isfinite(double(y[i])))
        detail::raise_invalid_input("knot " + std::to_string(i) + " is not finite");
      if (i > 0 && !(x[i] > x[i - 1]))
        detail::raise_invalid_input("knots must increase strictly (knot " + std::to_string(i) +
                                    " does not)");
    }
  }

  // Thomas algorithm; the systems built above are diagonally dominant.
  static std::vector<Scalar> solve_tridiagonal(const std::vector<Scalar>& a, std::vector<Scalar> b,
                                               const std::vector<Scalar>& c,
                                               std::vector<Scalar> d) {
    const std::size_t n = b.size();
    std::vector<Scalar> x(n);
    if (n == 0) return x;
    for (std::size_t i = 1; i < n; ++i) {
      const Scalar w = a[i] / b[i - 1];
      b[i] -= w * c[i - 1];
      d[i] -= w * d[i - 1];
    }
    x[n - 1] = d[n - 1] / b[n - 1];
    for (std::size_t i = n - 1; i-- > 0;) x[i] = (d[i] - c[i] * x[i + 1]) / b[i];
    return x;
  }

  // LDL^T of a symmetric positive definite pentadiagonal matrix (band storage), then solve.
  static std::vector<Scalar> solve_pentadiagonal(const std::vector<Scalar>& a0,
                                                 const std::vector<Scalar>& a1,
                                                 const std::vector<Scalar>& a2,
                                                 std::vector<Scalar> r) {
    const std::size_t m = a0.size();
    std::vector<Scalar> d(m), l1(m, 0), l2(m, 0);
    for (std::size_t i = 0; i < m; ++i) {
      Scalar di = a0[i];
      if (i >= 1) di -= l1[i - 1] * l1[i - 1] * d[i - 1];
      if (i >= 2) di -= l2[i - 2] * l2[i - 2] * d[i - 2];
      d[i] = di;
      if (i + 1 < m) {
        Scalar e = a1[i];
        if (i >= 1) e -= l1[i - 1] * d[i - 1] * l2[i - 1];
        l1[i] = e / di;
      }
      if (i + 2 < m) l2[i] = a2[i] / di;
    }
    for (std::size_t i = 0; i < m; ++i) {
      if (i >= 1) r[i] -= l1[i - 1] * r[i - 1];
      if (i >= 2) r[i] -= l2[i - 2] * r[i - 2];
    }
    for (std::size_t i = 0; i < m; ++i) r[i] /= d[i];
    for (std::size_t i = m; i-- > 0;) {
      if (i + 1 < m) r[i] -= l1[i] * r[i + 1];
      if (i + 2 < m) r[i] -= l2[i] * r[i + 2];
    }
    return r;
  }

  // Index of the piece for x: the last i with x_i <= x, clamped to [0, n-2]. Binary search.
  std::size_t piece(Scalar x) const noexcept {
    const std::size_t n = x_.size();
    if (!(x > x_[1])) return 0;
    if (x >= x_[n - 2]) return n - 2;
    return std::size_t(std::upper_bound(x_.begin(), x_.end(), x) - x_.begin()) - 1;
  }

  void finish() {
    cumulative_.assign(x_.size(), 0);
    for (std::size_t i = 0; i + 1 < x_.size(); ++i) {
      const Scalar h = x_[i + 1] - x_[i];
      cumulative_[i + 1] = cumulative_[i] + h * (y_[i] + y_[i + 1]) / Scalar(2) -
                           h * h * h * (m_[i] + m_[i + 1]) / Scalar(24);
    }
  }

  std::vector<Scalar> x_, y_, m_;
  std::vector<Scalar> cumulative_;  // int_{x_0}^{x_i} y dx
};

}  // namespace ntrailer
