#include "refshape/run_folder/schema.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "refshape/io/file_read.h"
#include "refshape/io/input_error.h"
#include "refshape/run_folder/manifest.h"
#include "refshape/run_folder/metric_fields.h"

namespace refshape::run_folder {
namespace fs = std::filesystem;

namespace {

using S = ColumnShape;

// The one table. Forces are those exerted BY the environment ON the robot.
constexpr ColumnGroup kGroups[] = {
    {"t", S::kScalar, "s", "",
     "simulated time of the row; everything in a row is at this time (recorded before the tick's "
     "physics step)"},
    {"sn", S::kVector3, "m", "world", "the nominal reference of the controlled point"},
    {"sd", S::kVector3, "m", "world",
     "the reference sent to the controller (shaped by the strategy)"},
    {"s", S::kVector3, "m", "world", "the actual controlled point, from the plant"},
    {"f", S::kVector3, "N", "world",
     "the measured force: the sum over the fingertip sensors of the sensor model's output"},
    {"ft", S::kVector3, "N", "world", "the true force on the sensor links"},
    {"fo", S::kVector3, "N", "world",
     "the true force of the obstacle on the whole robot (any link)"},
    {"latched", S::kScalar, "1", "",
     "1 once the strategy has detected the contact (the shaper's latch), else 0"},
    {"contact", S::kScalar, "1", "", "1 while any robot link touches the obstacle, else 0"},
    {"penetration", S::kScalar, "m", "", "the deepest robot-obstacle penetration"},
    {"q", S::kPerJoint, "rad", "joint", "the joint's position"},
    {"qref", S::kPerJoint, "rad", "joint", "the joint's position reference (from the IK)"},
    {"tau", S::kPerJoint, "N·m", "joint", "the joint torque commanded by the controller"},
    {"obstacle", S::kVector3, "m", "world",
     "the obstacle body's origin (the box's centre, the forearm proxy's centre); nan without an "
     "obstacle"},
    {"obstacle_v", S::kVector3, "m/s", "world",
     "the obstacle body's linear velocity (0 for the static box); nan without an obstacle"},
    {"obstacle_rot", S::kVector3, "rad", "world",
     "the obstacle body's orientation as a rotation vector r (R = exp([r]x), angle <= pi); nan "
     "without an obstacle"},
    {"obstacle_w", S::kVector3, "rad/s", "world",
     "the obstacle body's angular velocity (0 unless the forearm's motion rotates it); nan without an "
     "obstacle"},
    {"z", S::kVector3, "1", "world",
     "the shaper's latch variable z (eq. 5; the switch is complete where z >= delta); nan for another strategy"},
    {"if", S::kVector3, "1", "world",
     "the shaper's switch If(z) (eqs. 6-11: 0 the nominal reference, 1 the compliant one); nan for another strategy"},
};

constexpr const char* kAxes[] = {"_x", "_y", "_z"};

// Metrics as metrics.json holds them, flattened as summary.csv flattens them, in file order: the
// texts of metric_fields.h's one list (definitions: metrics.h and docs/law.md "Metrics").
class SchemaTableVisitor {
 public:
  template <class M>
  void Text(const char* name, const char* label, const char* meaning, M) { Add({name, "", label, meaning}); }
  template <class M>
  void Seed(const char* name, const char* label, const char* meaning, M) { Add({name, "", label, meaning}); }
  template <class M>
  void Number(const char* name, const char* unit, const char* label, const char* meaning, M) {
    Add({name, unit, label, meaning});
  }
  template <class M>
  void Count(const char* name, const char* unit, const char* label, const char* meaning, M) {
    Add({name, unit, label, meaning});
  }
  template <class M>
  void Force(const char* key, const char* what, const char* where, M) {
    for (MetricText& t : ForceFieldTexts(key, what, where)) Add(std::move(t));
  }
  template <class M>
  void Iso15066(M, const IsoTextField& region, const IsoTextField& contact, const IsoPhaseField& first,
                const IsoPhaseField& second, const IsoTextField& pass) {
    for (const IsoTextField* f : {&region, &contact}) Add({std::string("iso15066.") + f->name, f->unit, f->label, f->meaning});
    for (const IsoPhaseField* p : {&first, &second})
      for (MetricText& t : IsoPhaseFieldTexts(p->key, p->phase)) Add(std::move(t));
    Add({std::string("iso15066.") + pass.name, pass.unit, pass.label, pass.meaning});
  }
  template <class M>
  void Timing(const char* name, const char* unit, const char* label, const char* meaning, M, const char*) {
    Add({name, unit, label, meaning});
  }
  void RealTimeFactor(const char* name, const char* unit, const char* label, const char* meaning) {
    Add({name, unit, label, meaning});
  }
  std::vector<MetricText> texts;

