#include "refshape/render/run_renderer.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <utility>

#include "refshape/io/file_read.h"
#include "refshape/render/camera.h"
#include "refshape/render/image.h"
#include "refshape/run_folder/reader.h"
#include "refshape/render/renderer.h"
#include "refshape/render/scene_geometry.h"
#include "refshape/render/text.h"
#include "refshape/render/video_writer.h"
#include "refshape/io/atomic_file.h"
#include "refshape/io/input_error.h"
#include "refshape/io/limits.h"
#include "refshape/io/number_text.h"
#include "refshape/io/output_path.h"
#include "refshape/io/stop_signal.h"
#include "refshape/io/yaml_reader.h"


namespace refshape::render {
namespace {

using io::FormatNumber;
using io::InputError;

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// Every body origin and the sensor origin over [from, to]: the recorded frames inside it plus the
// interpolated poses at both ends (a short window may hold no recorded frame at all).
void Bounds(const run_folder::RecordedRun& run, double from, double to, Eigen::AlignedBox3d* scene,
            Eigen::AlignedBox3d* focus) {
  scene->setEmpty();
  focus->setEmpty();
  const run_folder::PoseTrack& p = run.poses;
  auto add = [&](int b, const Eigen::Vector3d& x) {
    scene->extend(x);
    if (b == run.scene.sensor_body) focus->extend(x);
  };
  for (int f = 0; f < p.frames(); ++f) {
    const double t = p.t[static_cast<std::size_t>(f)];
    if (t < from || t > to) continue;
    for (int b = 0; b < p.n_bodies; ++b) {
      const double* v = &p.values[(static_cast<std::size_t>(f) * p.n_bodies + b) * 7];
      add(b, Eigen::Vector3d(v[0], v[1], v[2]));
    }
  }
  std::vector<Eigen::Isometry3d> X(static_cast<std::size_t>(p.n_bodies));
  for (const double t : {from, to}) {
    p.Interpolate(t, &X);
    for (int b = 0; b < p.n_bodies; ++b) add(b, X[static_cast<std::size_t>(b)].translation());
  }
  if (focus->isEmpty()) *focus = *scene;
}

// A count computed in double, in digits while that is exact (below 2^53), else "3.6e+15".
std::string CountText(double n) {
  return n < 0x1p53 ? Fixed(n, 0) : io::ShortNumberText(n);
}

}  // namespace

io::OutputRequest VideoOutput(std::vector<std::filesystem::path> inputs) {
  return {.type = io::OutputType::kFile,
          .proof = VideoOwnership,
          .inputs = std::move(inputs),
          .create_parents = true,  // the one rule of every command: missing folders are created
          .allowed = "a new .mp4 file name, or a video refshape render wrote"};
}

std::string FramesOwnership(const std::filesystem::path& dir) {
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::string shown = name.size() > 80 ? name.substr(0, 80) + "..." : name;
    if (const std::optional<io::ParsedTemporary> t = io::ParseTemporaryName(name)) {
      const io::OwnerState owner = io::StateOf(t->owner);
      if (owner == io::OwnerState::kDead || owner == io::OwnerState::kThisProcess) continue;
      return "is in use: it holds '" + shown + "' of a running refshape";
    }
    const bool frame_name = name.size() >= 16 && name.rfind("frame_", 0) == 0 &&
                            name.compare(name.size() - 4, 4, ".png") == 0 &&
                            name.find_first_not_of("0123456789", 6) == name.size() - 4;
    if (!frame_name) return "is not a refshape frame folder: it holds '" + shown + "', which refshape did not write";
    // The PNG's text chunks come before its image data: the first 4 KiB hold the signature.
    const std::string head = io::ReadFileHead(it->path(), 4096);
    if (head.rfind("\x89PNG\r\n\x1a\n", 0) != 0 || head.find(std::string("Software") + '\0' + kPngSoftware) == std::string::npos)
      return "is not a refshape frame folder: '" + shown + "' is not a frame refshape render wrote";
  }
  if (ec) return "cannot be listed (" + ec.message() + ")";
  return {};
}

io::OutputRequest FramesOutput(std::vector<std::filesystem::path> inputs) {
  return {.type = io::OutputType::kFolder,
          .proof = FramesOwnership,
          .inputs = std::move(inputs),
          .create_parents = true,
          .allowed = "a new or empty folder, or a frame folder refshape render wrote"};
}

