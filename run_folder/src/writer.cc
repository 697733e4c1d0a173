#include "refshape/run_folder/writer.h"

#include "refshape/run_folder/metric_fields.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <limits>
#include <ctime>
#include <fstream>
#include <sstream>
#include <utility>


#include "refshape/io/atomic_file.h"
#include "refshape/io/decimal_print.h"
#include "refshape/io/demand.h"
#include "refshape/io/input_error.h"
#include "refshape/io/number_text.h"
#include "refshape/io/stop_signal.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/schema.h"

namespace refshape::run_folder {
namespace fs = std::filesystem;

namespace {

std::string Num(double v, const char* fmt = "%.17g") {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

// "<path>: write failed: <reason> (disk full?)": io::WriteFailed, the one form of every writer.
std::runtime_error WriteFailed(const fs::path& shown, int err) { return io::WriteFailed(shown, err); }

// A new file written with POSIX calls through a 64 KiB buffer, its size and CRC-32 kept as it goes:
// a failure has its reason (errno), and a long time series is neither held in memory whole nor read
// back to be digested. `shown` is the path named in messages (the final one, not the temporary
// folder's). Use it as an ostream's buffer, then Close() for the digest; a write error is kept and
// thrown by Close().
class DigestingFileBuf : public std::streambuf {
 public:
  DigestingFileBuf(const fs::path& path, fs::path shown) : shown_(std::move(shown)) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw WriteFailed(shown_, errno);
    crc_ = ::crc32(0L, Z_NULL, 0);
    setp(buf_, buf_ + sizeof buf_);
  }
  ~DigestingFileBuf() override {
    if (fd_ >= 0) ::close(fd_);
  }
  DigestingFileBuf(const DigestingFileBuf&) = delete;
  DigestingFileBuf& operator=(const DigestingFileBuf&) = delete;

  FileDigest Close() {
    Drain();
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0 && error_ == 0) error_ = errno;
    if (error_ != 0) throw WriteFailed(shown_, error_);
    return {bytes_, static_cast<std::uint32_t>(crc_)};
  }

