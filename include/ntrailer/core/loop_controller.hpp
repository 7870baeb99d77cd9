// The loop-controller interface: what the closed loops (simulate_closed_loop, simulation.hpp;
// simulate_testbed, testbed.hpp) drive, so that every controller is an ingredient of the same
// loop rather than a loop of its own.
//
// A compile-time interface (no virtual dispatch in the step): a type C is a loop controller when
//   const Vehicle<Scalar, N>& model() const noexcept;   // the controller's model
//   Step step(Scalar t, const Posture<Scalar>& q_N,
//             const Eigen::Ref<const JointVector<Scalar, N>>& beta) noexcept;
// where t [s] is the control instant (t_k = k T, never going backwards), q_N the posture of the
// last trailer the controller gets (the truth, or an estimate on the testbed) and beta the joint
// angles it gets (true or measured) [rad], and Step has at least the members
//   ControlOutput<Scalar> control;      // the command, held over [t_k, t_k + T), and diagnostics
//   ReferenceSample<Scalar> reference;  // the reference the command was computed for
// (LoopStep below), plus whatever per-instant data the controller reports (a path follower's
// phase, a guard's factor). The controller samples its own reference: a set-point, a trajectory,
// a path, or none at all. A run picks its controller once, outside the loop (a template
// argument or one std::visit), so the step stays a direct call: noexcept, no allocation.
#pragma once

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/types.hpp>

namespace ntrailer {

/// The least a loop controller's step returns.
template <typename Scalar>
struct LoopStep {
  ControlOutput<Scalar> control;      ///< command (held over the next period) and diagnostics
  ReferenceSample<Scalar> reference;  ///< the reference the command was computed for
};

/// A reference-fed controller (CascadedVfoController, JointLimitedController, anything with
/// step(reference, q_N, beta) and model()) and its reference sampler (ReferenceSampler,
/// SetPointSampler, anything with sample(t)) as one loop controller: step(t, ...) samples the
/// reference at t and steps the controller on it. Holds both by reference.
template <typename Controller, typename Sampler>
class ReferenceTracker {
 public:
  ReferenceTracker(Controller& controller, Sampler& reference) noexcept
      : controller_(controller), reference_(reference) {}

  template <typename Scalar, typename Joints>
  LoopStep<Scalar> step(Scalar t, const Posture<Scalar>& q_N, const Joints& beta) noexcept {
    LoopStep<Scalar> out;
    out.reference = reference_.sample(t);
    out.control = controller_.step(out.reference, q_N, beta);
    return out;
  }

  decltype(auto) model() const noexcept { return controller_.model(); }
  Controller& controller() noexcept { return controller_; }

 private:
  Controller& controller_;
  Sampler& reference_;
};

}  // namespace ntrailer
