// ReferenceStrategy: the common interface of the reference-level contact reactions, so that the
// tick loop can switch strategies by name (docs/law.md "Reaction strategies"), and the descriptor
// every strategy declares in its own header (ReferenceStrategyKind below).
//
// Per control sample a strategy maps (t [s], nominal reference sn [m], measured force F [N]) to the
// desired reference sd [m], all in the world frame W; F is the force of the environment on the
// robot. Every strategy detects contact with a ContactDetector (the gate |F_i| >= fth, first
// passing sample = tc, latched until Reset), so for the same force log all of them report the same
// tc.
//
// Common discrete-time rules (as for ReferenceShaper): dt = t_i - t_{i-1}, 0 for the first sample;
// t must not decrease; the detection sample integrates nothing (sd(tc) = sn(tc) for every
// strategy); Reset() re-arms the detection and clears the reaction state but keeps the sample
// clock.
//
// Real-time contract: Step() and Reset() allocate nothing, throw nothing and do no I/O; parameters
// are validated once, in the constructors and in MakeReferenceStrategy (std::invalid_argument).
#pragma once

#include <concepts>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

#include "refshape/shaper/contact_detector.h"

#include "refshape/shaper/reference_shaper.h"
#include "refshape/shaper/strategy_params.h"

namespace refshape::shaper {

class ReferenceStrategy {
 public:
  virtual ~ReferenceStrategy();

  // One control sample; returns sd [m] (a reference to the strategy's state, valid until the next
  // call).
  virtual const Vec3& Step(double t, const Vec3& sn, const Vec3& force) noexcept = 0;
  // A new trajectory: re-arm the detection, clear the reaction.
  virtual void Reset() noexcept = 0;
  virtual bool detected() const noexcept = 0;
  // tc [s]; NaN while not detected.
  virtual double t_detect() const noexcept = 0;
  // The strategy's name, its kind's kName ("shaper", "stop", ...): the scenario's strategy.type.
  virtual std::string_view name() const noexcept = 0;
  // The law's state (z, If, x: reference_shaper.h) for the record, valid until the next call of
  // Step(); null for a strategy that has no latch (every one but `shaper`).
  virtual const ShaperState* shaper_state() const noexcept { return nullptr; }

 protected:
  ReferenceStrategy() = default;
  ReferenceStrategy(const ReferenceStrategy&) = default;
  ReferenceStrategy& operator=(const ReferenceStrategy&) = default;
};

// A strategy's descriptor, declared after its class in its own header:
//   struct FooKind {
//     static constexpr std::string_view kName = "foo";  // strategy.type, and the block strategy.foo
//     using Params = FooParams;   // a struct with Serialize (its ranges), or NoParams (no block)
//     // Throws std::invalid_argument naming the field, without a prefix ("k[1] = -2 is ...").
//     static std::unique_ptr<ReferenceStrategy> Make(double fth, const Params& params);
//     // Optional: empty when the parameters suit the control period dt [s], else a sentence.
//     static std::string CheckControlPeriod(const Params& params, double dt);
//   };
// The simulator lists the kinds it offers in one table (sim/src/strategy_registry.cc).
template <class Kind>
concept ReferenceStrategyKind = requires(double fth, const typename Kind::Params& params) {
  { Kind::kName } -> std::convertible_to<std::string_view>;
  { Kind::Make(fth, params) } -> std::same_as<std::unique_ptr<ReferenceStrategy>>;
};

// The strategy of `Kind` with its parameters and the common detection threshold fth [N]. Throws
// std::invalid_argument: fth first, without a prefix ("fth = -1 is out of range: ..."); then the
// strategy's own parameters, prefixed with its name as in the scenario key path
// ("impedance.m[0] = 0 is out of range: must be a finite number > 0 (kg)").
template <ReferenceStrategyKind Kind>
std::unique_ptr<ReferenceStrategy> MakeReferenceStrategy(double fth, const typename Kind::Params& params) {
  if (std::string err = ValidateContactThreshold(fth); !err.empty()) throw std::invalid_argument(err);
  try {
    return Kind::Make(fth, params);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(Kind::kName) + "." + e.what());
  }
}

}  // namespace refshape::shaper