 protected:
  int_type overflow(int_type c) override {
    if (!Drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return Drain() ? 0 : -1; }

 private:
  // Writes the buffered bytes; false (and error_ set) once a write has failed.
  bool Drain() {
    const char* p = pbase();
    std::size_t left = static_cast<std::size_t>(pptr() - pbase());
    crc_ = ::crc32(crc_, reinterpret_cast<const Bytef*>(p), static_cast<uInt>(left));
    bytes_ += left;
    if (error_ == 0) error_ = io::WriteAll(fd_, p, left);
    setp(buf_, buf_ + sizeof buf_);
    return error_ == 0;
  }

  fs::path shown_;
  int fd_ = -1;
  int error_ = 0;
  uLong crc_ = 0;
  std::uintmax_t bytes_ = 0;
  char buf_[1 << 16];
};

// Writes a new file with `write(stream)` and returns its digest (throws WriteFailed naming `shown`).
template <class Write>
FileDigest WriteNewFileWith(const fs::path& path, const fs::path& shown, Write&& write) {
  DigestingFileBuf buf(path, shown);
  std::ostream os(&buf);
  write(os);
  os.flush();
  return buf.Close();
}

FileDigest WriteNewFile(const fs::path& path, std::string_view content, const fs::path& shown) {
  return WriteNewFileWith(path, shown, [&](std::ostream& os) {
    os.write(content.data(), static_cast<std::streamsize>(content.size()));
  });
}

std::string ManifestJson(const RunOutput& o,
                         const std::vector<std::pair<std::string, FileDigest>>& files) {
  char host[256] = {0};
  ::gethostname(host, sizeof host - 1);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  std::ostringstream os;
  os << "{\n  \"tool\": \"refshape\",\n  \"kind\": \"run\",\n  \"version\": " << JsonString(o.info.tool_version)
     << ",\n  \"git_revision\": " << JsonString(o.info.git_revision) << ",\n  \"seed\": " << o.info.seed
     << ",\n  \"host\": " << JsonString(host) << ",\n  \"created\": " << JsonString(when)
     << ",\n  \"command_line\": " << JsonString(o.info.command_line);
  if (!o.info.inputs.empty()) {
    os << ",\n  \"inputs\": {";
    for (std::size_t i = 0; i < o.info.inputs.size(); ++i) {
      const auto& [role, path] = o.info.inputs[i];
      const FileDigest d = DigestFile(path);  // small files: a scenario, a profile, a URDF, a motion CSV
      char crc[16];
      std::snprintf(crc, sizeof crc, "%08x", static_cast<unsigned>(d.crc32));
      os << (i ? ",\n    " : "\n    ") << JsonString(role) << ": {\"path\": "
         << JsonString(fs::absolute(path).lexically_normal().string()) << ", \"bytes\": " << d.bytes
         << ", \"crc32\": \"" << crc << "\"}";
    }
    os << "\n  }";
  }
  os << ",\n  \"files\": " << ManifestFilesJson(files) << "\n}\n";
  return os.str();
}

}  // namespace

namespace {

// A scalar of scene.yaml: plain when it cannot be read as anything but this text (a name or a path
// of letters, digits and "_./-", starting with a letter, "_" or "/", and none of YAML's words), else
// double-quoted with YAML's escapes, which is valid YAML for any text. yaml-cpp's emitter chose the
// same for these strings but cost ~18k instructions per string (its plain-scalar test is a regular
// expression machine): scene.yaml took 26M instructions, 3 % of a 6 s run.
void PutYamlString(std::string& out, std::string_view s) {
  auto safe_char = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '.' || c == '/' || c == '-';
  };
  bool plain = !s.empty() && ((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z') ||
                              s[0] == '_' || s[0] == '/');
  for (char c : s) plain = plain && safe_char(c);
  if (plain) {
    std::string lower(s);
    for (char& c : lower) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    for (const char* word : {"true", "false", "yes", "no", "on", "off", "y", "n", "null"})
      plain = plain && lower != word;
  }
  if (plain) {
    out += s;
    return;
  }
  out += '"';
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {  // control characters; UTF-8 bytes (>= 0x80) pass as they are
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  out += '"';
}

// A number in io::NumberText's shortest round-trip form (the project's one number formatter), so
// it reads back bit for bit; .inf/.nan as YAML spells them.
void PutYamlNumber(std::string& out, double v) {
  if (std::isnan(v)) {
    out += ".nan";
  } else if (std::isinf(v)) {
    out += v > 0 ? ".inf" : "-.inf";
  } else {
    out += io::NumberText(v);
  }
}

void PutYamlSeq(std::string& out, const double* v, int n) {
  out += '[';
  for (int i = 0; i < n; ++i) {
    if (i > 0) out += ", ";
    PutYamlNumber(out, v[i]);
  }
  out += ']';
}

}  // namespace

std::string SceneYaml(const Scene& scene) {
  // The layout yaml-cpp's emitter gave it (block maps, one flow map per visual), written directly.
  std::string out = "format: refshape-scene-1\nstrategy: ";
  PutYamlString(out, scene.strategy);
  out += "\nsensor_body: ";
  PutYamlString(out, scene.sensor_body >= 0
                         ? scene.bodies.at(static_cast<std::size_t>(scene.sensor_body)).name
                         : std::string());
  out += "\nbodies:";
  if (scene.bodies.empty()) out += " []";
  for (const Body& b : scene.bodies) {
    out += "\n  - name: ";
    PutYamlString(out, b.name);
    out += "\n    visuals:";
    if (b.visuals.empty()) out += " []";
    for (const Visual& v : b.visuals) {
      using T = Visual::Type;
      out += "\n      - {type: ";
      out += VisualTypeName(v.type);
      if (v.type == T::kBox) {
        out += ", size: ";
        PutYamlSeq(out, v.size.data(), 3);
      }
      if (v.type == T::kSphere || v.type == T::kCylinder || v.type == T::kCapsule) {
        out += ", radius: ";
        PutYamlNumber(out, v.radius);
      }
      if (v.type == T::kCylinder || v.type == T::kCapsule) {
        out += ", length: ";
        PutYamlNumber(out, v.length);
      }
      if (v.type == T::kMesh) {
        out += ", file: ";
        PutYamlString(out, v.mesh_file.string());
        out += ", scale: ";
        PutYamlSeq(out, v.mesh_scale.data(), 3);
      }
      const Eigen::Vector3d p = v.X_BV.translation();
      const Eigen::Quaterniond q(v.X_BV.linear());
      const double quat[4] = {q.w(), q.x(), q.y(), q.z()};
      out += ", xyz: ";
      PutYamlSeq(out, p.data(), 3);
      out += ", quat: ";
      PutYamlSeq(out, quat, 4);
      out += ", rgba: ";
      PutYamlSeq(out, v.rgba.data(), 4);
      out += '}';
    }
  }
  out += "\n";
  return out;
}

namespace {

// metrics.json from metric_fields.h's list: one line per field, in its order.
class MetricsJsonVisitor {
 public:
  MetricsJsonVisitor(const RunMetrics& m, const RunInfo& info) : m_(m), info_(info) {}
  template <class M>
  void Text(const char* name, const char*, const char*, M member) { Field(name, JsonString(info_.*member)); }
  template <class M>
  void Seed(const char* name, const char*, const char*, M member) { Field(name, std::to_string(info_.*member)); }
  template <class M>
  void Number(const char* name, const char*, const char*, const char*, M member) { Field(name, Num(m_.*member)); }
  template <class M>
  void Count(const char* name, const char*, const char*, const char*, M member) {
    Field(name, std::to_string(m_.*member));
  }
  template <class M>
  void Force(const char* key, const char*, const char*, M member) {
    const RunMetrics::PeakForce& p = m_.*member;
    const std::string name = std::string("peak_force_") + key;
    Field(name, Num(p.norm));
    std::string axis = "[";
    axis.append(Num(p.axis.x())).append(", ").append(Num(p.axis.y())).append(", ").append(Num(p.axis.z())).append("]");
    Field(name + "_axis", axis);
    Field(name + "_any_axis", Num(p.AnyAxis()));
  }
  template <class M>
  void Iso15066(M member, const IsoTextField& region, const IsoTextField& contact, const IsoPhaseField& first,
                const IsoPhaseField& second, const IsoTextField& pass) {
    const Iso15066Result& r = m_.*member;
    std::string iso = std::string("{\"") + region.name + "\": " + JsonString(r.region) + ", \"" + contact.name +
                      "\": " + JsonString(r.contact);
    for (const IsoPhaseField* f : {&first, &second}) {
      const Iso15066Phase& p = r.*(f->member);
      const std::string k = std::string(", \"") + f->key;
      iso += k + "_force\": " + Num(p.force) + k + "_force_limit\": " + Num(p.force_limit) + k +
             "_force_margin\": " + Num(p.ForceMargin()) + k + "_pressure\": " + Num(p.pressure) + k +
             "_pressure_limit\": " + Num(p.pressure_limit) + k + "_pressure_margin\": " + Num(p.PressureMargin());
    }
    Field("iso15066", iso + ", \"" + pass.name + "\": " + (!r.pass ? "null" : *r.pass ? "true" : "false") + "}");
  }
  template <class M>
  void Timing(const char* name, const char*, const char*, const char*, M member, const char* format) {
    Field(name, Num(info_.*member, format));
  }
  void RealTimeFactor(const char* name, const char*, const char*, const char*) {
    Field(name, Num(info_.wall_time > 0 ? info_.simulated_time / info_.wall_time
                                        : std::numeric_limits<double>::quiet_NaN(),
                    "%.6g"));
  }
  std::string Json() const { return os_.str() + "\n}\n"; }

