// The seam between refshape::render (no GL) and the GL module librefshape_render_gl.so, which
// holds every OpenGL call and the context backend (OSMesa or EGL) and is dlopen'd only by the
// commands that render (render/README.md "Why a module"). Private to render/.
//
// Both sides are compiled from this one header by the same build, so the interface is plain C++
// (std::vector, Eigen, exceptions): the module is never mixed with another build's executable,
// and kGlModuleAbi (checked when it is loaded) catches a stale module left in a folder.
//
// The host prepares everything that needs no GL (meshes loaded, checked for closedness, simplified;
// matrices from the camera), the module only uploads and draws. The module links OSMesa (or
// libOpenGL + libEGL) and the C++ runtime only, nothing of refshape's static libraries, so no
// refshape state (signal flags, temporaries) exists twice in a process.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "mesh.h"
#include "refshape/render/gl_context.h"
#include "refshape/render/image.h"
#include "refshape/render/renderer.h"

namespace refshape::render::internal {

// Bump when anything in this header changes shape.
inline constexpr int kGlModuleAbi = 2;

// The module's file name and its entry point (extern "C", the only exported symbol).
inline constexpr char kGlModuleFile[] = "librefshape_render_gl.so";
inline constexpr char kGlModuleEntry[] = "refshape_render_gl_module";

// One visual to draw: a mesh placed in its body by A_BV = X_BV * diag(scale).
struct DrawItem {
  int body = 0;
  int mesh = 0;
  Eigen::Matrix4d A_BV = Eigen::Matrix4d::Identity();
  Eigen::Matrix3d N_BV = Eigen::Matrix3d::Identity();  // inverse transpose of A_BV's linear part
  Eigen::Vector4f rgba = Eigen::Vector4f::Ones();
  // Back faces culled: the mesh is closed and wound counter-clockwise outwards (generated
  // primitives; files that CheckClosed verified). Otherwise drawn two-sided.
  bool closed = true;
};

// Everything the module uploads once.
struct SceneGeometry {
  std::vector<TriangleMesh> meshes;
  std::vector<DrawItem> opaque, translucent;
  int floor_mesh = -1, arrow_shaft_mesh = -1, arrow_head_mesh = -1;  // indices into meshes
};

// One frame's camera, computed by the host (camera.h).
struct FrameCamera {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();        // world -> camera
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();  // camera -> clip
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();              // [m, world]
};

class FrameBackend {
 public:
  virtual ~FrameBackend() = default;
  virtual void SetPaths(const std::vector<Eigen::Vector3d>& nominal_W,
                        const std::vector<Eigen::Vector3d>& shaped_W) = 0;
  virtual void Render(const std::vector<Eigen::Isometry3d>& X_WB, const FrameCamera& camera,
                      const FrameOverlay& overlay, Image* out) = 0;
  virtual int samples() const = 0;
  virtual std::string Description() const = 0;
};

class GlModule {
 public:
  virtual int Abi() const = 0;
  virtual std::unique_ptr<GlContext> CreateContext() = 0;
  // Takes a context CreateContext made. Throws std::runtime_error on a GL failure.
  virtual std::unique_ptr<FrameBackend> CreateBackend(std::unique_ptr<GlContext> context,
                                                      const SceneGeometry& geometry, int width,
                                                      int height, const RenderStyle& style) = 0;

 protected:
  ~GlModule() = default;  // a static object of the module; never deleted through this
};

using GlModuleEntry = GlModule* (*)();

// Host side: loads the module once per process (thread-safe) and returns it. Looks, in order, at
// $REFSHAPE_GL_MODULE (a file), the folder of /proc/self/exe, and <that folder>/../lib/refshape
// (the build tree and the install layout both put it there). Throws std::runtime_error naming every
// place looked at and dlopen's reason when none loads.
GlModule& LoadGlModule();

}  // namespace refshape::render::internal
