// The reaction strategy of a scenario (`strategy:`): the chosen kind, parsed once when the scenario is
// read, and the parameters of every kind (strategy_registry.h: one descriptor per strategy). The
// reference-level kinds are the shaper library's (its strategy headers), float and reflex act at
// the torque level (tick_strategy.h). Every strategy uses the same contact gate |F_i| >=
// strategy.shaper.fth (eq. 2): one threshold for a fair comparison (docs/law.md).
//
// Every kind's block is read, range-checked and written back (the resolved text lists them all),
// whichever kind is chosen, so that a sweep may vary the parameters of several kinds across its
// cases; only the chosen kind's parameters make the run.
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "refshape/io/range.h"
#include "refshape/shaper/reference_shaper.h"
#include "refshape/shaper/shaper_strategy.h"
#include "refshape/sim/erased_config.h"
#include "refshape/sim/strategy_registry.h"
#include "refshape/sim/tick_strategy.h"

namespace refshape::sim {

struct StrategyConfig {
  StrategyKindId type = DefaultType();  // the chosen kind (strategy.type); default shaper
  // The parameters of each kind, by id (empty: the kind has none); see Sync().
  std::vector<std::optional<ErasedConfig>> params = DefaultParams();

  template <class Archive>
  void Serialize(Archive* a) {
    Sync();
    const StrategyRegistry& registry = StrategyRegistry::Global();
    a->Visit("type", &type, registry.names());
    for (StrategyKindId id : registry.block_order())
      if (auto& p = params[static_cast<std::size_t>(id)]) a->Visit(registry.kind(id).name.c_str(), &*p);
  }

  const StrategyKind& kind() const { return StrategyRegistry::Global().kind(type); }
  std::string_view name() const { return kind().name; }
  // The chosen kind by name; throws std::invalid_argument listing the registered names.
  void SetType(std::string_view name) {
    const StrategyRegistry& registry = StrategyRegistry::Global();
    const auto id = io::ParseChoice(registry.names(), name);
    if (!id)
      throw std::invalid_argument("strategy.type = " + std::string(name) + " is not a known strategy: must be " +
                                  io::ChoiceList(registry.names()));
    type = *id;
  }

  // The parameters of the kind `name` as a P; throws std::invalid_argument if it holds no P.
  template <class P>
  P& Params(std::string_view name) {
    Sync();
    return *Checked<P>(params[Index(name)].has_value() ? params[Index(name)]->get<P>() : nullptr, name);
  }
  template <class P>
  const P& Params(std::string_view name) const {
    const std::size_t i = Index(name);
    const ErasedConfig* held = i < params.size() && params[i] ? &*params[i] : nullptr;
    if (!held && StrategyRegistry::Global().kind(static_cast<StrategyKindId>(i)).params)
      held = &*StrategyRegistry::Global().kind(static_cast<StrategyKindId>(i)).params;
    return *Checked<const P>(held ? held->get<P>() : nullptr, name);
  }
  // The shaper's block: the law's parameters, whose fth is the common detection threshold and
  // whose delta the latch metrics use, whichever strategy runs.
  shaper::ShaperParams& shaper() { return Params<shaper::ShaperParams>(shaper::ShaperKind::kName); }
  const shaper::ShaperParams& shaper() const { return Params<shaper::ShaperParams>(shaper::ShaperKind::kName); }

  // The tick loop's stage of the chosen kind with its parameters (throws std::invalid_argument).
  std::unique_ptr<TickStrategy> MakeStage(const StrategySetup& setup) const {
    const std::size_t i = static_cast<std::size_t>(type);
    const ErasedConfig* held = i < params.size() && params[i] ? &*params[i] : nullptr;
    return kind().make(setup, held);
  }
  // The chosen kind's law alone (its make_law), gated at the shaper block's fth; null for a kind that
  // is not reference-level (throws std::invalid_argument for bad parameters, as MakeStage).
  std::unique_ptr<shaper::ReferenceStrategy> MakeLaw() const {
    if (!kind().make_law) return nullptr;
    const std::size_t i = static_cast<std::size_t>(type);
    const ErasedConfig* held = i < params.size() && params[i] ? &*params[i] : nullptr;
    return kind().make_law(shaper().fth, held);
  }
  // Empty, or the chosen kind's complaint about the control period dt [s].
  std::string CheckControlPeriod(double dt) const {
    const StrategyKind& k = kind();
    if (!k.check_control_period) return {};
    const std::size_t i = static_cast<std::size_t>(type);
    if (i < params.size() && params[i]) return k.check_control_period(*params[i], dt);
    return k.params ? k.check_control_period(*k.params, dt) : std::string();
  }

  // Adds the default parameters of kinds registered after this config was made.
  void Sync() {
    const StrategyRegistry& registry = StrategyRegistry::Global();
    for (std::size_t i = params.size(); i < registry.size(); ++i)
      params.push_back(registry.kind(static_cast<StrategyKindId>(i)).params);
  }

 private:
  static StrategyKindId DefaultType() {
    return *io::ParseChoice(StrategyRegistry::Global().names(), shaper::ShaperKind::kName);
  }
  static std::vector<std::optional<ErasedConfig>> DefaultParams() {
    std::vector<std::optional<ErasedConfig>> out;
    const StrategyRegistry& registry = StrategyRegistry::Global();
    for (std::size_t i = 0; i < registry.size(); ++i) out.push_back(registry.kind(static_cast<StrategyKindId>(i)).params);
    return out;
  }
  static std::size_t Index(std::string_view name) {
    const auto id = io::ParseChoice(StrategyRegistry::Global().names(), name);
    if (!id) throw std::invalid_argument("strategy kind '" + std::string(name) + "' is not registered");
    return static_cast<std::size_t>(*id);
  }
  template <class P>
  static P* Checked(P* p, std::string_view name) {
    if (!p) throw std::invalid_argument("strategy kind '" + std::string(name) + "' holds no parameters of this type");
    return p;
  }
};

}  // namespace refshape::sim