 private:
  void Add(MetricText t) { texts.push_back(std::move(t)); }
};

// The table, built once: its texts and the views into them that MetricSchema() hands out.
struct MetricTable {
  std::vector<MetricText> texts;
  std::vector<MetricInfo> infos;
};
const MetricTable& TheMetricTable() {
  static const MetricTable table = [] {
    SchemaTableVisitor v;
    VisitMetricFields(v);
    MetricTable t;
    t.texts = std::move(v.texts);
    for (const MetricText& m : t.texts) t.infos.push_back({m.name, m.unit, m.label, m.meaning});
    return t;
  }();
  return table;
}

std::string JsonField(const char* key, std::string_view value) {
  return std::string("\"") + key + "\": " + JsonString(std::string(value));
}

// Describes one header name by the schema (a folder written before columns.json).
Column Describe(const std::string& name) {
  for (const ColumnGroup& g : kGroups) {
    if (g.shape == S::kScalar && name == g.name)
      return {name, std::string(g.unit), std::string(g.frame), std::string(g.meaning)};
    if (g.shape == S::kVector3)
      for (const char* a : kAxes)
        if (name == std::string(g.name) + a)
          return {name, std::string(g.unit), std::string(g.frame), std::string(g.meaning)};
  }
  for (const ColumnGroup& g : kGroups)
    if (g.shape == S::kPerJoint && name.size() > g.name.size() + 1 &&
        name.compare(0, g.name.size() + 1, std::string(g.name) + "_") == 0)
      return {name, std::string(g.unit), std::string(g.frame), std::string(g.meaning)};
  return {name, "", "", ""};
}

// The first line of timeseries.csv, split at ','.
std::vector<std::string> ReadHeader(const fs::path& csv) {
  std::ifstream in = io::OpenFileForReading(csv);
  if (!in) throw io::InputError({csv.string(), 0}, "cannot be read; allowed: a run folder's timeseries.csv");
  std::string line;
  // A header is a few hundred bytes; a file without a line end in its first MiB is not a CSV.
  constexpr std::size_t kMaxHeaderBytes = 1u << 20;
  for (char c; line.size() <= kMaxHeaderBytes && in.get(c) && c != '\n';) line += c;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty() || line.size() > kMaxHeaderBytes)
    throw io::InputError({csv.string(), 1}, "has no header line; allowed: a run folder's timeseries.csv");
  std::vector<std::string> names;
  std::stringstream ss(line);
  for (std::string name; std::getline(ss, name, ',');) names.push_back(name);
  return names;
}

}  // namespace

std::span<const ColumnGroup> TimeseriesColumnGroups() { return kGroups; }

std::vector<Column> TimeseriesColumns(const std::vector<std::string>& joint_names) {
  std::vector<Column> out;
  for (const ColumnGroup& g : kGroups) {
    auto add = [&](std::string name) {
      out.push_back({std::move(name), std::string(g.unit), std::string(g.frame), std::string(g.meaning)});
    };
    switch (g.shape) {
      case S::kScalar: add(std::string(g.name)); break;
      case S::kVector3:
        for (const char* a : kAxes) add(std::string(g.name) + a);
        break;
      case S::kPerJoint:
        for (const std::string& j : joint_names) add(std::string(g.name) + "_" + j);
        break;
    }
  }
  return out;
}

std::string TimeseriesHeader(const std::vector<Column>& columns) {
  std::string out;
  for (const Column& c : columns) {
    if (!out.empty()) out += ',';
    out += c.name;
  }
  return out;
}

std::string ColumnsJson(const std::vector<Column>& columns) {
  std::string out = "{\n  \"format\": \"refshape-columns-1\",\n  \"file\": \"timeseries.csv\",\n  \"columns\": [";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const Column& c = columns[i];
    out += std::string(i ? "," : "") + "\n    {" + JsonField("name", c.name) + ", " +
           JsonField("unit", c.unit) + ", " + JsonField("frame", c.frame) + ", " +
           JsonField("meaning", c.meaning) + "}";
  }
  return out + "\n  ]\n}\n";
}

