// The header-only real-time core alone: a fixed-size controller, one step.
#include <ntrailer/core/cascade.hpp>

#include <array>

int main() {
  const std::array<ntrailer::TrailerParams<float>, 3> trailers{};
  auto vehicle = ntrailer::Vehicle<float, 3>::create(ntrailer::TractorParams<float>{}, trailers);
  if (!vehicle) return 1;
  ntrailer::CascadedVfoController<float, 3> controller(*vehicle, {});
  const auto out = controller.step(ntrailer::ReferenceSample<float>::set_point(0, -0.7f, 0),
                                   {0.5f, 0.3f, 0.4f}, Eigen::Vector3f::Zero());
  return out.status == ntrailer::ControlStatus::ok ? 0 : 1;
}
