// The reaction strategies a scenario can name (`strategy.type`): one descriptor per strategy, listed
// in one table (sim/src/strategy_registry.cc), plus any registered at run time.
//
// A descriptor (StrategyKind) is the strategy's name, its parameters (a struct with Serialize: the
// block strategy.<name>, or none), its factory (the tick loop's strategy stage, tick_strategy.h)
// and, optionally, a check of its parameters against the control period. Nothing else in the
// simulator or the tools switches on the strategy: the scenario reader takes the names from here
// (an unknown one is refused listing these), the scenario holds every kind's parameters behind an
// ErasedConfig (strategy_config.h), the simulation asks the chosen kind for its stage.
//
// Adding a strategy:
//   reference level (sd from (t, sn, F), the shaper library): its .h/.cc in shaper/ with the class
//     and its descriptor (shaper/reference_strategy.h "ReferenceStrategyKind"), and one line
//     ReferenceLevelKind<shaper::FooKind>() in the table;
//   torque level or any other TickStrategy: its .h/.cc with the class and a descriptor
//     {kName, Params, Make(const StrategySetup&, const Params&)}, and one line TickLevelKind<FooKind>();
//   at run time (e.g. a strategy written in another language): StrategyRegistry::Global().Register
//     with a StrategyKind whose `make` is any function object.
//
// The blocks of the resolved text: first the reference-level kinds' (in table order), then the
// others' (in table order, then in registration order); the names in messages: in table order.
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "refshape/io/range.h"
#include "refshape/shaper/reference_strategy.h"
#include "refshape/shaper/strategy_params.h"
#include "refshape/sim/erased_config.h"
#include "refshape/sim/tick_strategy.h"

namespace refshape::sim {

// The index of a kind in the registry (its position in the names), as the scenario holds it.
enum class StrategyKindId : int {};

struct StrategyKind {
  std::string name;            // strategy.type; also the block's key strategy.<name>
  bool reference_level = false;  // sd from the shaper library (sim: position mode, IK(sd))
  // The default parameters, visited as the block strategy.<name>; nullopt: the kind has none.
  std::optional<ErasedConfig> params;
  // The tick loop's stage for these parameters (a copy of `params`, or null when it has none).
  // Throws std::invalid_argument naming the field ("impedance.m[0] = 0 is out of range: ...").
  std::function<std::unique_ptr<TickStrategy>(const StrategySetup& setup, const ErasedConfig* params)> make;
  // Reference-level kinds only (else empty): the law itself, sd from (t, sn, F) with the detection
  // threshold fth [N], to be stepped outside the tick loop (the Python module's Law). Throws as `make`.
  std::function<std::unique_ptr<shaper::ReferenceStrategy>(double fth, const ErasedConfig* params)> make_law;
  // Optional: empty when the parameters suit the control period dt [s], else a sentence (the
  // scenario reader reports it at strategy.<name>).
  std::function<std::string(const ErasedConfig& params, double dt)> check_control_period;
};

class StrategyRegistry {
 public:
  // The built-in kinds of the table, then every kind registered since.
  static StrategyRegistry& Global();

  // Adds a kind. Throws std::invalid_argument for a name that is empty, not made of [a-z0-9_], or
  // already registered, and for a kind without a factory. Register before any scenario is read
  // (not safe while another thread reads the registry).
  StrategyKindId Register(StrategyKind kind);

  const StrategyKind* Find(std::string_view name) const noexcept;
  const StrategyKind& kind(StrategyKindId id) const { return *kinds_.at(static_cast<std::size_t>(id)); }
  std::size_t size() const noexcept { return kinds_.size(); }
  // The names with their ids, in table order: what the scenario reader accepts.
  io::ChoiceNames<StrategyKindId> names() const noexcept { return names_; }
  // The blocks' order (the header comment).
  const std::vector<StrategyKindId>& block_order() const noexcept { return block_order_; }

 private:
  std::deque<std::unique_ptr<StrategyKind>> kinds_;  // stable addresses: names_ views their names
  std::vector<std::pair<StrategyKindId, std::string_view>> names_;
  std::vector<StrategyKindId> block_order_;
};

namespace strategy_kind_detail {

template <class Params>
constexpr bool kHasParams = !std::is_same_v<Params, shaper::NoParams>;

template <class Params>
const Params& ParamsOrDefault(const ErasedConfig* params) {
  static const Params kDefault{};
  const Params* p = params ? params->get<Params>() : nullptr;
  return p ? *p : kDefault;
}

template <class Kind>
void AddControlPeriodCheck(StrategyKind* out) {
  if constexpr (requires(const typename Kind::Params& p, double dt) {
                  { Kind::CheckControlPeriod(p, dt) } -> std::convertible_to<std::string>;
                }) {
    out->check_control_period = [](const ErasedConfig& params, double dt) {
      return Kind::CheckControlPeriod(ParamsOrDefault<typename Kind::Params>(&params), dt);
    };
  }
}

// A reference-level strategy with the shaper-library strategy it adapts (owned).
class OwningReferenceLevelStrategy final : public TickStrategy {
 public:
  explicit OwningReferenceLevelStrategy(std::unique_ptr<shaper::ReferenceStrategy> strategy)
      : strategy_(std::move(strategy)), stage_(*strategy_) {}
  void Step(const StrategyInput& in, StrategyCommand* out) noexcept override { stage_.Step(in, out); }

 private:
  std::unique_ptr<shaper::ReferenceStrategy> strategy_;
  ReferenceLevelStrategy stage_;
};

}  // namespace strategy_kind_detail

// The descriptor of a reference-level strategy of the shaper library.
template <shaper::ReferenceStrategyKind Kind>
StrategyKind ReferenceLevelKind() {
  using Params = typename Kind::Params;
  StrategyKind k;
  k.name = std::string(Kind::kName);
  k.reference_level = true;
  if constexpr (strategy_kind_detail::kHasParams<Params>) k.params.emplace(Params{});
  k.make = [](const StrategySetup& setup, const ErasedConfig* params) -> std::unique_ptr<TickStrategy> {
    return std::make_unique<strategy_kind_detail::OwningReferenceLevelStrategy>(
        shaper::MakeReferenceStrategy<Kind>(setup.fth, strategy_kind_detail::ParamsOrDefault<Params>(params)));
  };
  k.make_law = [](double fth, const ErasedConfig* params) -> std::unique_ptr<shaper::ReferenceStrategy> {
    return shaper::MakeReferenceStrategy<Kind>(fth, strategy_kind_detail::ParamsOrDefault<Params>(params));
  };
  strategy_kind_detail::AddControlPeriodCheck<Kind>(&k);
  return k;
}

// The descriptor of any other strategy: Kind has kName, Params (or shaper::NoParams) and
// static std::unique_ptr<TickStrategy> Make(const StrategySetup&, const Params&).
template <class Kind>
StrategyKind TickLevelKind() {
  using Params = typename Kind::Params;
  StrategyKind k;
  k.name = std::string(Kind::kName);
  if constexpr (strategy_kind_detail::kHasParams<Params>) k.params.emplace(Params{});
  k.make = [](const StrategySetup& setup, const ErasedConfig* params) -> std::unique_ptr<TickStrategy> {
    return Kind::Make(setup, strategy_kind_detail::ParamsOrDefault<Params>(params));
  };
  strategy_kind_detail::AddControlPeriodCheck<Kind>(&k);
  return k;
}

}  // namespace refshape::sim