std::string OverlayText(double t, double force_norm, const std::string& strategy, bool latched,
                        bool has_series, double force_scale, double slow_motion) {
  std::string s = "t = " + Fixed(t, 3) + " s";
  if (has_series) s += "   |F| = " + Fixed(force_norm, 2) + " N";
  s += "   strategy " + strategy;
  if (has_series) s += "   latched " + std::string(latched ? "yes" : "no");
  if (has_series) {
    const double cm_per_n = force_scale * 100.0;
    s += "   arrow " + (std::abs(cm_per_n - std::round(cm_per_n)) < 1e-9 ? Fixed(cm_per_n, 0)
                                                                         : Fixed(cm_per_n, 2)) +
         " cm/N";
  }
  if (slow_motion != 1.0) s += "   slow-motion " + FormatNumber(slow_motion) + "x";
  return s;
}

// Row and body counts become int (path points, body indices): every row of timeseries.csv takes at
// least 2 bytes of a file of at most kMaxCsvBytes, every body at least one byte of scene.yaml.
static_assert(io::limits::kMaxCsvBytes / 2 <= static_cast<std::uintmax_t>(INT_MAX));
static_assert(io::limits::kMaxYamlBytes <= static_cast<std::uintmax_t>(INT_MAX));
// The text line's width in pixels (TextWidth, an int) holds scene.yaml's strategy name: fewer
// characters than the file's bytes, kCellWidth x text_scale (<= 8192 / 360) pixels each.
static_assert(io::limits::kMaxYamlBytes * kCellWidth * (8192 / 360 + 1) <=
              static_cast<std::uintmax_t>(INT_MAX));

