#include "refshape/run_folder/reader.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>

#include "refshape/io/csv.h"
#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/io/yaml_reader.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/metric_fields.h"
#include "refshape/io/limits.h"

namespace refshape::run_folder {
namespace {

using io::InputError;
using io::Range;
using io::YamlMap;

constexpr char kPoseMagic[8] = {'R', 'S', 'P', 'O', 'S', 'E', '0', '1'};
constexpr std::size_t kPoseHeaderBytes = 16;

Eigen::Quaterniond ReadQuat(YamlMap& m) {
  const std::vector<double> q = m.NumberList("quat", {1.0, 0.0, 0.0, 0.0}, Range::Any());
  const double n = q.size() == 4 ? std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]) : 0.0;
  if (q.size() != 4 || n < 1e-9)
    throw InputError(m.Where("quat"), "key '" + m.KeyPath("quat") + "'",
                     io::NodeText(m.Raw("quat")), "is not a rotation quaternion",
                     "[w, x, y, z] with a non-zero norm");
  return Eigen::Quaterniond(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
}

Visual ReadVisual(YamlMap m, const std::filesystem::path& run_dir) {
  Visual v;
  const std::string type =
      m.Choice("type", "", {"mesh", "box", "sphere", "cylinder", "capsule"});
  if (type.empty())
    throw InputError(m.Where("type"), "key '" + m.KeyPath("type") +
                                          "' is missing; allowed: mesh, box, sphere, cylinder, capsule");
  auto required = [&](const std::string& key) {
    if (!m.Has(key))
      throw InputError({m.file(), m.LineOf("type")},
                       "key '" + m.KeyPath(key) + "' is missing; allowed: required for type " + type);
  };
  v.type = *ParseVisualType(type);
  if (v.type == Visual::Type::kMesh) {
    required("file");
    std::filesystem::path f = m.String("file", "");
    if (f.is_relative()) f = run_dir / f;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(f, ec))
      throw InputError(m.Where("file"), "key '" + m.KeyPath("file") + "'", f.string(),
                       "is not an existing file", io::limits::MeshAllowed());
    v.mesh_file = f;
    v.mesh_scale = m.Triple("scale", Eigen::Vector3d::Ones(), Range::Positive());
  } else if (v.type == Visual::Type::kBox) {
    required("size");
    v.size = m.Triple("size", Eigen::Vector3d::Zero(), Range::Positive("m"));
  } else if (v.type == Visual::Type::kSphere) {
    v.radius = m.RequiredNumber("radius", Range::Positive("m"));
  } else {
    v.radius = m.RequiredNumber("radius", Range::Positive("m"));
    v.length = m.RequiredNumber("length", type == "cylinder" ? Range::Positive("m")
                                                              : Range::NonNegative("m"));
  }
  const Eigen::Vector3d xyz = m.Triple("xyz", Eigen::Vector3d::Zero(), Range::Any("m"));
  const Eigen::Quaterniond q = ReadQuat(m);
  v.X_BV = Eigen::Isometry3d::Identity();
  v.X_BV.linear() = q.toRotationMatrix();
  v.X_BV.translation() = xyz;
  const std::vector<double> rgba = m.NumberList("rgba", {0.7, 0.7, 0.7, 1.0}, Range::Closed(0, 1));
  if (rgba.size() != 4)
    throw InputError(m.Where("rgba"), "key '" + m.KeyPath("rgba") + "'", io::NodeText(m.Raw("rgba")),
                     "is not a colour", "[r, g, b, a], each in [0, 1]");
  v.rgba = Eigen::Vector4d(rgba[0], rgba[1], rgba[2], rgba[3]);
  m.Finish();
  return v;
}

}  // namespace

