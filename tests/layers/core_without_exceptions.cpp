// The real-time core instantiated with -fno-exceptions -fno-rtti (test
// layers.core_instantiated_without_exceptions): a header compiled alone checks only what is not a
// template, so this instantiates the vehicle and the controller, their validating constructors
// (detail::raise: abort without exceptions) and their non-throwing create() included.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/estimation.hpp>
#include <ntrailer/core/joint_filter.hpp>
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
template class JointFilter<float, 3>;
template class JointFilter<double, kDynamic>;

}  // namespace ntrailer

int core_without_exceptions() {
  using namespace ntrailer;
  const std::array<TrailerParams<float>, 3> trailers{};
  const auto checked = Vehicle<float, 3>::create(TractorParams<float>{}, trailers);
  const Vehicle<float, 3> vehicle(TractorParams<float>{}, trailers);  // aborts if invalid
  const CascadedVfoController<float, 3> controller(vehicle, {});      // aborts if invalid
  // The joint-limit filter's member template and the bound it applies, in float.
  JointFilter<float, 3> filter(3);
  const JointVector<float, 3> beta = JointVector<float, 3>::Zero();
  const FilteredCommand<float> f =
      filter.filter(vehicle, beta, Velocity<float>(1, -0.1f), JointFilterParams<float>{}, 0.01f);
  return checked && f.feasible ? controller.model().trailer_count() : 0;
}