std::string TimeseriesSchemaMarkdown() {
  std::string out = "| columns | unit | frame | meaning |\n|---|---|---|---|\n";
  for (const ColumnGroup& g : kGroups) {
    std::string names;
    switch (g.shape) {
      case S::kScalar: names = std::string(g.name); break;
      case S::kVector3:
        for (const char* a : kAxes) {
          if (!names.empty()) names += ',';
          names.append(g.name).append(a);
        }
        break;
      case S::kPerJoint: names = std::string(g.name) + "_<joint>"; break;
    }
    out += "| `" + names + "` | " + (g.unit.empty() ? "-" : std::string(g.unit)) + " | " +
           (g.frame.empty() ? "-" : std::string(g.frame)) + " | " + std::string(g.meaning) + " |\n";
  }
  return out;
}

std::vector<Column> LoadColumns(const fs::path& run_dir) {
  const fs::path csv = run_dir / "timeseries.csv";
  const std::vector<std::string> header = ReadHeader(csv);
  const fs::path json = run_dir / "columns.json";
  std::error_code ec;
  if (!fs::exists(json, ec)) {  // written before columns.json existed: described by the schema
    std::vector<Column> out;
    for (const std::string& name : header) out.push_back(Describe(name));
    return out;
  }
  const std::string f = json.string();
  auto bad = [&](const std::string& why) {
    return io::InputError({f, 0}, why + "; allowed: columns.json as `refshape run` writes it "
                                        "(run_folder/README.md)");
  };
  YAML::Node root;
  try {
    root = YAML::LoadFile(f);  // JSON is YAML (flow style)
  } catch (const YAML::Exception& e) {
    throw bad("is not valid JSON (" + e.msg + ")");
  }
  if (!root.IsMap() || !root["columns"] || !root["columns"].IsSequence())
    throw bad("has no \"columns\" list");
  std::vector<Column> out;
  for (const YAML::Node& c : root["columns"]) {
    auto text = [&](const char* key) {
      if (!c.IsMap() || !c[key] || !c[key].IsScalar())
        throw bad("column " + std::to_string(out.size() + 1) + " has no \"" + key + "\" text");
      return c[key].Scalar();
    };
    out.push_back({text("name"), text("unit"), text("frame"), text("meaning")});
  }
  std::vector<std::string> names;
  for (const Column& c : out) names.push_back(c.name);
  if (names != header) {
    std::size_t i = 0;
    while (i < names.size() && i < header.size() && names[i] == header[i]) ++i;
    throw bad("does not match timeseries.csv's header: column " + std::to_string(i + 1) + " is '" +
              (i < names.size() ? names[i] : "(none)") + "' here and '" +
              (i < header.size() ? header[i] : "(none)") + "' there");
  }
  return out;
}

std::span<const MetricInfo> MetricSchema() { return TheMetricTable().infos; }

const MetricInfo* FindMetric(std::string_view name) {
  for (const MetricInfo& m : MetricSchema())
    if (m.name == name) return &m;
  return nullptr;
}

std::string MetricLabel(std::string_view name) {
  const MetricInfo* m = FindMetric(name);
  if (!m) return std::string(name);
  std::string out(m->label);
  if (!m->unit.empty() && m->unit != "1") out.append(" [").append(m->unit).append("]");
  return out;
}

std::string MetricSchemaJson() {
  std::string out = "{\n  \"format\": \"refshape-metrics-schema-1\",\n  \"metrics\": [";
  const std::span<const MetricInfo> metrics = MetricSchema();
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    const MetricInfo& m = metrics[i];
    out += std::string(i ? "," : "") + "\n    {" + JsonField("name", m.name) + ", " + JsonField("unit", m.unit) +
           ", " + JsonField("label", m.label) + ", " + JsonField("meaning", m.meaning) + "}";
  }
  return out + "\n  ]\n}\n";
}

std::string MetricSchemaMarkdown() {
  std::string out = "| metric | unit | label | meaning |\n|---|---|---|---|\n";
  auto cell = [](std::string_view s) {
    std::string c;
    for (char ch : s) c += ch == '|' ? std::string("\\|") : std::string(1, ch);
    return c;
  };
  for (const MetricInfo& m : MetricSchema())
    out += "| `" + std::string(m.name) + "` | " + (m.unit.empty() ? "-" : std::string(m.unit)) + " | " +
           cell(m.label) + " | " + cell(m.meaning) + " |\n";
  return out;
}

}  // namespace refshape::run_folder
