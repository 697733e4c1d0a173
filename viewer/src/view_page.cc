#include "refshape/viewer/view_page.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "refshape/experiments/analysis/run_set.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/csv.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/render/camera.h"
#include "refshape/render/renderer.h"
#include "refshape/render/scene_geometry.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/reader.h"
#include "refshape/run_folder/schema.h"
#include "view_assets.h"

namespace refshape::viewer {
namespace fs = std::filesystem;
using io::InputError;

namespace {

// matplotlib's default cycle (C0..C9), as `refshape plot` colours its runs.
constexpr std::array<const char*, kMaxRuns> kPlotColours = {
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
    "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};

// The presets are framed for this aspect (width / height); the page moves the eye back by 1/aspect
// for a narrower viewport, which is what Framing's narrower half-angle gives (camera.cc).
constexpr double kPresetAspect = 16.0 / 9.0;

std::string ViewerNum(double v) {
  return std::isfinite(v) ? experiments::ShortestNumberText(v) : std::string("null");
}

std::string ViewerVec(const Eigen::Vector3d& v) {
  std::string s = "[";  // in steps, as B64Of below
  for (int k = 0; k < 3; ++k) {
    s += ViewerNum(v[k]);
    s += k < 2 ? ", " : "]";
  }
  return s;
}

// A JSON string that may sit inside a <script> element: '<' is written as \u003c.
std::string ViewerStr(const std::string& s) {
  const std::string j = run_folder::JsonString(s);
  std::string out;
  out.reserve(j.size());
  for (const char c : j) {
    if (c == '<') out += "\\u003c";
    else out += c;
  }
  return out;
}

// In steps, not one "+" chain: GCC 12 warns falsely (-Wrestrict) on such chains.
template <typename T>
std::string B64Of(const std::vector<T>& v) {
  std::string s = "\"";
  s += Base64(v.data(), v.size() * sizeof(T));
  s += '"';
  return s;
}

std::string ReadWhole(const fs::path& file) {
  std::optional<std::string> text = io::ReadFileIfReadable(file);
  if (!text) throw std::runtime_error(file.string() + ": cannot be read");
  return std::move(*text);
}

// Debian's libjs-three: the library and its orbit controls, as classic scripts.
struct ThreeJs {
  std::string three, orbit, revision;
};

ThreeJs LoadThreeJs(const fs::path& dir) {
  ThreeJs t;
  const fs::path three = dir / "three.min.js", orbit = dir / "examples/js/controls/OrbitControls.js";
  for (const fs::path& f : {three, orbit}) {
    std::error_code ec;
    if (!fs::is_regular_file(f, ec))
      throw std::runtime_error("refshape view needs three.js (Debian's libjs-three): " + f.string() +
                               " does not exist; install it with `apt-get install libjs-three` "
                               "(scripts/setup.sh does), or set REFSHAPE_THREE_DIR to its folder");
  }
  t.three = ReadWhole(three);
  t.orbit = ReadWhole(orbit);
  for (const auto& [file, text] : {std::pair{three, &t.three}, std::pair{orbit, &t.orbit}}) {
    std::string lower = *text;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("</script") != std::string::npos || lower.find("<!--") != std::string::npos)
      throw std::runtime_error(file.string() + ": holds '</script' or '<!--', which cannot be embedded "
                               "in a page; use Debian's libjs-three (three.js r111)");
  }
  const std::size_t r = t.three.find("REVISION=\"");
  if (r != std::string::npos) t.revision = t.three.substr(r + 10, t.three.find('"', r + 10) - r - 10);
  if (t.three.find("WebGLRenderer") == std::string::npos || t.orbit.find("OrbitControls") == std::string::npos)
    throw std::runtime_error(three.string() + " or " + orbit.string() +
                             " is not three.js with its OrbitControls; use Debian's libjs-three");
  return t;
}

// The columns of timeseries.csv the page shows besides the reader's overlay signals (optional:
// a folder of an older refshape may lack some).
struct ExtraSeries {
  std::vector<Eigen::Vector3d> ft_W;
  std::vector<double> penetration;
  std::vector<bool> contact;
};

ExtraSeries LoadExtraSeries(const fs::path& dir, std::size_t rows) {
  ExtraSeries x;
  const fs::path ts = dir / "timeseries.csv";
  std::error_code ec;
  if (rows == 0 || !fs::exists(ts, ec)) return x;
  std::set<std::string> have;
  for (const run_folder::Column& c : run_folder::LoadColumns(dir)) have.insert(c.name);
  std::vector<std::string> want;
  for (const char* c : {"ft_x", "ft_y", "ft_z", "penetration", "contact"})
    if (have.count(c)) want.push_back(c);
  if (want.empty()) return x;
  const io::CsvTable tab = io::ReadCsvColumns(ts, want);
  if (tab.rows() != rows)
    throw InputError({ts.string(), 0}, "has " + std::to_string(tab.rows()) + " rows where the first "
                                       "reading had " + std::to_string(rows) +
                                       "; allowed: a run folder that is not being written");
  auto col = [&](const std::string& name) -> const std::vector<double>* {
    for (std::size_t i = 0; i < want.size(); ++i)
      if (want[i] == name) return &tab.data[i];
    return nullptr;
  };
  if (col("ft_x") && col("ft_y") && col("ft_z")) {
    x.ft_W.resize(rows);
    for (std::size_t r = 0; r < rows; ++r) x.ft_W[r] = {(*col("ft_x"))[r], (*col("ft_y"))[r], (*col("ft_z"))[r]};
  }
  if (const auto* p = col("penetration")) x.penetration = *p;
  if (const auto* c = col("contact")) {
    x.contact.resize(rows);
    for (std::size_t r = 0; r < rows; ++r) x.contact[r] = (*c)[r] != 0.0;
  }
  return x;
}

double MetricValue(const experiments::FlatMetrics& m, const std::string& name) {
  for (const auto& [k, v] : m.values)
    if (k == name) return v.empty() ? std::numeric_limits<double>::quiet_NaN() : std::strtod(v.c_str(), nullptr);
  return std::numeric_limits<double>::quiet_NaN();
}

std::string CameraJson(const render::Camera& c) {
  return "{\"eye\": " + ViewerVec(c.eye) + ", \"target\": " + ViewerVec(c.target) + ", \"up\": " +
         ViewerVec(c.up) + ", \"fov_deg\": " + ViewerNum(c.fov_y * 180.0 / 3.14159265358979323846) +
         ", \"near\": " + ViewerNum(c.near) + ", \"far\": " + ViewerNum(c.far) + "}";
}

std::string RgbJson(const render::Rgb& c) {
  std::string s = "[";
  for (int k = 0; k < 3; ++k) {
    s += std::to_string(c[static_cast<std::size_t>(k)]);
    s += k < 2 ? ", " : "]";
  }
  return s;
}

void CheckViewOptions(const ViewOptions& o) {
  if (o.run_dirs.empty())
    throw InputError({}, "RUN_DIR", "", "is missing", "1 to " + std::to_string(kMaxRuns) + " run folders");
  if (o.run_dirs.size() > kMaxRuns)
    throw InputError({}, "RUN_DIR", std::to_string(o.run_dirs.size()) + " folders", "are too many",
                     "1 to " + std::to_string(kMaxRuns) + " run folders (one plot colour each)");
  if (o.out.empty()) throw InputError({}, "--out", "", "is missing", "FILE.html");
  const std::string ext = o.out.extension().string();
  if (ext != ".html" && ext != ".htm")
    throw InputError({}, "--out", o.out.string(), "is not an HTML file name", "FILE.html (or .htm)");
  if (o.layout != "side" && o.layout != "overlay")
    throw InputError({}, "--layout", o.layout, "is not a layout", "side (a viewport per run) or overlay");
  if (o.camera != "contact" && o.camera != "side" && o.camera != "top" && o.camera != "closeup")
    throw InputError({}, "--camera", o.camera, "is not a camera of the page", "contact, side, top or closeup");
  if (o.force_scale && !(*o.force_scale > 0.0 && *o.force_scale <= 10.0))
    throw InputError({}, "--force-scale", io::ShortNumberText(*o.force_scale), "is out of range", "(0, 10] m/N");
}

// One run as the page holds it.
struct PageRun {
  experiments::AnalysedRun analysed;
  run_folder::RecordedRun recorded;
  ExtraSeries extra;
  std::vector<std::size_t> pose_keep, row_keep;
  std::vector<std::pair<double, double>> windows;
  int body_offset = 0;
  double peak_force = 0.0;
  std::size_t peak_row = 0;
};

std::string PosesJson(const PageRun& r) {
  const run_folder::PoseTrack& p = r.recorded.poses;
  std::vector<double> t;
  std::vector<float> x;
  t.reserve(r.pose_keep.size());
  x.reserve(r.pose_keep.size() * static_cast<std::size_t>(p.n_bodies) * 7);
  for (const std::size_t f : r.pose_keep) {
    t.push_back(p.t[f]);
    const double* v = &p.values[f * static_cast<std::size_t>(p.n_bodies) * 7];
    for (int k = 0; k < p.n_bodies * 7; ++k) x.push_back(static_cast<float>(v[k]));
  }
  return "{\"frames\": " + std::to_string(t.size()) + ", \"t\": " + B64Of(t) + ", \"x\": " + B64Of(x) + "}";
}

std::string SeriesJson(const PageRun& r) {
  const run_folder::OverlaySeries& s = r.recorded.series;
  std::vector<double> t;
  std::vector<float> sn, sd, f, ft, pen;
  std::vector<std::uint8_t> latched, contact;
  auto push3 = [](std::vector<float>* v, const Eigen::Vector3d& p) {
    for (int k = 0; k < 3; ++k) v->push_back(static_cast<float>(p[k]));
  };
  for (const std::size_t i : r.row_keep) {
    t.push_back(s.t[i]);
    push3(&sn, s.sn_W[i]);
    push3(&sd, s.sd_W[i]);
    push3(&f, s.F_W[i]);
    latched.push_back(s.latched[i] ? 1 : 0);
    if (!r.extra.ft_W.empty()) push3(&ft, r.extra.ft_W[i]);
    if (!r.extra.penetration.empty()) pen.push_back(static_cast<float>(r.extra.penetration[i]));
    if (!r.extra.contact.empty()) contact.push_back(r.extra.contact[i] ? 1 : 0);
  }
  auto opt = [&](const auto& v, bool present) { return present ? B64Of(v) : std::string("null"); };
  return "{\"rows\": " + std::to_string(t.size()) + ", \"t\": " + B64Of(t) + ", \"sn\": " + B64Of(sn) +
         ", \"sd\": " + B64Of(sd) + ", \"f\": " + B64Of(f) + ", \"latched\": " + B64Of(latched) +
         ", \"ft\": " + opt(ft, !r.extra.ft_W.empty()) +
         ", \"penetration\": " + opt(pen, !r.extra.penetration.empty()) +
         ", \"contact\": " + opt(contact, !r.extra.contact.empty()) + "}";
}

std::string WindowsJson(const std::vector<std::pair<double, double>>& w) {
  std::string s = "[";
  for (std::size_t i = 0; i < w.size(); ++i)
    s += std::string(i ? ", " : "") + "[" + ViewerNum(w[i].first) + ", " + ViewerNum(w[i].second) + "]";
  return s + "]";
}

}  // namespace

std::string Base64(const void* data, std::size_t bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes; i += 3) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (std::uint32_t{p[i + 1]} << 8) | p[i + 2];
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < bytes) {
    std::uint32_t v = std::uint32_t{p[i]} << 16;
    if (i + 1 < bytes) v |= std::uint32_t{p[i + 1]} << 8;
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::vector<std::size_t> DecimateSamples(const std::vector<double>& t, const std::vector<double>& weight,
                                         const std::vector<std::pair<double, double>>& windows,
                                         std::size_t budget) {
  const std::size_t n = t.size();
  std::vector<std::size_t> keep;
  budget = std::max<std::size_t>(budget, 8);
  if (n <= budget) {
    keep.reserve(n);
    for (std::size_t i = 0; i < n; ++i) keep.push_back(i);
    return keep;
  }
  auto in_window = [&](double time) {
    for (const auto& [a, b] : windows)
      if (time >= a && time <= b) return true;
    return false;
  };
  std::vector<std::size_t> inside, outside;
  for (std::size_t i = 0; i < n; ++i) (in_window(t[i]) ? inside : outside).push_back(i);
  // Keeps one sample per bucket of `k` consecutive entries of `from` (the largest weight).
  auto buckets = [&](const std::vector<std::size_t>& from, std::size_t slots) {
    if (slots == 0 || from.empty()) return;
    const std::size_t k = (from.size() + slots - 1) / slots;
    for (std::size_t b = 0; b < from.size(); b += k) {
      std::size_t best = from[b];
      if (!weight.empty())
        for (std::size_t j = b; j < std::min(from.size(), b + k); ++j)
          if (weight[from[j]] > weight[best]) best = from[j];
      keep.push_back(best);
    }
  };
  const std::size_t half = (budget - 2) / 2;
  std::size_t inside_slots = std::min(inside.size(), half);
  buckets(inside, inside_slots);
  const std::size_t used = keep.size();
  buckets(outside, budget - 2 - used);
  keep.push_back(0);
  keep.push_back(n - 1);
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  return keep;
}

std::vector<std::pair<double, double>> ContactWindows(const std::vector<double>& t,
                                                      const std::vector<bool>& contact,
                                                      const std::vector<bool>& latched) {
  std::vector<std::pair<double, double>> w;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const bool touch = i < contact.size() && contact[i];
    const bool latch_change = i > 0 && i < latched.size() && latched[i] != latched[i - 1];
    if (!touch && !latch_change) continue;
    const double a = t[i] - kWindowBefore, b = t[i] + kWindowAfter;
    if (!w.empty() && a <= w.back().second) w.back().second = std::max(w.back().second, b);
    else w.push_back({a, b});
  }
  return w;
}

