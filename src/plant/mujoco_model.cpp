// The MJCF of the physics plant, generated from the vehicle section and plant: (plant.hpp), and
// the refusal of a physics plant in a build without MuJoCo. Needs no MuJoCo itself.
#include <ntrailer/plant/plant.hpp>

#include <charconv>
#include <cmath>
#include <sstream>

namespace ntrailer {
namespace {

// Shortest round-trip form: the same parameters give the same bytes.
std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string vec(std::initializer_list<double> v) {
  std::string s;
  for (double x : v) s += (s.empty() ? "" : " ") + num(x);
  return s;
}

constexpr double kWheelWidth = 0.01;  // [m] drawn width of every wheel

// A wheel's inertia: a disc of radius r and width w about its axle (local y), m r^2 / 2, and
// about a diameter, m (3 r^2 + w^2) / 12.
std::string wheel_inertia(double m, double r) {
  const double axle = m * r * r / 2, diameter = m * (3 * r * r + kWheelWidth * kWheelWidth) / 12;
  return vec({diameter, axle, diameter});
}

// A flat body's yaw inertia I about z: by the perpendicular-axis theorem I = I_x + I_y, taken
// as I / 2 each (a body as long as it is wide; only I matters for planar motion).
std::string flat_inertia(double yaw) {
  return vec({yaw / 2, yaw / 2, yaw});
}

void wheel(std::ostringstream& x, const std::string& indent, const std::string& name, double y,
           double r, double mass, double damping = 0) {
  x << indent << "<body name=\"" << name << "\" pos=\"" << vec({0, y, 0}) << "\">\n"
    << indent << "  <joint name=\"" << name << "\" type=\"hinge\" axis=\"0 1 0\"";
  if (damping > 0) x << " damping=\"" << num(damping) << "\"";
  x << "/>\n"
    << indent << "  <inertial pos=\"0 0 0\" mass=\"" << num(mass) << "\" diaginertia=\""
    << wheel_inertia(mass, r)
    << "\"/>\n"
    // The contact: a sphere of the wheel's radius, one point on the floor as a thin wheel has;
    // the cylinder is drawn only.
    << indent << "  <geom name=\"" << name << "\" type=\"sphere\" size=\"" << num(r) << "\"/>\n"
    << indent << "  <geom type=\"cylinder\" size=\"" << vec({r, kWheelWidth / 2})
    << "\" zaxis=\"0 1 0\" rgba=\"0.1 0.1 0.1 1\"/>\n"
    << indent << "</body>\n";
}

}  // namespace

std::optional<std::string> plant_refusal(const PlantParams& plant, bool available) {
  if (plant.model != PlantModel::mujoco || available) return std::nullopt;
  return "plant.model: mujoco needs MuJoCo, which this build of ntrailer lacks: install "
         "libmujoco-dev (scripts/install-deps.sh) and rebuild with -DNTRAILER_WITH_MUJOCO=ON";
}

std::string mujoco_model_xml(const Vehicle<double>& v, const PlantParams& p) {
  const int n = v.trailer_count();
  const double r = v.tractor().wheel_radius, b = v.tractor().wheel_base, mu = p.friction;
  const bool euler = p.integrator == PlantIntegrator::euler;
  const double drive_damping = euler ? p.motor_gain : 0;
  std::ostringstream x;
  x << "<!-- ntrailer: the vehicle of the scenario as rigid bodies (docs/physics.md). Frames: "
       "each segment's origin at its axle midpoint, x forward, z up; hitch_i's angle is "
       "beta_i. -->\n"
    << "<mujoco model=\"ntrailer\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
    // Implicit: the drives' velocity gain on light wheels is stiff (k / I ~ 4000 1/s), which
    // explicit integration does not hold at a 1 ms step.
    << "  <option timestep=\"" << num(p.timestep) << "\" integrator=\""
    << (euler ? "Euler" : "implicit")
    << "\"/>\n"
    // No automatic collisions: the floor's contacts are the explicit pairs below.
    << "  <default><geom contype=\"0\" conaffinity=\"0\" rgba=\"0.6 0.6 0.7 1\"/></default>\n"
    << "  <worldbody>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" rgba=\"0.9 0.9 0.9 1\"/>\n";

  // The tractor: its centre of mass a third of the way to the support ball, so that the ball
  // carries a third of the body and the driven wheels the rest.
  const double ball = r / 2;
  x << "    <body name=\"tractor\" pos=\"" << vec({0, 0, r}) << "\">\n"
    << "      <freejoint name=\"tractor\"/>\n"
    << "      <inertial pos=\"" << vec({p.support_offset / 3, 0, 0}) << "\" mass=\""
    << num(p.tractor_mass) << "\" diaginertia=\"" << flat_inertia(p.tractor_inertia) << "\"/>\n"
    << "      <geom type=\"box\" pos=\"" << vec({p.support_offset / 3, 0, r / 2}) << "\" size=\""
    << vec({p.support_offset, b / 2 - kWheelWidth, r / 2}) << "\"/>\n"
    << "      <geom name=\"support\" type=\"sphere\" pos=\"" << vec({p.support_offset, 0, ball - r})
    << "\" size=\"" << num(ball) << "\"/>\n";
  wheel(x, "      ", MujocoNames::wheel_right, -b / 2, r, p.wheel_mass, drive_damping);
  wheel(x, "      ", MujocoNames::wheel_left, b / 2, r, p.wheel_mass, drive_damping);

  // Trailer i: a child of segment i - 1; at beta = 0 its axle midpoint lies L_hi + L_i behind
  // the one before (H_i = P_(i-1) - L_hi g, P_i = H_i - L_i g, Fig. 1); its load over its axle.
  std::string indent = "      ";
  for (int i = 1; i <= n; ++i) {
    const double L = v.lengths()[i - 1], L_h = v.hitch_offsets()[i - 1];
    const double m = p.trailer_masses.empty() ? p.trailer_mass : p.trailer_masses[i - 1];
    const double yaw = p.trailer_inertia * m / p.trailer_mass;
    const std::string name = MujocoNames::trailer(i);
    x << indent << "<body name=\"" << name << "\" pos=\"" << vec({-(L_h + L), 0, 0}) << "\">\n"
      << indent << "  <joint name=\"" << MujocoNames::hitch(i) << "\" type=\"hinge\" pos=\""
      << vec({L, 0, 0}) << "\" axis=\"0 0 -1\"/>\n"
      << indent << "  <inertial pos=\"0 0 0\" mass=\"" << num(m) << "\" diaginertia=\""
      << flat_inertia(yaw) << "\"/>\n"
      << indent << "  <geom type=\"box\" pos=\"" << vec({L / 2, 0, r / 2}) << "\" size=\""
      << vec({L / 2, b / 3, r / 4}) << "\"/>\n";
    wheel(x, indent + "  ", name + "_wheel_right", -b / 2, r, p.wheel_mass);
    wheel(x, indent + "  ", name + "_wheel_left", b / 2, r, p.wheel_mass);
    indent += "  ";
  }
  for (int i = n; i >= 0; --i) {
    indent.resize(indent.size() - 2);
    x << indent << "</body>\n";
  }
  x << "  </worldbody>\n";

  // Contacts with the floor: each wheel slides with friction mu (torsional and rolling
  // friction negligible); the support ball is frictionless (condim 1), a caster.
  const std::string wheel_friction = vec({mu, mu, 0.005, 0.0001, 0.0001});
  x << "  <contact>\n";
  const auto pair = [&](const std::string& geom) {
    x << "    <pair geom1=\"floor\" geom2=\"" << geom << "\" condim=\"3\" friction=\""
      << wheel_friction << "\"/>\n";
  };
  pair(MujocoNames::wheel_right);
  pair(MujocoNames::wheel_left);
  for (int i = 1; i <= n; ++i) {
    pair(MujocoNames::trailer(i) + "_wheel_right");
    pair(MujocoNames::trailer(i) + "_wheel_left");
  }
  x << "    <pair geom1=\"floor\" geom2=\"support\" condim=\"1\"/>\n"
    << "  </contact>\n";

  // The drives: tau = k (omega* - omega), |tau| <= motor_torque, omega* clipped to motor_speed.
  const bool speed_limited = std::isfinite(p.motor_speed);
  x << "  <actuator>\n";
  for (const char* side : {"right", "left"}) {
    const std::string s(side);
    if (euler) {  // the drive law at each step (MujocoPlant), its gain k the joint's damping
      x << "    <motor name=\"motor_" << s << "\" joint=\"wheel_" << s
        << "\" ctrllimited=\"false\"/>\n";
      continue;
    }
    x << "    <velocity name=\"motor_" << s << "\" joint=\"wheel_" << s << "\" kv=\""
      << num(p.motor_gain) << "\" forcelimited=\"true\" forcerange=\""
      << vec({-p.motor_torque, p.motor_torque}) << "\"";
    if (speed_limited)
      x << " ctrllimited=\"true\" ctrlrange=\"" << vec({-p.motor_speed, p.motor_speed}) << "\"";
    else
      x << " ctrllimited=\"false\"";
    x << "/>\n";
  }
  x << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

std::string plant_model_xml(const Vehicle<double>& vehicle, const PlantParams& plant) {
  return plant.xml.empty() ? mujoco_model_xml(vehicle, plant) : plant.xml;
}

}  // namespace ntrailer
