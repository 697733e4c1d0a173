#include "refshape/shaper/reference_strategy.h"

#include <stdexcept>

#include "refshape/shaper/admittance_strategy.h"
#include "refshape/shaper/impedance_strategy.h"
#include "refshape/shaper/none_strategy.h"
#include "refshape/shaper/retract_strategy.h"
#include "refshape/shaper/shaper_strategy.h"
#include "refshape/shaper/stop_strategy.h"

namespace refshape::shaper {

ReferenceStrategy::~ReferenceStrategy() = default;

std::unique_ptr<ReferenceStrategy> MakeReferenceStrategy(const StrategyParams& params) {
  if (std::string err = ValidateStrategyParams(params); !err.empty())
    throw std::invalid_argument(err);
  switch (params.type) {
    case StrategyType::kShaper: {
      ShaperParams shaper = params.shaper;
      shaper.fth = params.fth;  // one threshold for every strategy
      return std::make_unique<ShaperStrategy>(shaper);
    }
    case StrategyType::kNone:
      return std::make_unique<NoneStrategy>(params.fth);
    case StrategyType::kStop:
      return std::make_unique<StopStrategy>(params.fth);
    case StrategyType::kAdmittance:
      return std::make_unique<AdmittanceStrategy>(params.fth, params.admittance);
    case StrategyType::kImpedance:
      return std::make_unique<ImpedanceStrategy>(params.fth, params.impedance);
    case StrategyType::kRetract:
      return std::make_unique<RetractStrategy>(params.fth, params.retract);
  }
  throw std::invalid_argument("type is out of range");  // unreachable: validated above
}

}  // namespace refshape::shaper