double AutomaticForceScale(double peak_force) {
  if (!(peak_force > 0.0) || !std::isfinite(peak_force)) return 0.02;
  const double target = 0.12 / peak_force;  // [m/N]
  double best = 0.0;
  for (int e = -9; e <= 1; ++e)
    for (const double m : {1.0, 2.0, 5.0}) {
      const double s = m * std::pow(10.0, e);
      if (s <= target * (1.0 + 1e-12)) best = std::max(best, s);
    }
  return best > 0.0 ? best : 1e-9;
}

std::string PageOwnership(const fs::path& file) {
  const std::string head = io::ReadFileHead(file, 4096);
  if (head.find(kPageSignature) == std::string::npos)
    return "is not a page refshape view wrote (no '" + std::string(kPageSignature) + "' in its head)";
  return {};
}

io::OutputRequest PageOutput(std::vector<fs::path> inputs) {
  return {.type = io::OutputType::kFile,
          .proof = PageOwnership,
          .inputs = std::move(inputs),
          .allowed = "a new .html file, or a page refshape view wrote"};
}

ViewSummary WriteViewPage(const ViewOptions& o) {
  CheckViewOptions(o);
  std::vector<fs::path> inputs(o.run_dirs.begin(), o.run_dirs.end());
  const io::OutputTarget target = io::CheckOutput(o.out, PageOutput(inputs));
  const ThreeJs three = LoadThreeJs(o.three_dir);

  ViewSummary summary;
  std::vector<experiments::AnalysedRun> analysed = experiments::LoadRuns(o.run_dirs, &summary.labelled_by);
  std::vector<PageRun> runs(analysed.size());
  run_folder::Scene combined;
  double peak_all = 0.0;
  std::size_t peak_run = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    io::ThrowIfStopRequested();
    PageRun& r = runs[i];
    r.analysed = std::move(analysed[i]);
    // Verified against its manifest; a poses.bin without frames (record.level: metrics,
    // record.pose_rate: 0) is refused by the reader.
    r.recorded = run_folder::LoadRecordedRun(r.analysed.dir);
    const run_folder::OverlaySeries& s = r.recorded.series;
    r.extra = LoadExtraSeries(r.analysed.dir, s.t.size());
    std::vector<double> force(s.t.size());
    for (std::size_t k = 0; k < s.t.size(); ++k) {
      force[k] = s.F_W[k].norm();
      if (force[k] > r.peak_force) {
        r.peak_force = force[k];
        r.peak_row = k;
      }
    }
    r.windows = ContactWindows(s.t, r.extra.contact, s.latched);
    r.row_keep = DecimateSamples(s.t, force, r.windows, kMaxSeriesRows);
    r.pose_keep = DecimateSamples(r.recorded.poses.t, {}, r.windows, kMaxPoseFrames);
    r.body_offset = static_cast<int>(combined.bodies.size());
    for (const run_folder::Body& b : r.recorded.scene.bodies) combined.bodies.push_back(b);
    if (r.peak_force > peak_all && r.recorded.scene.sensor_body >= 0) {
      peak_all = r.peak_force;
      peak_run = i;
    }
  }

  // The meshes as the renderer draws them, shared by every run that draws the same file.
  render::RenderStyle style;
  const render::PreparedScene prepared = render::PrepareScene(combined, style);
  summary.triangles = prepared.triangles;

  // The renderer's presets, framed on every run; the contact camera on the largest measured force.
  Eigen::AlignedBox3d scene_box, focus_box;
  scene_box.setEmpty();
  focus_box.setEmpty();
  for (const PageRun& r : runs) {
    Eigen::AlignedBox3d s, f;
    render::FramingBoxes(r.recorded, r.recorded.poses.t.front(), r.recorded.poses.t.back(), &s, &f);
    scene_box.extend(s);
    focus_box.extend(f);
  }
  summary.force_scale_automatic = !o.force_scale;
  summary.force_scale = o.force_scale ? *o.force_scale : AutomaticForceScale(peak_all);
  std::string cameras = "{";
  for (const char* name : {"side", "top", "closeup"})
    cameras += "\"" + std::string(name) + "\": " +
               CameraJson(*render::PresetCamera(name, scene_box, focus_box, kPresetAspect)) + ", ";
  {
    const PageRun& r = runs[peak_run];
    render::Camera contact = *render::PresetCamera("closeup", scene_box, focus_box, kPresetAspect);
    if (peak_all > 0.0) {
      std::vector<Eigen::Isometry3d> X(static_cast<std::size_t>(r.recorded.poses.n_bodies));
      r.recorded.poses.Interpolate(r.recorded.series.t[r.peak_row], &X);
      contact = render::ContactCamera(X[static_cast<std::size_t>(r.recorded.scene.sensor_body)].translation(),
                                      r.recorded.series.F_W[r.peak_row], summary.force_scale, kPresetAspect);
    }
    cameras += "\"contact\": " + CameraJson(contact) + "}";
  }

  // The page's data, one JSON document.
  std::string data;
  data += "{\"format\": \"refshape-view-1\", \"generator\": " + ViewerStr(o.generator) +
          ", \"three_revision\": " + ViewerStr(three.revision) + ", \"layout\": " + ViewerStr(o.layout) +
          ", \"camera\": " + ViewerStr(o.camera) + ", \"force_scale\": " + ViewerNum(summary.force_scale) +
          ", \"force_scale_automatic\": " + (summary.force_scale_automatic ? "true" : "false") +
          ", \"preset_aspect\": " + ViewerNum(kPresetAspect) + ",\n\"colors\": {\"arrow\": " +
          RgbJson(render::kArrowColor) + ", \"nominal\": " + RgbJson(render::kNominalPathColor) +
          ", \"shaped\": " + RgbJson(render::kShapedPathColor) + ", \"background\": " +
          ViewerVec(style.background) + "},\n\"cameras\": " + cameras + ",\n\"labelled_by\": [";
  for (std::size_t k = 0; k < summary.labelled_by.size(); ++k)
    data += std::string(k ? ", " : "") + ViewerStr(summary.labelled_by[k]);
  data += "],\n\"meshes\": [";
  for (std::size_t m = 0; m < prepared.meshes.size(); ++m)
    data += std::string(m ? ",\n" : "\n") + B64Of(prepared.meshes[m]);
  data += "],\n\"visuals\": [";
  for (std::size_t v = 0; v < prepared.visuals.size(); ++v) {
    const render::PreparedVisual& pv = prepared.visuals[v];
    const Eigen::Matrix3d N = pv.A_BV.topLeftCorner<3, 3>().inverse().transpose();
    data += std::string(v ? ",\n" : "\n") + "{\"body\": " + std::to_string(pv.body) +
            ", \"mesh\": " + std::to_string(pv.mesh) + ", \"a\": [";
    for (int k = 0; k < 16; ++k) data += (k ? ", " : "") + ViewerNum(pv.A_BV(k % 4, k / 4));
    data += "], \"n\": [";
    for (int k = 0; k < 9; ++k) data += (k ? ", " : "") + ViewerNum(N(k % 3, k / 3));
    data += "], \"rgba\": [" + ViewerNum(pv.rgba[0]) + ", " + ViewerNum(pv.rgba[1]) + ", " +
            ViewerNum(pv.rgba[2]) + ", " + ViewerNum(pv.rgba[3]) + "], \"two_sided\": " +
            (pv.two_sided ? "true" : "false") + "}";
  }
  data += "],\n\"runs\": [";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    io::ThrowIfStopRequested();
    const PageRun& r = runs[i];
    const run_folder::RecordedRun& rec = r.recorded;
    const experiments::FlatMetrics& m = r.analysed.metrics;
    std::string bodies = "[";
    for (std::size_t b = 0; b < rec.scene.bodies.size(); ++b)
      bodies += std::string(b ? ", " : "") + ViewerStr(rec.scene.bodies[b].name);
    bodies += "]";
    data += std::string(i ? ",\n" : "\n") + "{\"label\": " + ViewerStr(r.analysed.label) +
            ", \"dir\": " + ViewerStr(r.analysed.dir.string()) + ", \"color\": \"" + kPlotColours[i] +
            "\", \"strategy\": " + ViewerStr(rec.scene.strategy) + ", \"status\": " + ViewerStr(m.status) +
            ", \"t_contact\": " + ViewerNum(MetricValue(m, "t_contact")) +
            ", \"t_detect\": " + ViewerNum(MetricValue(m, "t_detect")) +
            ", \"peak_force_measured\": " + ViewerNum(MetricValue(m, "peak_force_measured")) +
            ", \"penetration_max\": " + ViewerNum(MetricValue(m, "penetration_max")) +
            ", \"body_offset\": " + std::to_string(r.body_offset) + ", \"bodies\": " + bodies +
            ", \"sensor_body\": " + std::to_string(rec.scene.sensor_body) +
            ", \"windows\": " + WindowsJson(r.windows) +
            ", \"recorded\": {\"pose_frames\": " + std::to_string(rec.poses.frames()) +
            ", \"rows\": " + std::to_string(rec.series.t.size()) + "}" +
            ",\n \"poses\": " + PosesJson(r) + ",\n \"series\": " + SeriesJson(r) + "}";
    summary.runs.push_back({r.analysed.label, static_cast<std::size_t>(rec.poses.frames()), r.pose_keep.size(),
                            rec.series.t.size(), r.row_keep.size()});
  }
  data += "]}";

  std::string page;
  page.reserve(data.size() + three.three.size() + three.orbit.size() + 65536);
  page += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  page += kPageSignature;
  page += "\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>";
  std::string title = "refshape view:";
  for (const PageRun& r : runs) title += " " + r.analysed.label;
  for (const char c : title) {
    if (c == '<') page += "&lt;";
    else if (c == '>') page += "&gt;";
    else if (c == '&') page += "&amp;";
    else page += c;
  }
  page += "</title>\n<style>\n";
  page += kViewerCss;
  page += "</style>\n</head>\n<body>\n";
  page += kViewerBody;
  page += "\n<script type=\"application/json\" id=\"refshape-view-data\">\n";
  page += data;
  page += "\n</script>\n<script>\n/* three.js r" + three.revision + " (MIT licence), Debian's libjs-three */\n";
  page += three.three;
  page += "\n</script>\n<script>\n";
  page += three.orbit;
  page += "\n</script>\n<script>\n";
  page += kViewerJs;
  page += "\n</script>\n</body>\n</html>\n";

  io::ThrowIfStopRequested();
  io::PrepareToWrite(target);
  io::AtomicFile file(target.path());
  file.stream().write(page.data(), static_cast<std::streamsize>(page.size()));
  file.Commit();
  summary.out = o.out;
  summary.bytes = page.size();
  return summary;
}

}  // namespace refshape::viewer
