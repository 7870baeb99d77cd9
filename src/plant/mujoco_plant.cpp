// The vehicle in MuJoCo (plant.hpp): loads the MJCF from memory, maps its named bodies, joints
// and actuators onto the chain, steps it under the tractor's wheel commands and reads the state
// q = [beta, theta_N, x_N, y_N] back.
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/plant/plant.hpp>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace ntrailer {

bool mujoco_available() noexcept {
  return true;
}

namespace {

[[noreturn]] void refuse(const std::string& what) {
  throw Error(ErrorKind::invalid_input, "plant: " + what);
}

int id_of(const mjModel* m, int type, const std::string& name, const char* kind) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) refuse("the model has no " + std::string(kind) + " '" + name + "'");
  return id;
}

}  // namespace

struct MujocoPlant::Impl {
  mjModel* m{nullptr};
  mjData* d{nullptr};
  Vehicle<double> vehicle;
  int n;
  int free_qpos{0};
  std::vector<int> hitch_qpos, hitch_joint, bodies;  // bodies: tractor, trailer_1..N
  int wheel_qvel[2]{0, 0}, wheel_body[2]{0, 0}, motor[2]{0, 0};
  double theta_N{0};
  // The Euler drive law (PlantIntegrator::euler with the generated model).
  bool drive_law{false};
  double gain{0}, max_torque{0}, max_speed{0};
  WheelSpeeds<double> drive_torque;
  PhysicsState state;

  explicit Impl(const Vehicle<double>& v) : vehicle(v), n(v.trailer_count()) {}
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  void load(const std::string& xml) {
    // The text as the one file of a virtual file system (mjVFS is ~2 MB: not on the stack).
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* name = "model.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, int(xml.size())) != 0)
      refuse("the model cannot be staged for loading");
    const int f = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[f], xml.data(), xml.size());
    char error[1000] = "";
    m = mj_loadXML(name, vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
    if (!m) {
      std::string e(error);
      for (char& c : e)
        if (c == '\n' || c == '\r') c = ' ';
      refuse("the model does not load: " + e);
    }
    d = mj_makeData(m);
  }

  void map_names() {
    const int tractor = id_of(m, mjOBJ_BODY, MujocoNames::tractor, "body");
    const int j = m->body_jntadr[tractor];
    if (j < 0 || m->jnt_type[j] != mjJNT_FREE)
      refuse("body 'tractor' must have a free joint as its first joint");
    free_qpos = m->jnt_qposadr[j];
    bodies.push_back(tractor);
    for (int i = 1; i <= n; ++i) {
      bodies.push_back(id_of(m, mjOBJ_BODY, MujocoNames::trailer(i), "body"));
      const int h = id_of(m, mjOBJ_JOINT, MujocoNames::hitch(i), "joint");
      if (m->jnt_type[h] != mjJNT_HINGE)
        refuse("joint '" + MujocoNames::hitch(i) + "' must be a hinge");
      hitch_joint.push_back(h);
      hitch_qpos.push_back(m->jnt_qposadr[h]);
    }
    const char* wheels[2] = {MujocoNames::wheel_right, MujocoNames::wheel_left};
    const char* motors[2] = {MujocoNames::motor_right, MujocoNames::motor_left};
    for (int s = 0; s < 2; ++s) {
      const int w = id_of(m, mjOBJ_JOINT, wheels[s], "joint");
      wheel_qvel[s] = m->jnt_dofadr[w];
      wheel_body[s] = m->jnt_bodyid[w];
      motor[s] = id_of(m, mjOBJ_ACTUATOR, motors[s], "actuator");
    }
    state.skid.assign(std::size_t(n + 1), 0.0);
  }

  // q0 -> the tractor's posture (segment_poses) and the hitch angles; at rest.
  void place(const StateVector<double, kDynamic>& q0) {
    mj_resetData(m, d);
    std::vector<SegmentPose<double>> poses(std::size_t(n + 1));
    segment_poses(vehicle, q0, poses);
    const Posture<double>& p0 = poses[0].posture;
    mjtNum* q = d->qpos + free_qpos;
    q[0] = p0.x, q[1] = p0.y;  // q[2]: the model's own height of the tractor
    q[3] = std::cos(p0.theta / 2), q[4] = 0, q[5] = 0, q[6] = std::sin(p0.theta / 2);
    for (int i = 0; i < n; ++i) d->qpos[hitch_qpos[std::size_t(i)]] = q0[i];
    mj_forward(m, d);
    theta_N = q0[n];
    observe();
  }

