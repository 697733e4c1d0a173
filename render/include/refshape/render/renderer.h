// Renderer: draws one frame of a recorded scene into an Image with OpenGL 3.3 core.
//
// Scene: every body's visuals at X_WV = X_WB X_BV (meshes through assimp, box/sphere/cylinder/capsule
// generated), a checkered floor in the plane z = 0 (0.25 m squares), opaque first, then translucent
// visuals (rgba alpha < 1) blended.
// Lighting (per pixel, Blinn-Phong, in the world frame): for each of a key and a fill directional
// light l with colour c_l, colour = albedo (ambient + sum_l c_l max(0, n.l))
// + sum_l c_l k_s max(0, n.h_l)^32 (h_l = (l + v)/|l + v|, k_s = 0.25); no shadows.
// Overlays, drawn on top of the scene (no depth test), unlit:
//   - the nominal reference path sn (blue) and the shaped reference path sd up to now (orange),
//     as polylines in the world frame;
//   - the measured force F_W as an arrow from the sensor body's origin: length |F| * force_scale
//     (m per N), shaft radius min(4 mm, 0.16 |arrow|), head radius min(10 mm, 0.4 |arrow|) and
//     head length min(25 mm, 0.4 |arrow|) (a short arrow is thin, not a disc),
//     colour kArrowColor (a saturated green: no robot material, path or the floor uses it, and it
//     stands apart from the sensor domes).
// Antialiasing: multisampled framebuffer (msaa_samples, 0 = off), resolved before read-back.
//
// Back faces: a mesh file whose surface is closed and consistently wound (every edge shared by
// exactly two triangles in opposite directions; checked when it is loaded, turned outwards if it is
// wound inwards) is drawn with back faces culled; any other file is drawn two-sided. Closed meshes
// with more than RenderStyle::max_mesh_triangles triangles are simplified (quadric edge collapse,
// kept closed) for drawing only; the simulation's meshes are untouched.
//
// One Renderer per thread; it owns its GL context. All OpenGL is in the GL module
// (librefshape_render_gl.so, loaded on the first CreateOffscreenContext(); render/README.md), so a
// program that links refshape::render maps no GL library until it renders. Construction loads and
// uploads every mesh (throws io::InputError for an unreadable mesh, std::runtime_error for a GL
// failure or a missing module); Render() allocates nothing once the output image has the right size.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "refshape/render/camera.h"
#include "refshape/render/gl_context.h"
#include "refshape/render/image.h"
#include "refshape/run_folder/reader.h"
#include "refshape/render/text.h"

namespace refshape::render {

inline constexpr Rgb kArrowColor = {0, 200, 70};
inline constexpr Rgb kNominalPathColor = {40, 120, 255};
inline constexpr Rgb kShapedPathColor = {255, 150, 0};

struct RenderStyle {
  int msaa_samples = 4;       // 0 or 1 = no multisampling
  // Closed mesh files with more triangles are simplified to about this many for drawing (0 = never).
  int max_mesh_triangles = 200;
  double force_scale = 0.02;  // arrow length per newton [m/N] (2 cm per N)
  bool floor = true;
  Eigen::Vector3d background = Eigen::Vector3d(0.80, 0.85, 0.90);  // linear RGB in [0, 1]
};

// What the overlays show in one frame.
struct FrameOverlay {
  bool show_force = false;
  Eigen::Vector3d p_WS = Eigen::Vector3d::Zero();  // arrow tail: sensor body origin [m]
  Eigen::Vector3d F_W = Eigen::Vector3d::Zero();   // measured force on the robot [N]
  int nominal_points = 0;  // how many of the nominal path's points to draw (0 = none)
  int shaped_points = 0;   // how many of the shaped path's points to draw (0 = none)
};

// What the constructor did with the scene's mesh files (distinct file and scale pairs).
struct MeshStats {
  int closed_meshes = 0;      // verified closed: back faces culled
  int open_meshes = 0;        // drawn two-sided
  int simplified_meshes = 0;  // closed and simplified
  int file_triangles = 0;     // triangles as read from the files
};

class Renderer {
 public:
  Renderer(std::unique_ptr<GlContext> context, const run_folder::Scene& scene, int width, int height,
           const RenderStyle& style = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The reference paths (world frame, m) drawn by the overlay; replaces earlier ones.
  void SetPaths(const std::vector<Eigen::Vector3d>& nominal_W,
                const std::vector<Eigen::Vector3d>& shaped_W);

  // Draws the scene with the bodies at X_WB (one per scene body, in scene order) seen by `camera`,
  // then the overlays; reads the frame back into `out` (resized to width x height, rows top down).
  void Render(const std::vector<Eigen::Isometry3d>& X_WB, const Camera& camera,
              const FrameOverlay& overlay, Image* out);

  int width() const;
  int height() const;
  int triangles() const;  // triangles drawn per frame by the scene (without overlays)
  const MeshStats& mesh_stats() const;
  std::string Description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace refshape::render