Scene LoadScene(const std::filesystem::path& scene_yaml,
                           const std::filesystem::path& run_dir) {
  const std::string file = scene_yaml.string();
  YamlMap root(io::LoadYamlFile(scene_yaml), file, "");
  if (!root.Has("format"))
    throw InputError({file, 0}, "key 'format' is missing; allowed: refshape-scene-1");
  root.Choice("format", "", {"refshape-scene-1"});
  Scene scene;
  scene.strategy = root.String("strategy", "unknown");
  const YAML::Node bodies = root.Raw("bodies");
  if (!bodies.IsDefined() || !bodies.IsSequence() || bodies.size() == 0)
    throw InputError({file, io::NodeLine(bodies)}, "key 'bodies'",
                     bodies.IsDefined() ? io::NodeText(bodies) : "",
                     !bodies.IsDefined() ? "is missing" : !bodies.IsSequence() ? "is not a list" : "is an empty list",
                     "a non-empty list of {name, visuals}");
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    YamlMap bm(bodies[i], file, "bodies[" + std::to_string(i) + "]");
    Body body;
    if (!bm.Has("name"))
      throw InputError({file, io::NodeLine(bodies[i])},
                       "key '" + bm.KeyPath("name") + "' is missing; allowed: the body's name");
    body.name = bm.String("name", "");
    for (const Body& other : scene.bodies)
      if (other.name == body.name)
        throw InputError(bm.Where("name"), "key '" + bm.KeyPath("name") + "'", body.name,
                         "is a duplicate body name", "a name used once");
    const YAML::Node visuals = bm.Raw("visuals");
    if (visuals.IsDefined() && !visuals.IsNull()) {
      if (!visuals.IsSequence())
        throw InputError({file, io::NodeLine(visuals)}, "key '" + bm.KeyPath("visuals") + "'",
                         io::NodeText(visuals), "is not a list", "a list of visuals");
      for (std::size_t j = 0; j < visuals.size(); ++j)
        body.visuals.push_back(ReadVisual(
            YamlMap(visuals[j], file, bm.KeyPath("visuals") + "[" + std::to_string(j) + "]"),
            run_dir));
    }
    bm.Finish();
    scene.bodies.push_back(std::move(body));
  }
  if (root.Has("sensor_body")) {
    const std::string name = root.String("sensor_body", "");  // "" = no sensor, no arrow
    for (std::size_t i = 0; i < scene.bodies.size(); ++i)
      if (scene.bodies[i].name == name) scene.sensor_body = static_cast<int>(i);
    if (scene.sensor_body < 0 && !name.empty())
      throw InputError(root.Where("sensor_body"), "key 'sensor_body'", name, "is not a body name",
                       "the name of one of the listed bodies");
  }
  root.Finish();
  return scene;
}

