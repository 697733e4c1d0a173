// The paper-reproduction report (`refshape reproduce`): what the claims (claims.h), the figure data
// (figure_data.h) and report.md share: the inputs of the report and the Pareto front.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "refshape/experiments/reproduce/protocol.h"

namespace refshape::experiments {

// Shared by the report's parts (claims.cc, figure_data.cc, report.cc).
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A number for report.md: printf's `fmt`, "n/a" when it is not finite.
std::string ReportNumber(double v, const char* fmt = "%.4g");
inline const std::string kVelocityKey = "trajectory.contact_velocity";  // the speed axis of every stage

// Spearman's rank correlation of two equally long series (ties get their mean rank); NaN pairs are
// dropped; NaN if fewer than 3 pairs remain.
double Spearman(const std::vector<double>& a, const std::vector<double>& b);

struct ParetoPoint {
  double k = 0, ko = 0, force = 0, displacement = 0;
  bool on_front = false;
};
// Marks the non-dominated points (both objectives minimised) and returns the index of the knee: the
// front point farthest from the line through the front's two extremes, both objectives normalised to
// [0, 1] over the front. -1 if there is no front.
int MarkParetoFront(std::vector<ParetoPoint>& points);

struct ReportInputs {
  std::filesystem::path out;  // the reproduce folder (its layout: protocol.h)
  ProtocolScope scope = ProtocolScope::kDefault;  // which band unknowns were run (claims.h)
  std::string tool_version;
  double wall_time = 0.0;
  std::vector<std::pair<std::string, double>> stage_times;  // name, seconds
  // Called with each file name before it is written into `out` (the reproduce folder's record of
  // what it wrote: reproduce.h); may be empty.
  std::function<void(const std::string&)> note;
};

struct ClaimResult;  // claims.h

// report.md: the claims' tables (predictions, trends and calibration targets apart; every reading on
// its own row, the primary marked), the calibration (calibration.json), the plant, the Fig. 6
// displacement readings, ISO/TS 15066 and the strategy comparison. Every claim number comes from
// `claims` (claims.h: EvaluateClaims); the figure data is figure_data.h's.
void WriteReportMarkdown(const ReportInputs& in, const Protocol& protocol, const std::vector<ClaimResult>& claims);

}  // namespace refshape::experiments
