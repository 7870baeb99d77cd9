// ntrailer._ntrailer: references (set-points, analytic trajectories) and their sampler.
#include "bindings.hpp"

namespace ntrailer_python {

void bind_reference(py::module_& m) {
  // ---- references --------------------------------------------------------------------------
  using Curve = nt::CurvePoint<double>;
  py::class_<Curve>(m, "CurvePoint", "A point of a reference curve: p_r, p_r', p_r''.")
      .def_property_readonly(
          "position", [](const Curve& c) { return Vec2(c.position); }, "[m]")
      .def_property_readonly(
          "velocity", [](const Curve& c) { return Vec2(c.velocity); }, "[m/s]")
      .def_property_readonly(
          "acceleration", [](const Curve& c) { return Vec2(c.acceleration); }, "[m/s^2]");

  using Sample = nt::ReferenceSample<double>;
  py::class_<Sample>(m, "ReferenceSample", "What the controller needs of the reference at t.")
      .def(py::init<>())
      .def(py::init([](const Posture& p, const Vec2& v, const Vec2& a, const Vec2& u) {
             Sample s;
             s.posture = p;
             s.velocity = v;
             s.acceleration = a;
             s.unicycle = u;
             return s;
           }),
           "posture"_a, "velocity"_a = Vec2(Sample{}.velocity),
           "acceleration"_a = Vec2(Sample{}.acceleration), "unicycle"_a = Vec2(Sample{}.unicycle))
      .def_static("set_point", &Sample::set_point, "theta"_a, "x"_a, "y"_a,
                  "A constant posture: zero velocity and acceleration.")
      .def_readwrite("posture", &Sample::posture, "q_Nr = [theta_Nr, x_Nr, y_Nr]")
      .def_property(
          "velocity", [](const Sample& s) { return Vec2(s.velocity); },
          [](Sample& s, const Vec2& v) { s.velocity = v; }, "v_r* = [x_Nr', y_Nr'] [m/s]")
      .def_property(
          "acceleration", [](const Sample& s) { return Vec2(s.acceleration); },
          [](Sample& s, const Vec2& v) { s.acceleration = v; }, "(v_r*)' [m/s^2]")
      .def_property(
          "unicycle", [](const Sample& s) { return Vec2(s.unicycle); },
          [](Sample& s, const Vec2& v) { s.unicycle = v; }, "u_Nr = [omega_Nr, v_Nr] (Eq. 15)")
      .def("__repr__", [](const Sample& s) {
        return "ReferenceSample(theta=" + repr_number(s.posture.theta) +
               ", x=" + repr_number(s.posture.x) + ", y=" + repr_number(s.posture.y) + ")";
      });

  using SetPoint = nt::SetPoint<double>;
  py::class_<SetPoint>(m, "SetPoint", "A constant posture q_Nr (Eq. 13).")
      .def(py::init([](double theta, double x, double y) {
             return SetPoint{{theta, x, y}};
           }),
           "theta"_a, "x"_a, "y"_a)
      .def_readwrite("posture", &SetPoint::posture)
      .def("__repr__", [](const SetPoint& s) {
        return "SetPoint(theta=" + repr_number(s.posture.theta) +
               ", x=" + repr_number(s.posture.x) + ", y=" + repr_number(s.posture.y) + ")";
      });

  using Ellipse = nt::EllipseTrajectory<double>;
  py::class_<Ellipse>(m, "EllipseTrajectory",
                      "x = cx + ax cos(omega t + phase), y = cy + ay sin(omega t + phase) (E3).")
      .def(py::init([](double ax, double ay, double omega, double phase, double cx, double cy) {
             return Ellipse{ax, ay, omega, phase, cx, cy};
           }),
           "ax"_a = Ellipse{}.ax, "ay"_a = Ellipse{}.ay, "omega"_a = Ellipse{}.omega,
           "phase"_a = Ellipse{}.phase, "cx"_a = Ellipse{}.cx, "cy"_a = Ellipse{}.cy)
      .def_readwrite("ax", &Ellipse::ax, "[m]")
      .def_readwrite("ay", &Ellipse::ay, "[m]")
      .def_readwrite("omega", &Ellipse::omega, "[rad/s], != 0")
      .def_readwrite("phase", &Ellipse::phase, "[rad]")
      .def_readwrite("cx", &Ellipse::cx, "[m]")
      .def_readwrite("cy", &Ellipse::cy, "[m]")
      .def("evaluate", &Ellipse::evaluate, "t"_a, "Position, velocity, acceleration at t [s].")
      .def("__repr__", [](const Ellipse& e) {
        return "EllipseTrajectory(ax=" + repr_number(e.ax) + ", ay=" + repr_number(e.ay) +
               ", omega=" + repr_number(e.omega) + ", phase=" + repr_number(e.phase) +
               ", cx=" + repr_number(e.cx) + ", cy=" + repr_number(e.cy) + ")";
      });

  using Lissajous = nt::LissajousTrajectory<double>;
  py::class_<Lissajous>(m, "LissajousTrajectory",
                        "x = cx + ax sin(wx t + px), y = cy + ay sin(wy t + py) (E4: wx = 2 wy).")
      .def(py::init([](double ax, double ay, double wx, double wy, double px, double py_, double cx,
                       double cy) { return Lissajous{ax, ay, wx, wy, px, py_, cx, cy}; }),
           "ax"_a = Lissajous{}.ax, "ay"_a = Lissajous{}.ay, "wx"_a = Lissajous{}.wx,
           "wy"_a = Lissajous{}.wy, "px"_a = Lissajous{}.px, "py"_a = Lissajous{}.py,
           "cx"_a = Lissajous{}.cx, "cy"_a = Lissajous{}.cy)
      .def_readwrite("ax", &Lissajous::ax, "[m]")
      .def_readwrite("ay", &Lissajous::ay, "[m]")
      .def_readwrite("wx", &Lissajous::wx, "[rad/s]")
      .def_readwrite("wy", &Lissajous::wy, "[rad/s]")
      .def_readwrite("px", &Lissajous::px, "[rad]")
      .def_readwrite("py", &Lissajous::py, "[rad]")
      .def_readwrite("cx", &Lissajous::cx, "[m]")
      .def_readwrite("cy", &Lissajous::cy, "[m]")
      .def("evaluate", &Lissajous::evaluate, "t"_a, "Position, velocity, acceleration at t [s].")
      .def("__repr__", [](const Lissajous& l) {
        return "LissajousTrajectory(ax=" + repr_number(l.ax) + ", ay=" + repr_number(l.ay) +
               ", wx=" + repr_number(l.wx) + ", wy=" + repr_number(l.wy) +
               ", px=" + repr_number(l.px) + ", py=" + repr_number(l.py) +
               ", cx=" + repr_number(l.cx) + ", cy=" + repr_number(l.cy) + ")";
      });

  using Line = nt::LineTrajectory<double>;
  py::class_<Line>(
      m, "LineTrajectory",
      "A straight line at constant speed: p = p_0 + speed t [cos heading, sin heading].")
      .def(py::init([](double x0, double y0, double heading, double speed) {
             return Line{x0, y0, heading, speed};
           }),
           "x0"_a = Line{}.x0, "y0"_a = Line{}.y0, "heading"_a = Line{}.heading,
           "speed"_a = Line{}.speed)
      .def_readwrite("x0", &Line::x0, "[m]")
      .def_readwrite("y0", &Line::y0, "[m]")
      .def_readwrite("heading", &Line::heading, "direction of p' [rad]")
      .def_readwrite("speed", &Line::speed, "||p'|| [m/s], > 0")
      .def("evaluate", &Line::evaluate, "t"_a, "Position, velocity, acceleration at t [s].");

  using Circle = nt::CircleTrajectory<double>;
  py::class_<Circle>(m, "CircleTrajectory",
                     "p = c + radius [cos(omega t + phase), sin(omega t + phase)].")
      .def(py::init([](double cx, double cy, double radius, double omega, double phase) {
             return Circle{cx, cy, radius, omega, phase};
           }),
           "cx"_a = Circle{}.cx, "cy"_a = Circle{}.cy, "radius"_a = Circle{}.radius,
           "omega"_a = Circle{}.omega, "phase"_a = Circle{}.phase)
      .def_readwrite("cx", &Circle::cx, "[m]")
      .def_readwrite("cy", &Circle::cy, "[m]")
      .def_readwrite("radius", &Circle::radius, "[m], > 0")
      .def_readwrite("omega", &Circle::omega, "[rad/s], != 0")
      .def_readwrite("phase", &Circle::phase, "[rad]")
      .def("evaluate", &Circle::evaluate, "t"_a, "Position, velocity, acceleration at t [s].");

  m.def("unicycle_velocity", &nt::unicycle_velocity<double>, "point"_a, "sigma"_a,
        "Eq. 15 inverted: u_Nr = [omega_Nr, v_Nr] that follows the curve with strategy sigma.");

  py::class_<Sampler>(m, "ReferenceSampler",
                      "Samples a reference over time with theta_Nr kept continuous "
                      "(Atan2c, nearest branch). Times must not go backwards; reset() restarts.")
      .def(py::init<const nt::Reference<double>&, double>(), "reference"_a, "sigma"_a)
      .def("sample", &Sampler::sample, "t"_a, "The reference at t [s].")
      .def(
          "sample_many",
          [](Sampler& s, const std::vector<double>& times) {
            const py::ssize_t n = py::ssize_t(times.size());
            py::array_t<double> out({n, py::ssize_t(7)});
            auto o = out.mutable_unchecked<2>();
            for (py::ssize_t k = 0; k < n; ++k) {
              const Sample r = s.sample(times[std::size_t(k)]);
              const double row[7] = {r.posture.theta, r.posture.x,   r.posture.y,  r.velocity.x(),
                                     r.velocity.y(),  r.unicycle[0], r.unicycle[1]};
              for (int c = 0; c < 7; ++c) o(k, c) = row[c];
            }
            return out;
          },
          "times"_a,
          "Samples at increasing times; rows [theta_r, x_r, y_r, x_r', y_r', omega_Nr, v_Nr].")
      .def("reset", &Sampler::reset)
      .def_property_readonly("reference", &Sampler::reference)
      .def_property_readonly("sigma", &Sampler::sigma);
}

}  // namespace ntrailer_python
