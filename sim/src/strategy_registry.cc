#include "refshape/sim/strategy_registry.h"

#include <stdexcept>

#include "refshape/shaper/admittance_strategy.h"
#include "refshape/shaper/impedance_strategy.h"
#include "refshape/shaper/none_strategy.h"
#include "refshape/shaper/retract_strategy.h"
#include "refshape/shaper/shaper_strategy.h"
#include "refshape/shaper/stop_strategy.h"
#include "refshape/sim/tick_strategy.h"

namespace refshape::sim {
namespace {

// The strategies of the scenario, in the order messages list them: one line per strategy.
std::vector<StrategyKind> BuiltInStrategyKinds() {
  std::vector<StrategyKind> kinds;
  kinds.push_back(ReferenceLevelKind<shaper::ShaperKind>());
  kinds.push_back(ReferenceLevelKind<shaper::NoneKind>());
  kinds.push_back(ReferenceLevelKind<shaper::StopKind>());
  kinds.push_back(TickLevelKind<FloatKind>());
  kinds.push_back(TickLevelKind<ReflexKind>());
  kinds.push_back(ReferenceLevelKind<shaper::AdmittanceKind>());
  kinds.push_back(ReferenceLevelKind<shaper::ImpedanceKind>());
  kinds.push_back(ReferenceLevelKind<shaper::RetractKind>());
  return kinds;
}

bool IsKindName(std::string_view name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  return true;
}

}  // namespace

StrategyRegistry& StrategyRegistry::Global() {
  static StrategyRegistry* registry = [] {
    auto* r = new StrategyRegistry;  // never destroyed: kinds stay valid during static destruction
    for (StrategyKind& k : BuiltInStrategyKinds()) r->Register(std::move(k));
    return r;
  }();
  return *registry;
}

StrategyKindId StrategyRegistry::Register(StrategyKind kind) {
  if (!IsKindName(kind.name))
    throw std::invalid_argument("strategy kind '" + kind.name +
                                "': a name must be a non-empty word of a-z, 0-9 and '_'");
  if (Find(kind.name) != nullptr)
    throw std::invalid_argument("strategy kind '" + kind.name + "' is already registered");
  if (!kind.make) throw std::invalid_argument("strategy kind '" + kind.name + "' has no factory");
  const auto id = static_cast<StrategyKindId>(kinds_.size());
  kinds_.push_back(std::make_unique<StrategyKind>(std::move(kind)));
  names_.emplace_back(id, kinds_.back()->name);
  // The blocks: the reference-level kinds', then the others' (strategy_registry.h).
  block_order_.clear();
  for (int pass = 0; pass < 2; ++pass)
    for (std::size_t i = 0; i < kinds_.size(); ++i)
      if (kinds_[i]->reference_level == (pass == 0)) block_order_.push_back(static_cast<StrategyKindId>(i));
  return id;
}

const StrategyKind* StrategyRegistry::Find(std::string_view name) const noexcept {
  for (const auto& k : kinds_)
    if (k->name == name) return k.get();
  return nullptr;
}

}  // namespace refshape::sim
