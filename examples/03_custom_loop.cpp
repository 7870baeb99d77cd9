// 03_custom_loop: your own control loop around the controller, step by step. The vehicle,
// controller and reference are built in code; the controller sees measurements with noise
// written here (Gaussian on positions, orientations and joint angles) while the true vehicle is
// integrated by RK4 under the held command. The same loop runs without and with noise: white
// noise on the measured posture is amplified along the trailer chain, so even half a millimetre
// shows. Exits 1 if either run tracks worse than its bound.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/reference/reference.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace {

using namespace ntrailer;

constexpr double kControlPeriod = 0.01, kDuration = 40.0, kSettled = 20.0;  // [s]
constexpr int kSubsteps = 10;                                               // RK4 steps per T_p

struct Tracking {
  double rms, worst;  ///< true position error after kSettled [m]
  long not_ok;        ///< steps whose status was not ok
};

Tracking track(const Vehicle<double>& vehicle, const ControllerParams<double>& params,
               double position_noise, double angle_noise, unsigned seed = 2024) {
  CascadedVfoController<double> controller(vehicle, params);
  ReferenceSampler<double> reference(LissajousTrajectory<double>{},
                                     params.vfo.sigma);  // E4's eight
  std::mt19937 rng(seed);
  std::normal_distribution<double> position(0.0, position_noise), angle(0.0, angle_noise);
  auto noisy = [&rng](std::normal_distribution<double>& d) {
    return d.stddev() > 0 ? d(rng) : 0.0;
  };

  const int n = vehicle.trailer_count();
  Eigen::VectorXd q(n + 3), beta(n);
  q << 0.0, 0.0, 0.0, 3.6, 0.2, -0.3;  // beta_1..3, theta_N, x_N, y_N
  Rk4Workspace<double, kDynamic> work(n);
  Tracking out{0, 0, 0};
  double sum_sq = 0;
  long settled = 0;
  const long periods = std::lround(kDuration / kControlPeriod);
  for (long k = 0; k <= periods; ++k) {
    const double t = double(k) * kControlPeriod;
    const ReferenceSample<double> ref = reference.sample(t);
    for (int i = 0; i < n; ++i) beta[i] = q[i] + noisy(angle);
    const Posture<double> measured{q[n] + noisy(angle), q[n + 1] + noisy(position),
                                   q[n + 2] + noisy(position)};
    const ControlOutput<double> u = controller.step(ref, measured, beta);
    if (u.status != ControlStatus::ok) ++out.not_ok;
    if (t >= kSettled) {  // the true error, not the measured one
      const double e = std::hypot(ref.posture.x - q[n + 1], ref.posture.y - q[n + 2]);
      sum_sq += e * e;
      out.worst = std::max(out.worst, e);
      ++settled;
    }
    for (int s = 0; s < kSubsteps; ++s)
      rk4_step(vehicle, q, u.command, kControlPeriod / kSubsteps, work);
  }
  out.rms = std::sqrt(sum_sq / double(settled));
  return out;
}

}  // namespace

int main() {
  const Vehicle<double> vehicle(
      {0.0293, 0.15, 10.0},  // r, b [m], omega_w,max [rad/s]
      std::vector<TrailerParams<double>>{{0.229, 0.048}, {0.229, 0.048}, {0.229, 0.032}});
  ControllerParams<double> params;
  params.vfo.task = Task::tracking;
  params.vfo.sigma = -1;  // backward
  params.vfo.epsilon = 0.02;

  struct Case {
    double position_noise, angle_noise, rms_bound;  // [m], [rad], [m]
  };
  bool ok = true;
  for (const Case c : {Case{0.0, 0.0, 0.001}, Case{0.0005, 0.002, 0.01}}) {
    const Tracking r = track(vehicle, params, c.position_noise, c.angle_noise);
    std::printf(
        "noise %.1f mm, %.3f rad: after %.0f s RMS position error %.2f mm, max %.2f mm; "
        "%ld steps not ok\n",
        c.position_noise * 1e3, c.angle_noise, kSettled, r.rms * 1e3, r.worst * 1e3, r.not_ok);
    ok = ok && r.rms < c.rms_bound && r.not_ok == 0;
  }
  return ok ? 0 : 1;
}