PoseTrack LoadPoseTrack(const std::filesystem::path& poses_bin, int expected_bodies,
                        std::vector<std::string>* warnings) {
  const std::string file = poses_bin.string();
  std::ifstream in = io::OpenFileForReading(poses_bin);
  if (!in) {
    std::error_code ec;
    throw InputError({file, 0}, std::filesystem::exists(poses_bin, ec)
                                    ? "cannot be read (permission denied?)"
                                    : "does not exist; allowed: a run folder written by `refshape run` "
                                      "(it records the body poses render needs)");
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kPoseHeaderBytes || std::memcmp(bytes.data(), kPoseMagic, 8) != 0)
    throw InputError({file, 0}, "is not a pose file (no 'RSPOSE01' header); allowed: poses.bin "
                                "as written by `refshape run`");
  // The format is little-endian; so is every platform this builds on (checked at compile time).
  static_assert(std::endian::native == std::endian::little, "poses.bin reader assumes little-endian");
  std::uint32_t n_bodies = 0, n_frames = 0;
  std::memcpy(&n_bodies, bytes.data() + 8, 4);
  std::memcpy(&n_frames, bytes.data() + 12, 4);
  // Compared unsigned: a header value past INT_MAX must not wrap onto a valid count.
  if (expected_bodies < 0 || n_bodies != static_cast<std::uint32_t>(expected_bodies))
    throw InputError({file, 0}, "n_bodies", std::to_string(n_bodies),
                     "does not match scene.yaml", std::to_string(expected_bodies) + " bodies");
  (void)warnings;  // nothing to warn about: the file is exactly right or an error
  const std::size_t frame_bytes = sizeof(double) * (1 + 7 * static_cast<std::size_t>(n_bodies));
  const std::size_t payload = bytes.size() - kPoseHeaderBytes;
  // Exactly 16 + n_frames * (1 + 7 n_bodies) * 8 bytes: a cut or padded file is damaged, not
  // something to guess around (the writer renames its folder into place only when complete).
  if (payload % frame_bytes != 0 || payload / frame_bytes != n_frames)
    throw InputError({file, 0}, "size " + std::to_string(bytes.size()) + " bytes, the header says " +
                                    std::to_string(n_frames) + " frames of " +
                                    std::to_string(n_bodies) + " bodies, which is " +
                                    std::to_string(kPoseHeaderBytes) + " + " +
                                    std::to_string(n_frames) + " x " + std::to_string(frame_bytes) +
                                    " bytes (truncated or corrupt); allowed: poses.bin as written "
                                    "by `refshape run`");
  const std::size_t complete = n_frames;
  // PoseTrack::frames() is an int: a (multi-GB) file of more frames than that is refused, not wrapped.
  if (complete > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw InputError({file, 0}, "n_frames", std::to_string(n_frames), "is more than render can index",
                     "at most " + std::to_string(std::numeric_limits<int>::max()) + " frames");
  if (complete == 0)
    throw InputError({file, 0}, "holds no pose frame (the run recorded none: record.pose_rate 0?); "
                                "allowed: at least one frame");
  PoseTrack track;
  track.n_bodies = static_cast<int>(n_bodies);
  track.t.resize(complete);
  track.values.resize(complete * 7 * n_bodies);
  for (std::size_t f = 0; f < complete; ++f) {
    const char* p = bytes.data() + kPoseHeaderBytes + f * frame_bytes;
    std::memcpy(&track.t[f], p, sizeof(double));
    std::memcpy(&track.values[f * 7 * n_bodies], p + sizeof(double), frame_bytes - sizeof(double));
    if (!std::isfinite(track.t[f]) || (f > 0 && !(track.t[f] > track.t[f - 1])))
      throw InputError({file, 0}, "frame " + std::to_string(f) + " time", io::FormatNumber(track.t[f]),
                       "is not after the previous frame", "strictly increasing finite times");
  }
  for (std::size_t i = 0; i < track.values.size(); ++i)
    if (!std::isfinite(track.values[i]))
      throw InputError({file, 0}, "frame " + std::to_string(i / (7 * n_bodies)) + " pose", "non-finite",
                       "is not a finite number", "finite positions and quaternions");
  return track;
}

void PoseTrack::Interpolate(double time, std::vector<Eigen::Isometry3d>* out) const {
  const int n = frames();
  int i0 = 0, i1 = 0;
  double s = 0.0;
  if (n > 1 && time > t.front()) {
    if (time >= t.back()) {
      i0 = i1 = n - 1;
    } else {
      const auto it = std::upper_bound(t.begin(), t.end(), time);
      i1 = static_cast<int>(it - t.begin());
      i0 = i1 - 1;
      s = (time - t[i0]) / (t[i1] - t[i0]);
    }
  }
  for (int b = 0; b < n_bodies; ++b) {
    const double* a = &values[(static_cast<std::size_t>(i0) * n_bodies + b) * 7];
    const double* c = &values[(static_cast<std::size_t>(i1) * n_bodies + b) * 7];
    const Eigen::Vector3d pa(a[0], a[1], a[2]), pc(c[0], c[1], c[2]);
    const Eigen::Quaterniond qa = Eigen::Quaterniond(a[3], a[4], a[5], a[6]).normalized();
    const Eigen::Quaterniond qc = Eigen::Quaterniond(c[3], c[4], c[5], c[6]).normalized();
    Eigen::Isometry3d& X = (*out)[static_cast<std::size_t>(b)];
    X.setIdentity();
    X.linear() = qa.slerp(s, qc).toRotationMatrix();
    X.translation() = pa + s * (pc - pa);
  }
}

std::size_t OverlaySeries::Nearest(double time) const {
  const auto it = std::lower_bound(t.begin(), t.end(), time);
  if (it == t.begin()) return 0;
  if (it == t.end()) return t.size() - 1;
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  return (time - t[i - 1] <= t[i] - time) ? i - 1 : i;
}

OverlaySeries LoadOverlaySeries(const std::filesystem::path& timeseries_csv) {
  const io::CsvTable tab = io::ReadCsvColumns(
      timeseries_csv, {"t", "sn_x", "sn_y", "sn_z", "sd_x", "sd_y", "sd_z", "f_x", "f_y", "f_z",
                       "latched"});
  OverlaySeries s;
  const std::size_t n = tab.rows();
  s.t = tab.data[0];
  s.sn_W.resize(n);
  s.sd_W.resize(n);
  s.F_W.resize(n);
  s.latched.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    if (r > 0 && !(s.t[r] > s.t[r - 1]))
      throw InputError({timeseries_csv.string(), tab.lines[r]}, "column 't'", io::FormatNumber(s.t[r]),
                       "is not after the previous row", "strictly increasing times");
    s.sn_W[r] = {tab.data[1][r], tab.data[2][r], tab.data[3][r]};
    s.sd_W[r] = {tab.data[4][r], tab.data[5][r], tab.data[6][r]};
    s.F_W[r] = {tab.data[7][r], tab.data[8][r], tab.data[9][r]};
    s.latched[r] = tab.data[10][r] != 0.0;
  }
  return s;
}

