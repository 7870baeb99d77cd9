// Proves that the real-time calls allocate nothing: the controller step (set-point and tracking,
// every status), the RK4 step and the reference sampler, for float and double, N fixed and N
// given at run time. Two independent guards, armed only around the calls under test:
// - every global operator new / delete is replaced by one that counts;
// - EIGEN_RUNTIME_NO_MALLOC: Eigen checks each of its heap allocations against
//   set_is_malloc_allowed(false). Its check is an eigen_assert, which NDEBUG would compile out,
//   so eigen_assert is routed to a counter here.
// A negative control shows that each guard does catch an allocation.
#include <cstddef>
#include <cstdlib>
#include <new>

namespace guard {
bool armed = false;
long news = 0;              // operator new calls while armed
long eigen_violations = 0;  // failed eigen_asserts (a disallowed malloc among them) while armed
}  // namespace guard

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x)                                  \
  do {                                                   \
    if (!(x) && guard::armed) ++guard::eigen_violations; \
  } while (false)

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/reference/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

// The replaced global allocation functions (all forms the program may call).
namespace {
void* counted_new(std::size_t n) {
  if (guard::armed) ++guard::news;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* counted_new_aligned(std::size_t n, std::align_val_t a) {
  if (guard::armed) ++guard::news;
  const std::size_t align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) {
  return counted_new(n);
}
void* operator new[](std::size_t n) {
  return counted_new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (guard::armed) ++guard::news;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  if (guard::armed) ++guard::news;
  return std::malloc(n ? n : 1);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace {

using namespace ntrailer;

// Runs `f` with both guards armed; returns {operator new calls, Eigen violations}.
template <typename F>
std::pair<long, long> allocations_in(F&& f) {
  guard::news = 0;
  guard::eigen_violations = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  guard::armed = true;
  f();
  guard::armed = false;
  Eigen::internal::set_is_malloc_allowed(true);
  return {guard::news, guard::eigen_violations};
}

#define EXPECT_NO_ALLOCATION(call)                                      \
  do {                                                                  \
    const auto counts = allocations_in([&] { call; });                  \
    EXPECT_EQ(counts.first, 0) << "operator new calls in: " #call;      \
    EXPECT_EQ(counts.second, 0) << "Eigen heap allocations in: " #call; \
  } while (false)

template <typename S, int Trailers>
struct Config {
  using Scalar = S;
  static constexpr int N = Trailers;
};
using Configs = ::testing::Types<Config<double, 3>, Config<double, kDynamic>, Config<float, 3>,
                                 Config<float, kDynamic>>;

template <typename C>
class NoAllocation : public ::testing::Test {
 protected:
  using Scalar = typename C::Scalar;
  static constexpr int N = C::N;
  static constexpr int kTrailers = 3;

  // E2A's vehicle (scenarios/e2a.yaml).
  static Vehicle<Scalar, N> vehicle() {
    const std::vector<TrailerParams<Scalar>> t(kTrailers, {Scalar(0.229), Scalar(0.048)});
    return Vehicle<Scalar, N>({Scalar(0.0293), Scalar(0.15), Scalar(6)}, t);
  }
  static ControllerParams<Scalar> set_point_params() {
    ControllerParams<Scalar> p;
    p.vfo.task = Task::set_point;
    p.vfo.sigma = -1;
    p.vfo.epsilon = Scalar(0.01);
    return p;
  }
  static StateVector<Scalar, N> initial_state() {
    StateVector<Scalar, N> q(kTrailers + 3);
    q << 0, 0, 0, Scalar(0.5), Scalar(0.3), Scalar(0.4);
    return q;
  }
};
TYPED_TEST_SUITE(NoAllocation, Configs);

// The guards themselves: an allocation under them is counted, so the tests below can fail.
TEST(NoAllocationGuard, CountsOperatorNewAndEigenHeapAllocations) {
  const auto by_new = allocations_in([] {
    std::vector<int> v(16);
    EXPECT_EQ(v.size(), 16u);
  });
  EXPECT_GE(by_new.first, 1);
  const auto by_eigen = allocations_in([] {
    Eigen::VectorXd x = Eigen::VectorXd::Ones(16);
    EXPECT_EQ(x.sum(), 16.0);
  });
  EXPECT_GE(by_eigen.second, 1);
}

// Drives E2A's closed loop for 40 s with the guard armed around every controller step and
// every RK4 step: statuses ok (scaled and not), in the envelope and goal_reached all occur.
TYPED_TEST(NoAllocation, ControllerAndRk4StepsOverAClosedLoopParking) {
  using Scalar = typename TestFixture::Scalar;
  constexpr int N = TestFixture::N;
  constexpr int n = TestFixture::kTrailers;
  const Vehicle<Scalar, N> v = TestFixture::vehicle();
  CascadedVfoController<Scalar, N> controller(v, TestFixture::set_point_params());
  ReferenceSampler<Scalar> reference(SetPoint<Scalar>{{0, Scalar(-0.7), 0}}, Scalar(-1));
  StateVector<Scalar, N> q = TestFixture::initial_state();
  Rk4Workspace<Scalar, N> work(n);
  int statuses[4] = {0, 0, 0, 0};
  int saturated = 0;
  const Scalar T_p = Scalar(0.01), h = T_p / 10;
  for (int k = 0; k <= 4000; ++k) {
    ReferenceSample<Scalar> ref;
    EXPECT_NO_ALLOCATION(ref = reference.sample(Scalar(k) * T_p));
    const Posture<Scalar> q_N{q[n], q[n + 1], q[n + 2]};
    ControlOutput<Scalar> out;
    EXPECT_NO_ALLOCATION(out = controller.step(ref, q_N, q.head(n)));
    ++statuses[int(out.status)];
    saturated += out.saturated;
    EXPECT_NO_ALLOCATION(for (int s = 0; s < 10; ++s) rk4_step(v, q, out.command, h, work));
    if (::testing::Test::HasFailure()) break;
  }
  EXPECT_GT(statuses[int(ControlStatus::ok)], 0);
  EXPECT_GT(statuses[int(ControlStatus::goal_reached)], 0);
  EXPECT_GT(saturated, 0);
}

TYPED_TEST(NoAllocation, TrackingStepAndNonFiniteInputs) {
  using Scalar = typename TestFixture::Scalar;
  constexpr int N = TestFixture::N;
  constexpr int n = TestFixture::kTrailers;
  ControllerParams<Scalar> p;
  p.vfo.task = Task::tracking;
  p.vfo.sigma = -1;
  p.vfo.epsilon = Scalar(0.02);
  CascadedVfoController<Scalar, N> controller(TestFixture::vehicle(), p);
  ReferenceSampler<Scalar> reference(LissajousTrajectory<Scalar>{}, Scalar(-1));
  const StateVector<Scalar, N> q = TestFixture::initial_state();
  const Posture<Scalar> q_N{q[n], q[n + 1], q[n + 2]};
  ControlOutput<Scalar> out;
  for (int k = 0; k < 100; ++k) {
    ReferenceSample<Scalar> ref;
    EXPECT_NO_ALLOCATION(ref = reference.sample(Scalar(k) * Scalar(0.01)));
    EXPECT_NO_ALLOCATION(out = controller.step(ref, q_N, q.head(n)));
    EXPECT_EQ(out.status, ControlStatus::ok);
  }
  const ReferenceSample<Scalar> ref = reference.sample(Scalar(1));
  const Posture<Scalar> bad{std::numeric_limits<Scalar>::quiet_NaN(), 0, 0};
  EXPECT_NO_ALLOCATION(out = controller.step(ref, bad, q.head(n)));
  EXPECT_EQ(out.status, ControlStatus::invalid_input);
}

// The posture estimator (include/ntrailer/core/estimation.hpp, being built in parallel) belongs
// here: a TYPED_TEST that constructs it outside the guard and calls its update step inside
// EXPECT_NO_ALLOCATION, over the same Configs.

}  // namespace