namespace {

// The options that need no run folder: outputs, size, rates, scale (one InputError each).
void CheckRenderOptions(const RenderRunOptions& o) {
  if (o.out_mp4.empty() && o.frames_dir.empty())
    throw InputError({}, "--out", "", "is missing", "an output .mp4 file (--out) and/or a frame folder (--frames)");
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw InputError({}, "--size", std::to_string(o.width) + "x" + std::to_string(o.height),
                     "is out of range", "WxH with 16 <= W, H <= 8192 (even for video)");
  if (!o.out_mp4.empty() && (o.width % 2 != 0 || o.height % 2 != 0))
    throw InputError({}, "--size", std::to_string(o.width) + "x" + std::to_string(o.height),
                     "is not valid for H.264 yuv420p video", "even width and height");
  // MP4's time base: below ~1e-4 frames/s ffmpeg's muxer fails on the frame duration; one range
  // for video and frames alike, checked here before any work.
  if (!(o.fps >= kMinFps && o.fps <= kMaxFps))
    throw InputError({}, "--fps", FormatNumber(o.fps), "is out of range",
                     "a number in [" + FormatNumber(kMinFps) + ", " + FormatNumber(kMaxFps) + "] frames/s");
  if (!(o.slow_motion > 0.0 && o.slow_motion <= 1000.0))
    throw InputError({}, "--slow-motion", FormatNumber(o.slow_motion), "is out of range",
                     "(0, 1000] (video seconds per simulated second)");
  if (o.force_scale && !(*o.force_scale > 0.0 && *o.force_scale <= 10.0))
    throw InputError({}, "--force-scale", FormatNumber(*o.force_scale), "is out of range", "(0, 10] m/N");
  // The camera's name or pose syntax (a preset is framed later, from the run).
  if (o.camera != "contact") {
    const Eigen::AlignedBox3d unit(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones());
    (void)CameraFromSpec(o.camera, unit, unit, 4.0 / 3.0);
  }
}

// The outputs before any work (io/output_path.h): a path refshape may not write is refused now,
// with nothing touched, not after the frames have been rendered.
struct RenderTargets {
  std::optional<io::OutputTarget> mp4, frames;
};
RenderTargets CheckRenderOutputs(const RenderRunOptions& o) {
  RenderTargets t;
  if (!o.out_mp4.empty()) {
    t.mp4 = io::CheckOutput(o.out_mp4, VideoOutput({o.run_dir}));
    io::CheckOutputExtension("--out", o.out_mp4, {".mp4"}, "the video format refshape render writes, H.264 MP4");
  }
  if (!o.frames_dir.empty()) t.frames = io::CheckOutput(o.frames_dir, FramesOutput({o.run_dir}));
  if (t.mp4 && t.frames && t.mp4->path() == t.frames->path())
    throw InputError({o.frames_dir.string(), 0}, "is the same path as --out; allowed: a folder "
                                                 "for the PNG frames other than the video file");
  return t;
}

// The rendered window of simulated time and its frame count, checked against the recording and the
// frame limit.
struct FrameWindow {
  double from = 0.0, to = 0.0, dt_frame = 0.0;
  int frames = 0;
};
FrameWindow CheckFrameWindow(const RenderRunOptions& o, const run_folder::RecordedRun& run) {
  const double t_first = run.poses.t.front(), t_last = run.poses.t.back();
  const double from = o.from.value_or(t_first), to = o.to.value_or(t_last);
  std::string window = "[";  // built in steps: GCC 12 warns falsely (-Wrestrict) on one long "+" chain
  window += FormatNumber(t_first);
  window += ", ";
  window += FormatNumber(t_last);
  window += "] s (the recording)";
  if (!(from >= t_first - 1e-9 && from <= t_last + 1e-9))
    throw InputError({}, "--from", FormatNumber(from), "is outside the recording", "a time in " + window);
  if (!(to >= from && to <= t_last + 1e-9))
    throw InputError({}, "--to", FormatNumber(to), "is outside the recording or before --from",
                     "a time in " + window + " and >= --from");
  const double dt_frame = 1.0 / (o.fps * o.slow_motion);
  // Counted in double and bounded before any conversion, allocation or output: an hour at --fps 1000
  // --slow-motion 1000 is 3.6e9 frames, two recorded frames 1e9 s apart 3e10 (an int would wrap).
  const double frame_count = std::floor((to - from) / dt_frame + 1e-9) + 1.0;
  if (!(frame_count <= static_cast<double>(io::limits::kMaxRenderFrames))) {
    std::string span = "t = ";  // in steps, as `window` above
    span += FormatNumber(from);
    span += "..";
    span += FormatNumber(to);
    throw InputError({}, "--fps " + FormatNumber(o.fps) + " x --slow-motion " + FormatNumber(o.slow_motion) +
                             " over " + span + " s gives " + CountText(frame_count) +
                             " video frames; allowed: at most " +
                             std::to_string(io::limits::kMaxRenderFrames) +
                             " frames (a shorter window with --from/--to, a lower --fps or "
                             "--slow-motion)");
  }
  const int frames = static_cast<int>(frame_count);  // in [1, kMaxRenderFrames]
  return {from, to, dt_frame, frames};
}

// One frame: the scene at time t, the overlays and the text line, into `image`.
void DrawFrame(const RenderRunOptions& o, const run_folder::RecordedRun& run, const Camera& camera,
               double t, const std::vector<Eigen::Isometry3d>& X_WB, Renderer& renderer, Image* image_ptr) {
  Image& image = *image_ptr;
  const run_folder::OverlaySeries& series = run.series;
  const bool has_series = !series.empty();
  const int text_scale = std::max(1, o.height / 360);
  FrameOverlay overlay;
  double force = 0.0;
  bool latched = false;
  if (has_series) {
    const std::size_t row = series.Nearest(t);
    // Fits: a row takes at least 2 bytes of a CSV of at most kMaxCsvBytes (asserted above).
    overlay.nominal_points = static_cast<int>(series.t.size());
    overlay.shaped_points = static_cast<int>(row + 1);
    overlay.F_W = series.F_W[row];
    force = overlay.F_W.norm();
    latched = series.latched[row];
    if (run.scene.sensor_body >= 0) {
      overlay.show_force = true;
      overlay.p_WS = X_WB[static_cast<std::size_t>(run.scene.sensor_body)].translation();
    }
  }
  renderer.Render(X_WB, camera, overlay, &image);
  const std::string text =
      OverlayText(t, force, run.scene.strategy, latched, has_series, o.force_scale.value_or(kDefaultForceScale),
                  o.slow_motion);
  const int pad = 3 * text_scale;
  FillRect(&image, 0, 0, TextWidth(text, text_scale) + 2 * pad, TextHeight(text_scale) + 2 * pad,
           {0, 0, 0}, 0.55);
  DrawText(&image, pad, pad, text, text_scale, {255, 255, 255});
}


// The row of the time series at which |F| peaks inside [from, to] (s.t.size() if no force there).
std::size_t PeakForceRow(const run_folder::OverlaySeries& s, double from, double to) {
  std::size_t peak = s.t.size();
  double peak_force = 0.0;
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (s.t[i] < from - 1e-9 || s.t[i] > to + 1e-9) continue;
    const double f = s.F_W[i].norm();
    if (f > peak_force) {
      peak_force = f;
      peak = i;
    }
  }
  return peak;
}

