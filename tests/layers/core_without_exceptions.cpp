// The real-time core instantiated with -fno-exceptions -fno-rtti (test
// layers.core_instantiated_without_exceptions): a header compiled alone checks only what is not a
// template, so this instantiates the vehicle and the controller, their validating constructors
// (detail::raise: abort without exceptions) and their non-throwing create() included.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/estimation.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <array>

namespace ntrailer {

template class Vehicle<float, 3>;
template class Vehicle<double, kDynamic>;
template class CascadedVfoController<float, 3>;
template class CascadedVfoController<double, kDynamic>;
template class PostureEstimator<float>;
template class PostureEkf<float>;
template class PostureEkf<double, 4>;

}  // namespace ntrailer

int core_without_exceptions() {
  using namespace ntrailer;
  const std::array<TrailerParams<float>, 3> trailers{};
  const auto checked = Vehicle<float, 3>::create(TractorParams<float>{}, trailers);
  const Vehicle<float, 3> vehicle(TractorParams<float>{}, trailers);  // aborts if invalid
  const CascadedVfoController<float, 3> controller(vehicle, {});      // aborts if invalid
  return checked ? controller.model().trailer_count() : 0;
}
