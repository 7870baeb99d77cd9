// Explicit instantiations of the real-time core for the scalar types and trailer counts the
// library promises (double and float; N fixed and dynamic), so that every build compiles them.
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/reference/reference.hpp>

namespace ntrailer {

template class Vehicle<double, kDynamic>;
template class Vehicle<float, kDynamic>;
template class Vehicle<double, 3>;
template class Vehicle<float, 3>;
template class CascadedVfoController<double, kDynamic>;
template class CascadedVfoController<float, kDynamic>;
template class CascadedVfoController<double, 3>;
template class CascadedVfoController<float, 3>;
template class ReferenceSampler<double>;
template class ReferenceSampler<float>;
template void rk4_step<double, kDynamic>(const Vehicle<double, kDynamic>&,
                                         StateVector<double, kDynamic>&, const Velocity<double>&,
                                         double, Rk4Workspace<double, kDynamic>&) noexcept;
template void rk4_step<float, 3>(const Vehicle<float, 3>&, StateVector<float, 3>&,
                                 const Velocity<float>&, float, Rk4Workspace<float, 3>&) noexcept;

}  // namespace ntrailer
