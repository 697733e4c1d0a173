#include "refshape/sim/run_writer.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <ctime>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "refshape/sim/io/input_error.h"

namespace refshape::sim {
namespace fs = std::filesystem;

namespace {

std::string Num(double v, const char* fmt = "%.17g") {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void WriteFile(const fs::path& path, const std::string& content) {
  std::ofstream out(path, std::ios::binary);
  out << content;
  out.flush();
  if (!out) throw std::runtime_error(path.string() + ": write failed (disk full or I/O error)");
}

YAML::Node Seq(const double* v, int n) {
  YAML::Node s(YAML::NodeType::Sequence);
  s.SetStyle(YAML::EmitterStyle::Flow);
  for (int i = 0; i < n; ++i) s.push_back(v[i]);
  return s;
}

std::string SceneYaml(const RunOutput& o) {
  YAML::Node root;
  root["format"] = "refshape-scene-1";
  root["strategy"] = o.info.strategy;
  root["sensor_body"] = o.sensor_body;
  YAML::Node bodies(YAML::NodeType::Sequence);
  for (const SceneBody& b : o.scene) {
    YAML::Node body;
    body["name"] = b.name;
    YAML::Node visuals(YAML::NodeType::Sequence);
    for (const SceneVisual& v : b.visuals) {
      YAML::Node n;
      n.SetStyle(YAML::EmitterStyle::Flow);
      n["type"] = v.type;
      if (v.type == "box") n["size"] = Seq(v.size.data(), 3);
      if (v.type == "sphere" || v.type == "cylinder" || v.type == "capsule") n["radius"] = v.radius;
      if (v.type == "cylinder" || v.type == "capsule") n["length"] = v.length;
      if (v.type == "mesh") {
        n["file"] = v.file;
        n["scale"] = Seq(v.scale.data(), 3);
      }
      const Eigen::Vector3d p = v.origin.translation();
      const Eigen::Quaterniond q(v.origin.linear());
      const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
      n["xyz"] = Seq(p.data(), 3);
      n["quat"] = Seq(quat, 4);
      n["rgba"] = Seq(v.rgba.data(), 4);
      visuals.push_back(n);
    }
    body["visuals"] = visuals;
    bodies.push_back(body);
  }
  root["bodies"] = bodies;
  YAML::Emitter e;
  e.SetDoublePrecision(12);
  e << root;
  return std::string(e.c_str()) + "\n";
}

std::string ManifestJson(const RunOutput& o) {
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::ostringstream os;
  os << "{\n  \"tool\": \"refshape\",\n  \"version\": " << JsonString(o.info.tool_version)
     << ",\n  \"git_revision\": " << JsonString(o.info.git_revision) << ",\n  \"seed\": " << o.info.seed
     << ",\n  \"host\": " << JsonString(host) << ",\n  \"created\": " << JsonString(when)
     << ",\n  \"command_line\": " << JsonString(o.info.command_line) << "\n}\n";
  return os.str();
}

}  // namespace

std::vector<SceneVisual> LinkVisuals(const Link& link) {
  std::vector<SceneVisual> out;
  for (const Geometry& g : link.visuals) {
    SceneVisual v;
    v.origin = g.origin;
    v.rgba = g.rgba;
    switch (g.type) {
      case Geometry::Type::kBox: v.type = "box"; v.size = g.size; break;
      case Geometry::Type::kSphere: v.type = "sphere"; v.radius = g.radius; break;
      case Geometry::Type::kCylinder: v.type = "cylinder"; v.radius = g.radius; v.length = g.length; break;
      case Geometry::Type::kMesh: v.type = "mesh"; v.file = g.mesh_path; v.scale = g.mesh_scale; break;
    }
    out.push_back(v);
  }
  return out;
}

std::string MetricsJson(const RunMetrics& m, const RunInfo& info) {
  std::ostringstream os;
  auto field = [&](const char* name, const std::string& value, bool last = false) {
    os << "  \"" << name << "\": " << value << (last ? "\n" : ",\n");
  };
  os << "{\n";
  field("status", JsonString(info.status));
  field("strategy", JsonString(info.strategy));
  field("seed", std::to_string(info.seed));
  field("t_contact", Num(m.t_contact));
  field("t_detect", Num(m.t_detect));
  field("detection_delay", Num(m.detection_delay));
  field("peak_force", Num(m.peak_force));
  field("peak_force_axis", "[" + Num(m.peak_force_axis.x()) + ", " + Num(m.peak_force_axis.y()) + ", " +
                               Num(m.peak_force_axis.z()) + "]");
  field("peak_force_obstacle", Num(m.peak_force_obstacle));
  field("impulse", Num(m.impulse));
  field("contact_duration", Num(m.contact_duration));
  field("contact_episodes", std::to_string(m.contact_episodes));
  field("recontacts", std::to_string(m.recontacts));
  field("after_contact_displacement", Num(m.after_contact_displacement));
  field("rest_displacement", Num(m.rest_displacement));
  field("penetration_max", Num(m.penetration_max));
  field("retraction_max", Num(m.retraction_max));
  field("time_to_rest", Num(m.time_to_rest));
  field("tracking_rms_before_contact", Num(m.tracking_rms_before_contact));
  field("ref_jump", Num(m.ref_jump));
  field("iso15066", "{\"region\": " + JsonString(m.iso15066.region) + ", \"transient_limit\": " +
                        Num(m.iso15066.limit) + ", \"peak_over_limit\": " + Num(m.iso15066.ratio) +
                        ", \"pass\": " + (m.iso15066.pass ? "true" : "false") + "}");
  field("simulated_time", Num(info.simulated_time));
  field("wall_time", Num(info.wall_time, "%.6g"));
  field("real_time_factor",
        Num(info.wall_time > 0 ? info.simulated_time / info.wall_time
                                     : std::numeric_limits<double>::quiet_NaN(),
            "%.6g"),
        true);
  os << "}\n";
  return os.str();
}

void WriteTimeseriesCsv(std::ostream& os, const RunRecord& r, int decimation) {
  os << "t,sn_x,sn_y,sn_z,sd_x,sd_y,sd_z,s_x,s_y,s_z,f_x,f_y,f_z,ft_x,ft_y,ft_z,fo_x,fo_y,fo_z,"
        "latched,contact,penetration";
  for (const char* prefix : {"q_", "qref_", "tau_"})
    for (const std::string& j : r.joint_names) os << ',' << prefix << j;
  os << '\n';
  const std::size_t nj = r.joint_names.size();
  char buf[40];
  auto put = [&](double v) {
    std::snprintf(buf, sizeof buf, ",%.10g", v);
    os << buf;
  };
  for (std::size_t i = 0; i < r.ticks.size(); i += static_cast<std::size_t>(decimation)) {
    const TickSample& k = r.ticks[i];
    std::snprintf(buf, sizeof buf, "%.6f", k.t);
    os << buf;
    for (const Eigen::Vector3d* v : {&k.sn, &k.sd, &k.s, &k.f_meas, &k.f_true, &k.f_obstacle})
      for (int a = 0; a < 3; ++a) put((*v)[a]);
    os << ',' << (k.detected ? 1 : 0) << ',' << (k.contact ? 1 : 0);
    put(k.penetration);
    for (const std::vector<double>* v : {&r.q, &r.q_ref, &r.tau})
      for (std::size_t j = 0; j < nj; ++j) put((*v)[i * nj + j]);
    os << '\n';
  }
}

void WritePosesBin(std::ostream& os, const PoseRecord& poses) {
  os.write("RSPOSE01", 8);
  const std::uint32_t n_bodies = static_cast<std::uint32_t>(poses.bodies.size());
  const std::uint32_t n_frames = static_cast<std::uint32_t>(poses.frames());
  os.write(reinterpret_cast<const char*>(&n_bodies), 4);
  os.write(reinterpret_cast<const char*>(&n_frames), 4);
  os.write(reinterpret_cast<const char*>(poses.data.data()),
           static_cast<std::streamsize>(n_frames * (1 + 7 * n_bodies) * sizeof(double)));
}

void WriteRunFolder(const fs::path& dir, const RunOutput& o) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::exists(dir / "manifest.json", ec))
    throw InputError({dir.string(), 0},
                     "exists and is not a refshape run folder (no manifest.json); allowed: a new "
                     "folder, or an earlier run's folder to replace");
  const fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  fs::create_directories(parent, ec);
  if (ec)
    throw InputError({parent.string(), 0}, "cannot be created (" + ec.message() + ")");
  const fs::path tmp = parent / ("." + dir.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec) || ec)
    throw InputError({dir.string(), 0}, "cannot be written (" + ec.message() +
                                            "); allowed: a folder in a writable location");
  try {
    {
      std::ofstream ts(tmp / "timeseries.csv", std::ios::binary);
      WriteTimeseriesCsv(ts, o.record, o.decimation);
      ts.flush();
      if (!ts) throw std::runtime_error((dir / "timeseries.csv").string() + ": write failed (disk full?)");
    }
    WriteFile(tmp / "metrics.json", MetricsJson(o.metrics, o.info));
    WriteFile(tmp / "scenario.resolved.yaml", o.resolved_scenario_yaml);
    WriteFile(tmp / "scene.yaml", SceneYaml(o));
    {
      std::ofstream pb(tmp / "poses.bin", std::ios::binary);
      WritePosesBin(pb, o.poses);
      pb.flush();
      if (!pb) throw std::runtime_error((dir / "poses.bin").string() + ": write failed (disk full?)");
    }
    // The manifest last: its presence marks a complete folder.
    WriteFile(tmp / "manifest.json", ManifestJson(o));
    if (fs::exists(dir, ec)) fs::remove_all(dir);
    fs::rename(tmp, dir);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace refshape::sim
