// ntrailer._ntrailer: the Python shell over the library (pybind11). It translates only: every
// number comes from the same C++ calls the CLI makes, so results are bit-identical to it.
//
// Conventions: double precision, N given at run time; vectors are numpy float64 arrays
// (copies, never views into the controller); the library's enums are Python IntEnums; library
// errors become ntrailer.ScenarioError / ParameterError (ValueError) and OutputError (OSError)
// with the C++ message unchanged; defaults are the C++ structs' own. One bind_*.cpp per concern,
// helpers in bindings.hpp.
#include <ntrailer/version.hpp>

#include "bindings.hpp"

PYBIND11_MODULE(_ntrailer, m) {
  using namespace ntrailer_python;
  m.doc() =
      "Cascaded VFO control of non-standard N-trailer robots (compiled core of ntrailer).\n\n"
      "Double precision, N trailers given at run time. Angles in rad, lengths in m, times in s.\n"
      "Orientations are continuous (never wrapped); only errors are wrapped onto [-pi, pi).";
  m.attr("__version__") = ntrailer::kVersion;
  m.attr("MAX_NESTING") = kMaxPythonNesting;
  bind_enums(m);
  bind_core(m);
  bind_reference(m);
  bind_testbed(m);
  bind_guard(m);
  bind_path(m);
  bind_scenario(m);
  bind_sweep(m);
  bind_compare(m);
}
