// Explicit instantiations of the testbed's real-time kernels (double and float), so that every
// build compiles all their members.
#include <ntrailer/core/estimation.hpp>
#include <ntrailer/testbed/actuators.hpp>
#include <ntrailer/testbed/testbed.hpp>

namespace ntrailer {

template class PostureEstimator<double>;
template class PostureEstimator<float>;
template class PostureEkf<double>;
template class PostureEkf<float>;
template class WheelDrives<double>;
template class WheelDrives<float>;
template struct TestbedParams<double, kDynamic>;
template struct TestbedParams<float, 3>;
template CheckResult check_testbed(const TestbedParams<double, kDynamic>&, double) noexcept;
template CheckResult check_testbed(const TestbedParams<float, 3>&, float) noexcept;

}  // namespace ntrailer