 private:
  void Field(const std::string& name, const std::string& value) {
    os_ << (first_ ? "{\n" : ",\n") << "  \"" << name << "\": " << value;
    first_ = false;
  }
  const RunMetrics& m_;
  const RunInfo& info_;
  std::ostringstream os_;
  bool first_ = true;
};

}  // namespace

std::string MetricsJson(const RunMetrics& m, const RunInfo& info) {
  MetricsJsonVisitor v(m, info);
  VisitMetricFields(v);
  return v.Json();
}

void WriteTimeseriesCsv(std::ostream& os, const RunRecord& r, int decimation) {
  // The header from the schema (schema.h), which columns.json is written from too; the cells below
  // follow its order (tests/run_folder/schema_test.cc checks each column's values).
  os << TimeseriesHeader(TimeseriesColumns(r.joint_names)) << '\n';
  const std::size_t nj = r.joint_names.size();
  // One row at a time into a buffer, then one write: io::PrintGeneral10 and io::PrintFixed6 print
  // exactly what printf's "%.10g" and "%.6f" print (tested) at a fraction of the cost.
  // A cell takes at most 1 + 17 characters ("-1.234567891e-300"); t in "%.6f" at most 330.
  const std::size_t n_cells = 37 + 3 * nj;  // the "%.10g" cells of a row
  std::vector<char> row(400 + 18 * n_cells);
  // Many cells repeat the row above bit for bit (a static obstacle's 12 columns, the nominal while
  // holding, zero forces without contact): the text of each column's last value is kept and copied,
  // which prints the same bytes as formatting it again (-0 and 0 differ in their bits) at a tenth of
  // the cost. Formatting was ~30 % of a 6 s run's instructions.
  struct LastCell {
    std::uint64_t bits = 0;
    std::uint8_t size = 0;  // 0 = none yet
    char text[23];
  };
  std::vector<LastCell> last(n_cells);
  for (std::size_t i = 0; i < r.ticks.size(); i += static_cast<std::size_t>(decimation)) {
    if ((i & 4095u) == 0) io::ThrowIfStopRequested();  // SIGINT/SIGTERM: stop writing (stop_signal.h)
    const TickSample& k = r.ticks[i];
    char* p = row.data();
    char* const end = row.data() + row.size();
    LastCell* cell = last.data();
    auto put = [&](double v) {
      *p++ = ',';
      std::uint64_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      LastCell& c = *cell++;
      if (c.size != 0 && c.bits == bits) {
        std::memcpy(p, c.text, c.size);
        p += c.size;
        return;
      }
      char* const q = io::PrintGeneral10(p, end, v);
      c.bits = bits;
      c.size = static_cast<std::uint8_t>(q - p);
      std::memcpy(c.text, p, c.size);
      p = q;
    };
    p = io::PrintFixed6(p, end, k.t);
    for (const Eigen::Vector3d* v : {&k.sn, &k.sd, &k.s, &k.f_meas, &k.f_true, &k.f_obstacle})
      for (int a = 0; a < 3; ++a) put((*v)[a]);
    *p++ = ',';
    *p++ = k.detected ? '1' : '0';
    *p++ = ',';
    *p++ = k.contact ? '1' : '0';
    put(k.penetration);
    for (const std::vector<double>* v : {&r.q, &r.q_ref, &r.tau})
      for (std::size_t j = 0; j < nj; ++j) put((*v)[i * nj + j]);
    for (const Eigen::Vector3d* v : {&k.obstacle_position, &k.obstacle_velocity, &k.obstacle_rotation,
                                     &k.obstacle_angular_velocity, &k.shaper_z, &k.shaper_if})
      for (int a = 0; a < 3; ++a) put((*v)[a]);
    REFSHAPE_DEMAND(cell == last.data() + n_cells);  // every cell has its own column's memory
    *p++ = '\n';
    os.write(row.data(), p - row.data());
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

io::OutputRequest RunFolderOutput(std::vector<fs::path> inputs) {
  return {.type = io::OutputType::kFolder,
          .proof = [](const fs::path& dir) { return FolderOwnership(dir, "run"); },
          .inputs = std::move(inputs),
          .create_parents = true,
          .allowed = "a new folder, or an earlier run's folder to replace"};
}

void WriteRunFolder(const fs::path& dir, const RunOutput& o) {
  // The folder is assembled beside its target and swapped into place by io::AtomicFolder, which
  // checks the target first (the ownership rule of io/output_path.h) and again before the swap.
  io::AtomicFolder folder(io::CheckOutput(dir, RunFolderOutput(), /*look_for_writers=*/false));
  const fs::path& tmp = folder.path();
  std::vector<std::pair<std::string, FileDigest>> digests;
  auto put = [&](const char* name, std::string_view content) {
    io::ThrowIfStopRequested();
    digests.emplace_back(name, WriteNewFile(tmp / name, content, dir / name));
  };
  // The time series and the poses are streamed to their files, not assembled in memory first.
  auto stream = [&](const char* name, auto&& write) {
    io::ThrowIfStopRequested();
    digests.emplace_back(name, WriteNewFileWith(tmp / name, dir / name, write));
  };
  stream("timeseries.csv", [&](std::ostream& os) { WriteTimeseriesCsv(os, o.record, o.decimation); });
  put("columns.json", ColumnsJson(TimeseriesColumns(o.record.joint_names)));
  put("metrics.json", MetricsJson(o.metrics, o.info));
  put("scenario.resolved.yaml", o.resolved_scenario_yaml);
  put("scene.yaml", SceneYaml(o.scene));
  stream("poses.bin", [&](std::ostream& os) { WritePosesBin(os, o.poses); });
  // The manifest last: its presence marks a complete folder; it holds every file's size and
  // CRC-32, so that a reader can tell an intact folder from a damaged one.
  put("manifest.json", ManifestJson(o, digests));
  digests.pop_back();
  // What is on disk is what was meant (a file system that lost or cut a write is caught here).
  if (std::string bad = VerifyRunFolder(tmp, RunFolderFiles()); !bad.empty())
    throw std::runtime_error(dir.string() + ": the written folder does not read back intact: " + bad);
  io::ThrowIfStopRequested();
  folder.Commit();
}

}  // namespace refshape::run_folder