  // Positions and velocities of every body from qpos, qvel (after a step, MuJoCo's are those
  // before its last integration), then the state's slips.
  void observe() noexcept {
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_comVel(m, d);
    const double r = vehicle.tractor().wheel_radius;
    const mjtNum* R0 = d->xmat + 9 * bodies[0];
    mjtNum vel[6];
    for (int s = 0; s < 2; ++s) {
      const double w = d->qvel[wheel_qvel[s]];
      mj_objectVelocity(m, d, mjOBJ_XBODY, wheel_body[s], vel, 0);
      const double forward = vel[3] * R0[0] + vel[4] * R0[3] + vel[5] * R0[6];
      (s == 0 ? state.wheels.right : state.wheels.left) = w;
      (s == 0 ? state.torques.right : state.torques.left) =
          drive_law ? (s == 0 ? drive_torque.right : drive_torque.left)
                    : d->actuator_force[motor[s]];
      (s == 0 ? state.slip.right : state.slip.left) = r * w - forward;
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      mj_objectVelocity(m, d, mjOBJ_XBODY, bodies[i], vel, 1);  // in the body's frame
      state.skid[i] = vel[4];
    }
  }

  void read(StateVector<double, kDynamic>& q) noexcept {
    for (int i = 0; i < n; ++i) q[i] = d->qpos[hitch_qpos[std::size_t(i)]];
    const int b = bodies[std::size_t(n)];
    const mjtNum* R = d->xmat + 9 * b;
    theta_N = nearest_branch(std::atan2(R[3], R[0]), theta_N);
    q[n] = theta_N;
    q[n + 1] = d->xpos[3 * b];
    q[n + 2] = d->xpos[3 * b + 1];
  }
};

MujocoPlant::MujocoPlant(const Vehicle<double>& vehicle, const PlantParams& plant,
                         const std::string& xml, const StateVector<double, kDynamic>& q0)
    : impl_(std::make_unique<Impl>(vehicle)) {
  // Everything else the plant's keys say is in the MJCF.
  impl_->drive_law = plant.integrator == PlantIntegrator::euler && plant.xml.empty();
  impl_->gain = plant.motor_gain;
  impl_->max_torque = plant.motor_torque;
  impl_->max_speed = plant.motor_speed;
  impl_->load(xml);
  impl_->map_names();
  impl_->place(q0);
}

MujocoPlant::~MujocoPlant() = default;
MujocoPlant::MujocoPlant(MujocoPlant&&) noexcept = default;
MujocoPlant& MujocoPlant::operator=(MujocoPlant&&) noexcept = default;

void MujocoPlant::advance(StateVector<double, kDynamic>& q, const Velocity<double>& u0,
                          double h) noexcept {
  Impl& s = *impl_;
  const WheelSpeeds<double> w = wheel_speeds(s.vehicle.tractor(), u0);
  const long steps = std::max(1L, std::lround(h / s.m->opt.timestep));
  if (!s.drive_law) {
    s.d->ctrl[s.motor[0]] = w.right;
    s.d->ctrl[s.motor[1]] = w.left;
    for (long k = 0; k < steps; ++k) mj_step(s.m, s.d);
  } else {
    // tau = clip(k (omega* - omega), +-tau_max): its -k omega part is the joint's damping, which
    // Euler integrates implicitly, the rest the motor's control at the step's start.
    const double target[2] = {std::clamp(w.right, -s.max_speed, s.max_speed),
                              std::clamp(w.left, -s.max_speed, s.max_speed)};
    for (long k = 0; k < steps; ++k) {
      for (int i = 0; i < 2; ++i) {
        const double omega = s.d->qvel[s.wheel_qvel[i]];
        const double tau = std::clamp(s.gain * (target[i] - omega), -s.max_torque, s.max_torque);
        (i == 0 ? s.drive_torque.right : s.drive_torque.left) = tau;
        s.d->ctrl[s.motor[i]] = tau + s.gain * omega;
      }
      mj_step(s.m, s.d);
    }
  }
  s.observe();
  s.read(q);
}

const PhysicsState& MujocoPlant::state() const noexcept {
  return impl_->state;
}

PhysicsModelInfo MujocoPlant::info() const {
  const Impl& s = *impl_;
  PhysicsModelInfo info;
  info.bodies = s.m->nbody;
  info.joints = s.m->njnt;
  info.actuators = s.m->nu;
  info.timestep = s.m->opt.timestep;
  for (int b = 0; b < s.m->nbody; ++b) info.total_mass += s.m->body_mass[b];
  for (int b : s.bodies) info.masses.push_back(s.m->body_mass[b]);
  // The hitches at qpos0 (beta = 0, the tractor at the model's origin facing +x).
  mjData* d0 = mj_makeData(s.m);
  mj_forward(s.m, d0);
  for (int h : s.hitch_joint) info.hitches.emplace_back(d0->xanchor[3 * h], d0->xanchor[3 * h + 1]);
  mj_deleteData(d0);
  return info;
}

}  // namespace ntrailer
