// Rendering properties checked on pixels: where a body lands, and how the force arrow grows.
#include "refshape/render/renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>

#include <unistd.h>

#include "common/hostile_meshes.h"
#include "refshape/io/input_error.h"

namespace refshape::render {
namespace {

constexpr int kW = 320, kH = 240;

bool IsRed(const std::uint8_t* p) { return p[0] > 60 && p[0] > p[1] + 50 && p[0] > p[2] + 50; }
// kArrowColor (0, 200, 70), unlit: saturated green, which no lit grey, orange or blue surface reaches.
bool IsArrow(const std::uint8_t* p) { return p[1] > 150 && p[0] < 90 && p[2] < 130; }

struct Blob {
  int count = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
};

template <typename Pred>
Blob Find(const Image& img, Pred pred) {
  Blob b;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (pred(img.Pixel(x, y))) {
        ++b.count;
        b.centroid += Eigen::Vector2d(x + 0.5, y + 0.5);
      }
  if (b.count) b.centroid /= b.count;
  return b;
}

run_folder::Scene OneSphere(double radius) {
  run_folder::Scene s;
  s.strategy = "none";
  run_folder::Body b;
  b.name = "ball";
  run_folder::Visual v;
  v.type = run_folder::Visual::Type::kSphere;
  v.radius = radius;
  v.rgba = {1.0, 0.0, 0.0, 1.0};
  b.visuals.push_back(v);
  s.bodies.push_back(b);
  s.sensor_body = 0;
  return s;
}

Camera TestCamera() {
  Camera c;
  c.eye = {1.6, -1.1, 1.3};
  c.target = {0.0, 0.0, 0.45};
  c.fov_y = 40.0 * 3.14159265358979323846 / 180.0;
  return c;
}

Eigen::Isometry3d At(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

class RendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    RenderStyle style;
    style.msaa_samples = 4;
    renderer_ = std::make_unique<Renderer>(CreateOffscreenContext(), OneSphere(kRadius), kW, kH, style);
  }
  static constexpr double kRadius = 0.04;
  std::unique_ptr<Renderer> renderer_;
};

TEST_F(RendererTest, BodyPixelsSitWhereTheCameraProjectsTheBodyCentre) {
  const Camera cam = TestCamera();
  Image img;
  // Several poses: the red blob's centroid must follow the projected centre to within a pixel, and
  // its area must match the projected disc (radius ~ r f H / (2 depth)).
  for (const Eigen::Vector3d& p :
       {Eigen::Vector3d(0, 0, 0.45), Eigen::Vector3d(0.3, -0.2, 0.6), Eigen::Vector3d(-0.4, 0.35, 0.2)}) {
    renderer_->Render({At(p)}, cam, FrameOverlay{}, &img);
    ASSERT_EQ(img.width, kW);
    ASSERT_EQ(img.height, kH);
    const PixelProjection proj = ProjectToPixel(cam, kW, kH, p);
    ASSERT_TRUE(proj.visible);
    const Blob red = Find(img, IsRed);
    const double depth = (p - cam.eye).dot((cam.target - cam.eye).normalized());
    const double f_px = 0.5 * kH / std::tan(0.5 * cam.fov_y);
    const double disc = 3.14159265358979323846 * std::pow(kRadius * f_px / depth, 2);
    EXPECT_NEAR(red.centroid.x(), proj.uv.x(), 1.0) << p.transpose();
    EXPECT_NEAR(red.centroid.y(), proj.uv.y(), 1.0) << p.transpose();
    EXPECT_NEAR(red.count, disc, 0.12 * disc) << p.transpose();
    // The pixel at the projected centre itself is red; one 3 radii to the side is not.
    EXPECT_TRUE(IsRed(img.Pixel(static_cast<int>(proj.uv.x()), static_cast<int>(proj.uv.y()))));
    const int off = static_cast<int>(proj.uv.x() + 3 * std::sqrt(disc / 3.14159));
    if (off < kW) {
      EXPECT_FALSE(IsRed(img.Pixel(off, static_cast<int>(proj.uv.y()))));
    }
  }
}

TEST_F(RendererTest, SamePoseGivesTheSameImage) {
  const Camera cam = TestCamera();
  Image a, b;
  renderer_->Render({At({0.1, 0.0, 0.45})}, cam, FrameOverlay{}, &a);
  renderer_->Render({At({-0.2, 0.1, 0.3})}, cam, FrameOverlay{}, &b);
  EXPECT_NE(a.rgba, b.rgba);
  renderer_->Render({At({0.1, 0.0, 0.45})}, cam, FrameOverlay{}, &b);
  EXPECT_EQ(a.rgba, b.rgba);  // reproducible frames: same recording, same video
}

TEST_F(RendererTest, LightingShowsShape) {
  // A lit sphere is not flat: its red channel varies strongly across the disc.
  const Camera cam = TestCamera();
  Image img;
  renderer_->Render({At({0, 0, 0.45})}, cam, FrameOverlay{}, &img);
  int lo = 255, hi = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (IsRed(img.Pixel(x, y))) {
        lo = std::min<int>(lo, img.Pixel(x, y)[0]);
        hi = std::max<int>(hi, img.Pixel(x, y)[0]);
      }
  EXPECT_GT(hi - lo, 80);
}

TEST_F(RendererTest, ForceArrowGrowsWithTheForceAndPointsAlongIt) {
  const Eigen::Vector3d p(0, 0, 0.45);
  Camera cam;  // about 0.5 m away, as the closeup preset would be
  cam.eye = p + Eigen::Vector3d(0.40, -0.25, 0.20);
  cam.target = p + Eigen::Vector3d(0.0, 0.05, 0.0);
  Image img;
  auto arrow_pixels = [&](const Eigen::Vector3d& F) {
    FrameOverlay o;
    o.show_force = true;
    o.p_WS = p;
    o.F_W = F;
    renderer_->Render({At(p)}, cam, o, &img);
    return Find(img, IsArrow);
  };
  const Eigen::Vector3d dir = Eigen::Vector3d(0.0, 1.0, 0.3).normalized();
  const Blob none = arrow_pixels(Eigen::Vector3d::Zero());
  const Blob small = arrow_pixels(2.0 * dir);   // 4 cm at 2 cm/N
  const Blob large = arrow_pixels(6.0 * dir);   // 12 cm
  EXPECT_EQ(none.count, 0);
  EXPECT_GT(small.count, 20);
  EXPECT_GT(large.count, 2.0 * small.count);
  // The arrow's tip region projects where p + F * scale says.
  const PixelProjection tip = ProjectToPixel(cam, kW, kH, p + 6.0 * 0.02 * 0.8 * dir);
  arrow_pixels(6.0 * dir);
  EXPECT_TRUE(IsArrow(img.Pixel(static_cast<int>(tip.uv.x()), static_cast<int>(tip.uv.y()))));
  // Its centroid moves along the projected force direction.
  const Eigen::Vector2d along = ProjectToPixel(cam, kW, kH, p + 0.1 * dir).uv -
                                ProjectToPixel(cam, kW, kH, p).uv;
  EXPECT_GT((large.centroid - small.centroid).dot(along.normalized()), 3.0);
}

TEST_F(RendererTest, PathsAreDrawnInTheirColours) {
  const Camera cam = TestCamera();
  std::vector<Eigen::Vector3d> nominal, shaped;
  for (int i = 0; i <= 50; ++i) {
    nominal.emplace_back(0.0, -0.3 + 0.012 * i, 0.2);
    shaped.emplace_back(0.0, -0.3 + 0.012 * i, 0.7);
  }
  renderer_->SetPaths(nominal, shaped);
  Image img;
  FrameOverlay o;
  o.nominal_points = 51;
  o.shaped_points = 0;
  renderer_->Render({At({0.5, 0.5, 0.45})}, cam, o, &img);
  auto near_color = [](const Rgb& c) {
    return [c](const std::uint8_t* p) {
      return std::abs(p[0] - c[0]) < 40 && std::abs(p[1] - c[1]) < 40 && std::abs(p[2] - c[2]) < 40;
    };
  };
  const Blob blue = Find(img, near_color(kNominalPathColor));
  EXPECT_GT(blue.count, 30);
  EXPECT_EQ(Find(img, near_color(kShapedPathColor)).count, 0);
  o.shaped_points = 51;
  renderer_->Render({At({0.5, 0.5, 0.45})}, cam, o, &img);
  const Blob orange = Find(img, near_color(kShapedPathColor));
  EXPECT_GT(orange.count, 30);
  // The shaped path (z = 0.7) is drawn above the nominal one (z = 0.2) in the image.
  EXPECT_LT(orange.centroid.y(), blue.centroid.y() - 20);
}

// The floor keeps its checker (two shades 0.82 : 1 of one albedo, 0.25 m squares) now that it has a
// program of its own: straight down at z = 0 the squares' shades alternate.
TEST(RendererFloor, TheFloorIsCheckered) {
  run_folder::Scene empty;
  empty.strategy = "none";
  empty.sensor_body = -1;
  Renderer r(CreateOffscreenContext(), empty, kW, kH, RenderStyle{});
  Camera top;
  top.eye = {0.125, 0.125, 2.0};  // above a square's centre
  top.target = {0.125, 0.125, 0.0};
  top.up = {1.0, 0.0, 0.0};
  top.fov_y = 30.0 * 3.14159265358979323846 / 180.0;
  Image img;
  r.Render({}, top, FrameOverlay{}, &img);
  // Pixels at the centres of the square under the eye and of its neighbour along world +y.
  const PixelProjection a = ProjectToPixel(top, kW, kH, {0.125, 0.125, 0.0});
  const PixelProjection b = ProjectToPixel(top, kW, kH, {0.125, 0.375, 0.0});
  ASSERT_TRUE(a.visible && b.visible);
  const std::uint8_t* pa = img.Pixel(static_cast<int>(a.uv.x()), static_cast<int>(a.uv.y()));
  const std::uint8_t* pb = img.Pixel(static_cast<int>(b.uv.x()), static_cast<int>(b.uv.y()));
  const double ratio = static_cast<double>(std::min(pa[0], pb[0])) / std::max(pa[0], pb[0]);
  EXPECT_NEAR(ratio, 0.82, 0.03) << int(pa[0]) << " " << int(pb[0]);
}

// Visual meshes go through the same pre-check as collision meshes (io/mesh_file.h): a hostile
// file in a run folder's scene is one InputError naming it, never an importer crash.
TEST(RendererMeshes, AHostileVisualMeshIsAnInputErrorNamingIt) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("refshape_render_meshes_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto scene_with = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    run_folder::Scene s = OneSphere(0.04);
    run_folder::Visual v;
    v.type = run_folder::Visual::Type::kMesh;
    v.mesh_file = dir / name;
    v.rgba = {0.0, 0.0, 1.0, 1.0};
    s.bodies[0].visuals.push_back(v);
    return s;
  };
  EXPECT_NO_THROW(
      Renderer(CreateOffscreenContext(), scene_with("tet.stl", testing::AsciiStl()), kW, kH));
  EXPECT_NO_THROW(
      Renderer(CreateOffscreenContext(), scene_with("tet.obj", testing::ObjTetrahedron()), kW, kH));
  for (const auto& [name, bytes, must] :
       {std::tuple<std::string, std::string, std::string>{
            "wrap.stl", testing::StlWithWrappingFacetCount(), "header declares 2147483649 facets"},
        {"deep.dae", testing::Collada(3, 1, 200000), "is COLLADA"},
        {"ply.stl", testing::PlyTriangle(), "is not an STL"}}) {
    try {
      Renderer r(CreateOffscreenContext(), scene_with(name, bytes), kW, kH);
      ADD_FAILURE() << name << " was rendered";
    } catch (const io::InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / name).string() + ": "), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(must), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace refshape::render
