// The plant a run integrates: the kinematic model of Eq. 10 (the default, core/simulation.hpp)
// or a rigid-body model of the same vehicle in MuJoCo (plant.model: mujoco): a tractor on two
// velocity-controlled wheels and a passive support, each trailer a body on a hinge at its
// off-axle hitch point rolling on its own passive wheels, with masses, inertias, wheel-floor
// friction and motors limited in torque and speed. The controller, the guard, the path follower
// and the testbed's sensors and estimators see the physics plant through the same state
// q = [beta, theta_N, x_N, y_N] they see the kinematic one through (docs/physics.md).
//
// The MJCF the run loads is generated from the vehicle section (mujoco_model_xml), or is the
// user's own file whose bodies, joints and actuators carry the names of kMujocoNames. MuJoCo is
// an optional dependency (libmujoco-dev): without it everything else builds, and a run of
// plant.model: mujoco is refused with mujoco_refusal().
#pragma once

#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// Which plant integrates the vehicle.
enum class PlantModel {
  kinematic,  ///< Eq. 10 by RK4: rolling without slipping, no mass (core/simulation.hpp)
  mujoco,     ///< rigid bodies, contact and motors in MuJoCo
};

/// How MuJoCo integrates the physics plant.
enum class PlantIntegrator {
  /// MuJoCo's implicit integrator: the drives are velocity actuators, their gain on the light
  /// wheels (k / I ~ 4000 1/s) integrated implicitly with every other velocity-dependent force.
  implicit,
  /// MuJoCo's semi-implicit Euler, about twice as fast: the drives' gain k is the driven wheels'
  /// joint damping (which Euler integrates implicitly) and the rest of the drive law,
  /// clip(k (omega* - omega), +-tau_max) + k omega, is applied at each step.
  euler,
};

/// The physics plant's parameters (scenario section `plant:`); every default is plausible for
/// the paper's laboratory robot (r = 29.3 mm, b = 0.15 m, L_i = 0.229 m): a tractor of about
/// 1.2 kg with its battery and two gear motors, trailers of about 0.35 kg.
struct PlantParams {
  PlantModel model{PlantModel::kinematic};
  double timestep{0.001};  ///< [s] > 0, MuJoCo's step; divides T_p / substeps into whole steps
  PlantIntegrator integrator{PlantIntegrator::implicit};
  double tractor_mass{1.2};        ///< [kg] > 0, the tractor's body without its driven wheels
  double tractor_inertia{0.006};   ///< [kg m^2] > 0, its yaw inertia about its centre of mass
  double trailer_mass{0.35};       ///< [kg] > 0, each trailer unless trailer_masses says
  double trailer_inertia{0.0017};  ///< [kg m^2] > 0, yaw inertia of a trailer of trailer_mass
  /// [kg] > 0 per trailer (N entries), or empty: every trailer trailer_mass. A trailer's yaw
  /// inertia scales with its mass (trailer_inertia m_i / trailer_mass: the same shape, loaded).
  std::vector<double> trailer_masses;
  double wheel_mass{0.03};   ///< [kg] > 0, each wheel (driven or passive)
  double friction{1.0};      ///< wheel-floor sliding friction coefficient > 0 (rubber on a floor)
  double motor_torque{0.2};  ///< [N m] > 0, each drive's torque limit at the wheel
  /// [rad/s] > 0, each drive's speed limit (the command is clipped to it); +infinity: none.
  double motor_speed{Constants<double>::infinity()};
  double motor_gain{0.05};      ///< [N m s/rad] > 0, the drives' velocity gain: tau = k (w* - w)
  double support_offset{0.06};  ///< [m] > 0, the passive support ball ahead of the axle
  /// A user MJCF file (read at load time into `xml`; written back by name), empty: generated.
  std::string file;
  std::string xml;  ///< the user file's text, or empty
};

/// The names by which a model maps onto the chain. The generated model uses them; a user file
/// must have them: a free joint on body `tractor` (frame at the axle midpoint P_0, x forward,
/// z up), body `trailer_i` (frame at its axle midpoint P_i) on hinge `hitch_i` whose angle is
/// beta_i (axis -z: theta_i = theta_(i-1) - beta_i, Eq. 6), hinges `wheel_right`, `wheel_left`
/// driven by velocity actuators `motor_right`, `motor_left` (control in rad/s).
struct MujocoNames {
  static constexpr const char* tractor = "tractor";
  static constexpr const char* wheel_right = "wheel_right";
  static constexpr const char* wheel_left = "wheel_left";
  static constexpr const char* motor_right = "motor_right";
  static constexpr const char* motor_left = "motor_left";
  static std::string trailer(int i) { return "trailer_" + std::to_string(i); }
  static std::string hitch(int i) { return "hitch_" + std::to_string(i); }
};