// The `contact` camera: framed on the instant |F| peaks inside [from, to] (camera.h ContactCamera);
// without a touch there (no time series, no sensor body or no force), the closeup.
Camera ContactOrCloseup(const run_folder::RecordedRun& run, double from, double to, double force_scale,
                        const Eigen::AlignedBox3d& scene_box, const Eigen::AlignedBox3d& focus_box,
                        double aspect) {
  const run_folder::OverlaySeries& s = run.series;
  const std::size_t peak = PeakForceRow(s, from, to);
  if (peak == s.t.size() || run.scene.sensor_body < 0)
    return *PresetCamera("closeup", scene_box, focus_box, aspect);
  std::vector<Eigen::Isometry3d> X(static_cast<std::size_t>(run.poses.n_bodies));
  run.poses.Interpolate(s.t[peak], &X);
  return ContactCamera(X[static_cast<std::size_t>(run.scene.sensor_body)].translation(), s.F_W[peak],
                       force_scale, aspect);
}

// The colour key, bottom left: the two paths, the force arrow and a bar as long as an arrow of a
// round force (1 N if that is at least 12 pixels, else 2, 5, 10, ... N) at the camera's target.
struct Legend {
  int scale = 1;
  std::vector<std::pair<Rgb, std::string>> rows;
  int bar_pixels = 0;  // 0: no force bar
  std::string bar_label;
};

Legend MakeLegend(const Camera& camera, const RenderRunOptions& o, bool has_force) {
  Legend l;
  l.scale = std::max(1, o.height / 360);
  l.rows.push_back({kNominalPathColor, "nominal reference sn"});
  l.rows.push_back({kShapedPathColor, "shaped reference sd"});
  if (!has_force) return l;
  l.rows.push_back({kArrowColor, "force on the robot"});
  // One newton's arrow, projected at the target across the view.
  const Eigen::Vector3d right = (camera.target - camera.eye).cross(camera.up).normalized();
  const PixelProjection a = ProjectToPixel(camera, o.width, o.height, camera.target);
  const double force_scale = o.force_scale.value_or(kDefaultForceScale);
  const PixelProjection b = ProjectToPixel(camera, o.width, o.height, camera.target + force_scale * right);
  const double per_newton = (b.uv - a.uv).norm();
  for (const double newtons : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0}) {
    const double px = newtons * per_newton;
    if (px >= 12.0 * l.scale || newtons == 1000.0) {
      if (px > 0.4 * o.width) break;  // too long to show: no bar
      l.bar_pixels = static_cast<int>(std::lround(px));
      const double cm = newtons * force_scale * 100.0;
      l.bar_label = "= " + FormatNumber(newtons) + " N (" + (std::abs(cm - std::round(cm)) < 1e-9 ? Fixed(cm, 0) : Fixed(cm, 1)) + " cm at the target)";
      break;
    }
  }
  return l;
}

void DrawLegend(const Legend& l, Image* image) {
  const int s = l.scale, pad = 3 * s, line = TextHeight(s) + 2 * s, swatch = 14 * s;
  const int rows = static_cast<int>(l.rows.size()) + (l.bar_pixels > 0 ? 1 : 0);
  int width = 0;
  for (const auto& r : l.rows) width = std::max(width, swatch + pad + TextWidth(r.second, s));
  if (l.bar_pixels > 0) width = std::max(width, l.bar_pixels + pad + TextWidth(l.bar_label, s));
  const int height = rows * line + 2 * pad;
  const int y0 = image->height - height;
  FillRect(image, 0, y0, width + 2 * pad, height, {0, 0, 0}, 0.55);
  int y = y0 + pad;
  for (const auto& [colour, text] : l.rows) {
    FillRect(image, pad, y + line / 2 - s, swatch, 2 * s + 1, colour, 1.0);
    DrawText(image, 2 * pad + swatch, y + s, text, s, {255, 255, 255});
    y += line;
  }
  if (l.bar_pixels > 0) {
    FillRect(image, pad, y + line / 2 - s, l.bar_pixels, 2 * s + 1, kArrowColor, 1.0);
    FillRect(image, pad, y + s, s, line - 2 * s, kArrowColor, 1.0);  // end ticks
    FillRect(image, pad + l.bar_pixels - s, y + s, s, line - 2 * s, kArrowColor, 1.0);
    DrawText(image, 2 * pad + l.bar_pixels, y + s, l.bar_label, s, {255, 255, 255});
  }
}
}  // namespace

void CheckRenderSettings(const RenderRunOptions& o) { CheckRenderOptions(o); }

double AutoForceScale(double peak_force) {
  if (!(peak_force > 0.0) || !std::isfinite(peak_force)) return kDefaultForceScale;
  const double limit = std::min(kMaxAutoForceScale, kAutoArrowLength / peak_force);
  const double decade = std::pow(10.0, std::floor(std::log10(limit)));
  double scale = decade;
  for (const double m : {2.0, 5.0, 10.0})
    if (m * decade <= limit * (1.0 + 1e-12)) scale = m * decade;
  return scale;
}