RecordedRun LoadRecordedRun(const std::filesystem::path& run_dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(run_dir, ec))
    throw InputError({run_dir.string(), 0}, "is not a folder; allowed: a run folder written by "
                                            "`refshape run`");
  // A folder whose files do not match its manifest (cut, modified, missing) is not drawn.
  CheckRunFolder(run_dir, {"scene.yaml", "poses.bin"});
  RecordedRun run;
  run.dir = run_dir;
  run.scene = LoadScene(run_dir / "scene.yaml", run_dir);
  run.poses = LoadPoseTrack(run_dir / "poses.bin", static_cast<int>(run.scene.bodies.size()),
                            &run.warnings);
  const std::filesystem::path ts = run_dir / "timeseries.csv";
  if (std::filesystem::exists(ts, ec))
    run.series = LoadOverlaySeries(ts);
  else
    run.warnings.push_back(ts.string() + ": absent; rendering without force and path overlays");
  return run;
}


namespace {

// metrics.json -> RunMetrics and RunInfo, field by field from metric_fields.h's list.
class MetricsJsonReader {
 public:
  MetricsJsonReader(YAML::Node root, std::string file) : root_(std::move(root)), file_(std::move(file)) {}
  template <class M>
  void Text(const char* name, const char*, const char*, M member) { out.info.*member = Scalar(root_, name, name); }
  template <class M>
  void Seed(const char* name, const char*, const char*, M member) {
    const std::string text = Scalar(root_, name, name);
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (ec != std::errc() || end != text.data() + text.size())
      Bad(root_[name], name, "is not a seed", "a whole number in [0, 2^64 - 1]");
    out.info.*member = v;
  }
  template <class M>
  void Number(const char* name, const char*, const char*, const char*, M member) {
    out.metrics.*member = NumberAt(root_, name, name);
  }
  template <class M>
  void Count(const char* name, const char*, const char*, const char*, M member) {
    const std::optional<long> v = io::ParseWholeNumber(Scalar(root_, name, name));
    if (!v) Bad(root_[name], name, "is not a whole number", "a whole number");
    out.metrics.*member = static_cast<int>(*v);
  }
  template <class M>
  void Force(const char* key, const char*, const char*, M member) {
    RunMetrics::PeakForce& p = out.metrics.*member;
    const std::string name = std::string("peak_force_") + key;
    p.norm = NumberAt(root_, name, name);
    const YAML::Node axis = root_[name + "_axis"];
    if (!axis.IsSequence() || axis.size() != 3) Bad(axis, name + "_axis", "is not a list of 3 numbers", "[x, y, z]");
    for (int i = 0; i < 3; ++i) p.axis[i] = Number(axis[static_cast<std::size_t>(i)], name + "_axis");
  }
  template <class M>
  void Iso15066(M member, const IsoTextField& region, const IsoTextField& contact, const IsoPhaseField& first,
                const IsoPhaseField& second, const IsoTextField& pass) {
    Iso15066Result& r = out.metrics.*member;
    const YAML::Node iso = root_["iso15066"];
    if (!iso.IsMap()) Bad(iso, "iso15066", "is not an object", "{\"region\": ..., ...}");
    r.region = Scalar(iso, region.name, std::string("iso15066.") + region.name);
    r.contact = Scalar(iso, contact.name, std::string("iso15066.") + contact.name);
    for (const IsoPhaseField* f : {&first, &second}) {
      Iso15066Phase& p = r.*(f->member);
      const std::string k = f->key, at = "iso15066." + k;
      p.force = NumberAt(iso, k + "_force", at + "_force");
      p.force_limit = NumberAt(iso, k + "_force_limit", at + "_force_limit");
      p.pressure = NumberAt(iso, k + "_pressure", at + "_pressure");
      p.pressure_limit = NumberAt(iso, k + "_pressure_limit", at + "_pressure_limit");
    }
    const std::string text = Scalar(iso, pass.name, std::string("iso15066.") + pass.name, true);
    if (text == "true" || text == "false") {
      r.pass = text == "true";
    } else if (text.empty()) {
      r.pass.reset();
    } else {
      Bad(iso[pass.name], std::string("iso15066.") + pass.name, "is not a boolean", "true, false or null");
    }
  }
  template <class M>
  void Timing(const char* name, const char*, const char*, const char*, M member, const char*) {
    const double v = NumberAt(root_, name, name);
    out.info.*member = std::isfinite(v) ? v : 0.0;
  }
  void RealTimeFactor(const char*, const char*, const char*, const char*) {}