/// Whether this build of ntrailer has MuJoCo (CMake option NTRAILER_WITH_MUJOCO).
bool mujoco_available() noexcept;

/// The one line that refuses a physics plant in a build without MuJoCo, or nullopt when the
/// plant can run: the scenario asks for plant.model mujoco and `available` is false.
std::optional<std::string> plant_refusal(const PlantParams& plant, bool available);

/// The MJCF of the vehicle (at beta = 0, the tractor at the origin facing +x): a floor; body
/// `tractor` with a free joint, its two driven wheels and a passive support ball; each trailer a
/// child of the segment before it, on hinge `hitch_i` at its hitch point H_i, L_hi behind the
/// axle midpoint before it (Fig. 1), its axle L_i behind H_i, with two passive wheels b apart.
/// Numbers in their shortest round-trip form: the same inputs give the same bytes.
std::string mujoco_model_xml(const Vehicle<double>& vehicle, const PlantParams& plant);

/// The MJCF the run loads: the user's file, else the generated model.
std::string plant_model_xml(const Vehicle<double>& vehicle, const PlantParams& plant);

/// What the physics plant shows beyond q at a control instant.
struct PhysicsState {
  WheelSpeeds<double> wheels;   ///< the driven wheels' actual speeds [rad/s]
  WheelSpeeds<double> torques;  ///< the motors' torques [N m]
  /// Longitudinal slip of each driven wheel, r omega - (forward speed of its centre) [m/s]: 0
  /// when it rolls without slipping, > 0 when it spins faster than the ground passes.
  WheelSpeeds<double> slip;
  /// Lateral (skid) speed of each segment's axle midpoint, tractor first (N + 1 entries) [m/s]:
  /// 0 where the no-side-slip constraint of Eq. 10 holds.
  std::vector<double> skid;
};

/// Facts of a loaded model, for tests and docs.
struct PhysicsModelInfo {
  int bodies{0};  ///< including MuJoCo's world body
  int joints{0};
  int actuators{0};
  double total_mass{0};        ///< [kg]
  double timestep{0};          ///< [s]
  std::vector<double> masses;  ///< tractor, trailer_1..N bodies' own masses [kg]
  /// The hitch joints' positions in the world at beta = 0 with the tractor at the origin
  /// facing +x (x, y per trailer) [m].
  std::vector<Vec2<double>> hitches;
};

/// The vehicle in MuJoCo. Built once (allocating, may throw Error); advance() and state() do
/// not allocate.
class MujocoPlant {
 public:
  /// Loads `xml` (plant_model_xml) for `vehicle` and places it at q0 = [beta, theta_N, x_N,
  /// y_N] at rest, its wheels on the floor. Throws Error (invalid_input) naming "plant" when the
  /// model does not load or lacks a name of MujocoNames, or unsupported when MuJoCo is absent.
  MujocoPlant(const Vehicle<double>& vehicle, const PlantParams& plant, const std::string& xml,
              const StateVector<double, kDynamic>& q0);
  ~MujocoPlant();
  MujocoPlant(MujocoPlant&&) noexcept;
  MujocoPlant& operator=(MujocoPlant&&) noexcept;
  MujocoPlant(const MujocoPlant&) = delete;
  MujocoPlant& operator=(const MujocoPlant&) = delete;

  /// Commands the wheel speeds of u0 = [omega_0, v_0] (Eq. 37 with the true r and b) for h
  /// seconds (round(h / timestep) physics steps) and writes the new state into q: beta_i from
  /// the hitches, theta_N (continuous) and x_N, y_N from body trailer_N.
  void advance(StateVector<double, kDynamic>& q, const Velocity<double>& u0, double h) noexcept;

  /// The wheels, motors and slips at the current instant.
  const PhysicsState& state() const noexcept;

  PhysicsModelInfo info() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The stepper that runs the testbed loop on a MujocoPlant (testbed.hpp, simulate_testbed_with).
struct MujocoStepper {
  MujocoPlant& plant;
  void advance(StateVector<double, kDynamic>& q, const Velocity<double>& u0, double h) noexcept {
    plant.advance(q, u0, h);
  }
};

}  // namespace ntrailer