FramedView FrameRun(const RenderRunOptions& o, const run_folder::RecordedRun& run, double from, double to) {
  FramedView v;
  const run_folder::OverlaySeries& s = run.series;
  const std::size_t peak = PeakForceRow(s, from, to);
  v.peak_force = peak < s.t.size() ? s.F_W[peak].norm() : 0.0;
  v.force_scale = o.force_scale ? *o.force_scale : AutoForceScale(v.peak_force);
  Eigen::AlignedBox3d scene_box, focus_box;
  Bounds(run, from, to, &scene_box, &focus_box);
  const double aspect = static_cast<double>(o.width) / o.height;
  v.camera = o.camera == "contact" ? ContactOrCloseup(run, from, to, v.force_scale, scene_box, focus_box, aspect)
                                   : CameraFromSpec(o.camera, scene_box, focus_box, aspect);
  return v;
}

RenderRunSummary RenderRecordedRun(const RenderRunOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  RenderRunOptions o = options;  // the force scale is settled from the run (AutoForceScale)
  CheckRenderOptions(o);
  const RenderTargets targets = CheckRenderOutputs(o);

  RenderRunSummary summary;
  const run_folder::RecordedRun run = run_folder::LoadRecordedRun(o.run_dir);
  summary.warnings = run.warnings;
  const FrameWindow w = CheckFrameWindow(o, run);
  const double from = w.from, to = w.to, dt_frame = w.dt_frame;
  const int frames = w.frames;
  summary.from = from;
  summary.to = from + (frames - 1) * dt_frame;

  const FramedView view = FrameRun(o, run, from, to);
  o.force_scale = view.force_scale;
  summary.force_scale = view.force_scale;
  const Camera& camera = view.camera;

  // The renderer first: an unreadable mesh fails before any output exists.
  RenderStyle style;
  style.msaa_samples = o.msaa_samples;
  style.force_scale = *o.force_scale;
  Renderer renderer(CreateOffscreenContext(), run.scene, o.width, o.height, style);
  summary.renderer = renderer.Description();
  summary.triangles = renderer.triangles();
  summary.meshes = renderer.mesh_stats();

  // The frame folder is assembled beside its target and swapped into place at the end; ffmpeg is
  // started before the first frame.
  std::optional<io::AtomicFolder> frames_folder;
  if (targets.frames) frames_folder.emplace(*targets.frames);
  std::unique_ptr<VideoWriter> video;
  if (targets.mp4) {
    io::PrepareToWrite(*targets.mp4);  // its missing folders, as every command creates them
    VideoSettings vs;
    vs.width = o.width;
    vs.height = o.height;
    vs.fps = o.fps;
    vs.ffmpeg = o.ffmpeg;
    video = std::make_unique<VideoWriter>(o.out_mp4, vs);
  }

  // Paths: the nominal one over the whole recording, the shaped one growing with time.
  const run_folder::OverlaySeries& series = run.series;
  const bool has_series = !series.empty();
  if (has_series) renderer.SetPaths(series.sn_W, series.sd_W);

  std::vector<Eigen::Isometry3d> X_WB(static_cast<std::size_t>(run.poses.n_bodies),
                                      Eigen::Isometry3d::Identity());
  Image image(o.width, o.height);
  const Legend legend = MakeLegend(camera, o, has_series && run.scene.sensor_body >= 0);
  char name[32];
  for (int k = 0; k < frames; ++k) {
    io::ThrowIfStopRequested();  // SIGINT/SIGTERM: the temporaries go (io/stop_signal.h)
    const double t = from + k * dt_frame;
    run.poses.Interpolate(t, &X_WB);
    DrawFrame(o, run, camera, t, X_WB, renderer, &image);
    DrawLegend(legend, &image);
    if (video) video->AddFrame(image);
    if (frames_folder) {
      std::snprintf(name, sizeof(name), "frame_%06d.png", k);
      WritePng(frames_folder->path() / name, image, 1);
    }
  }
  if (video) video->Finish();
  if (frames_folder) {
    io::ThrowIfStopRequested();
    frames_folder->Commit();
  }
  summary.frames = frames;
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

void FramingBoxes(const run_folder::RecordedRun& run, double from, double to,
                  Eigen::AlignedBox3d* scene_box, Eigen::AlignedBox3d* focus_box) {
  Bounds(run, from, to, scene_box, focus_box);
}

}  // namespace refshape::render
