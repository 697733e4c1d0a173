// The claims of a reproduction: every claim of the protocol (protocol.h) x
// every one of its readings, evaluated against a reproduce folder's stage outputs, written to
// OUT/claims.json; report.md and the README's reproduction summary are generated from them only.
//
// What is read (the layout of protocol.h's header comment):
//   OUT/<stage>/summary.csv        the nominal runs, a row per run (replicates: one per seed)
//   OUT/<stage>.band/summary.csv   the band runs, cases "<unknown>.low" / "<unknown>.high"
//   OUT/calibration.json           the calibration's result (reported, never a confirmation)
// Only runs whose status is "ok" and whose metric is a finite number enter a statistic: a failed or
// diverged run is counted (ClaimResult::excluded), never averaged. The mean and the 95 % interval
// over seeds are DescribeSample's (sweep/summary_stats.h): the numbers of summary_stats.csv.
//
// The rules, by role:
//   calibration, prediction  PASS iff |ours - paper| <= tolerance |paper| (ours the mean over seeds of
//                            the reading, |metric| for a `magnitude` reading)
//   trend (TrendTest)        d = mean(plateau) - mean(low end) over every ok run of those axis values;
//                            PASS iff direction d > 0, its Welch 95 % interval excludes 0, and
//                            |d| >= min_effect |mean(low end)|. No ranks: saturated ties cannot flip it.
//   trend (ParetoTest)       PASS iff the point's normalised distance to the grid's Pareto front
//                            (MarkParetoFront, report.h) is <= max_distance
//   behaviour (BoundTest)    PASS iff every run at the claim's point(s) (every seed, every value of
//                            an axis `where` leaves free) is ok and its reading meets the bound
//                            (at_least <= value <= at_most; null never does); ours is the worst value
//                            (the largest against at_most, else the smallest); a band case holds iff
//                            every run of it does
// Calibration claims are listed apart and never counted: the headline counts the primary readings
// of the predictions, trends and behaviour claims (HeadlineCount).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "refshape/experiments/reproduce/protocol.h"
#include "refshape/experiments/reproduce/report.h"

namespace refshape::experiments {

// One claim x one reading: the fields of claims.json (docs/protocol.md), then the extras.
struct ClaimResult {
  std::string id, figure, claim, quantity, reading;
  bool primary = false;
  ClaimRole role = ClaimRole::kPrediction;
  // value claims: the paper's number, our mean over seeds and its 95 % interval [SI];
  // trends: ours is the difference plateau - low end and ours_low/high its Welch interval;
  // pareto: ours is the normalised distance to the front.
  std::optional<double> paper, ours, ours_low, ours_high;
  // min / max over the nominal value and every band case at the claim's point (null: no band).
  std::optional<double> band_low, band_high;
  std::optional<double> signed_error;  // (ours - paper) / paper
  std::optional<double> tolerance;     // two-sided, relative; null for trends
  std::string rule;                    // the rule in words, with what made it PASS or FAIL
  bool pass = false;
  // ---- extras
  std::string unit;          // the reading's SI unit (schema.h); "1" for a distance in normalised units
  bool magnitude = false;    // |metric| compared
  int n = 0;                 // ok runs with a value that entered `ours`
  int excluded = 0;          // runs at the claim's point(s) that are not ok (failed, diverged, pending)
  std::vector<std::string> band_unknowns;  // the unknowns whose band cases entered band_low/high
  // The rule holds at both ends of every unknown (each band case judged alone); null without a band.
  std::optional<bool> holds_across_band;
  // Each band case's own value (one seed) and whether the rule holds in it, in the band's order:
  // what band_low/high are made of, and a categorical unknown's value beside the nominal's (e.g. the
  // claim on the other physics engine, case engine.mujoco). Empty without a band.
  struct BandCaseValue {
    std::string name;              // "sensor_delay.low", "engine.mujoco"
    std::optional<double> value;   // null: no ok run with a value
    bool holds = false;
  };
  std::vector<BandCaseValue> band_cases;
  // trends only: the two means the difference is made of
  std::optional<double> low_end_mean, plateau_mean;
  // behaviour only: the reading's bound (ours is the worst run's value; no interval)
  std::optional<double> at_most, at_least;
};

// Evaluates every claim of `protocol` x every reading, in the protocol's order (claims, then their
// readings). Throws io::InputError if a stage's summary.csv cannot be read or lacks a column the
// claim needs (an axis of `where`, a metric), naming the file.
std::vector<ClaimResult> EvaluateClaims(const Protocol& protocol, const ReportInputs& in);

// "N of M predictions, trends and behaviour claims PASS (primary readings)": the confirmations
// counted; calibration claims and secondary readings are not.
struct Headline {
  int pass = 0, counted = 0;
  std::string Text() const;
};
Headline HeadlineCount(const std::vector<ClaimResult>& claims);

// The text of claims.json: {"scope", "headline": {"pass", "counted", "text"}, "calibration":
// (calibration.json's content or null), "claims": [...]}; each claim's fields as ClaimResult names
// them, `role` as ClaimRoleName, `result` "PASS" | "FAIL", numbers as their shortest round-trip
// text, null where absent.
std::string ClaimsJson(const std::vector<ClaimResult>& claims, const ReportInputs& in);
// Writes in.out/claims.json (noted through in.note first; atomically).
void WriteClaimsJson(const std::vector<ClaimResult>& claims, const ReportInputs& in);

// report.md from these claims: WriteReportMarkdown (report.h).

// The README's reproduction summary (the block between kReadmeSummaryBegin and kReadmeSummaryEnd),
// generated from a claims.json (ClaimsJson's format) alone. Throws io::InputError naming the file if
// it cannot be read or is not a claims.json.
std::string ReproductionSummaryMarkdown(const std::filesystem::path& claims_json);
inline constexpr const char* kReadmeSummaryBegin = "<!-- reproduce-summary:begin -->";
inline constexpr const char* kReadmeSummaryEnd = "<!-- reproduce-summary:end -->";
// `readme` with its block between the markers replaced by `summary` (markers kept, each on its own
// line). Throws io::InputError naming `readme_name` if the markers are missing or out of order.
std::string ReplaceReadmeSummary(const std::string& readme, const std::string& summary,
                                 const std::string& readme_name);

}  // namespace refshape::experiments