  MetricsFile out;

 private:
  [[noreturn]] void Bad(const YAML::Node& node, const std::string& key, const std::string& problem,
                        const std::string& allowed) const {
    throw io::InputError({file_, io::NodeLine(node)}, "key '" + key + "'",
                         node.IsDefined() ? io::NodeText(node) : "(absent)", problem, allowed);
  }
  // The text of object[key]; null reads as "" when `nullable`.
  std::string Scalar(const YAML::Node& object, const std::string& key, const std::string& path,
                     bool nullable = false) const {
    const YAML::Node v = object[key];
    if (nullable && v.IsNull()) return "";
    if (!v.IsScalar()) Bad(v, path, "is not a value", "what refshape's metrics.json writer writes");
    return v.Scalar();
  }
  double Number(const YAML::Node& v, const std::string& path) const {
    if (v.IsNull()) return std::numeric_limits<double>::quiet_NaN();
    if (!v.IsScalar()) Bad(v, path, "is not a number", "a number or null");
    const std::optional<double> x = io::ParseFiniteNumber(v.Scalar());
    if (!x) Bad(v, path, "is not a number", "a number or null");
    return *x;
  }
  double NumberAt(const YAML::Node& object, const std::string& key, const std::string& path) const {
    const YAML::Node v = object[key];
    if (!v.IsDefined()) Bad(v, path, "is missing", "every field the writer writes");
    return Number(v, path);
  }
  YAML::Node root_;
  std::string file_;
};

}  // namespace

MetricsFile ReadMetricsJson(const std::filesystem::path& metrics_json) {
  const YAML::Node root = io::LoadYamlFile(metrics_json);
  if (!root.IsMap())
    throw io::InputError({metrics_json.string(), 1}, "document", io::NodeText(root), "is not a JSON object",
                         "metrics.json as refshape writes it");
  MetricsJsonReader reader(root, metrics_json.string());
  VisitMetricFields(reader);
  return reader.out;
}

}  // namespace refshape::run_folder

