#include "refshape/shaper/strategy_params.h"

#include <cmath>
#include <sstream>

#include "refshape/io/config_archive.h"
#include "refshape/io/number_text.h"

namespace refshape::shaper {
std::string ValidateAdmittanceParams(const AdmittanceParams& p) { return io::ValidateConfig(p); }

std::string ValidateImpedanceParams(const ImpedanceParams& p) { return io::ValidateConfig(p); }

std::string ValidateRetractParams(const RetractParams& p) { return io::ValidateConfig(p); }

std::string ValidateImpedanceSampling(const ImpedanceParams& p, double dt) {
  io::ValidateArchive period;
  period.Visit("dt", &dt, io::Range::Positive("s"));
  if (!period.ok()) return period.error();
  for (int i = 0; i < 3; ++i) {
    const double a = dt * dt * p.k[i] / p.m[i];  // (dt wn)^2
    const double b = dt * p.d[i] / p.m[i];
    if (!(a + 2.0 * b < 4.0)) {
      std::ostringstream os;  // the user's values in their shortest round-trip form (number_text.h)
      os << "impedance m[" << i << "] = " << io::NumberText(p.m[i]) << " kg, d[" << i << "] = "
         << io::NumberText(p.d[i]) << " N*s/m, k[" << i << "] = " << io::NumberText(p.k[i])
         << " N/m is unstable at dt = " << io::NumberText(dt) << " s: ";
      os.precision(4);
      os << "needs (dt wn)^2 + 2 dt d/m = " << a + 2.0 * b << " < 4 (raise m or lower k, d or dt)";
      return os.str();
    }
  }
  return {};
}

}  // namespace refshape::shaper
