// GlContext: the one seam between the renderer and the platform's offscreen OpenGL.
//
// The renderer draws into its own framebuffer object and reads it back, so a context only has to
// exist and be current: it needs no window and no default framebuffer of any particular size. That
// is what an EGL surfaceless context (EGL_MESA_platform_surfaceless + FBO) provides too, which will
// replace OSMesa once Debian ships Mesa >= 25.1 (OSMesa was removed there).
//
// A context is current on one thread at a time; create, use and destroy it on the same thread.
#pragma once

#include <memory>
#include <string>

namespace refshape::render {

class GlContext {
 public:
  virtual ~GlContext() = default;
  // Makes the context current on the calling thread.
  virtual void MakeCurrent() = 0;
  // e.g. "OSMesa 22.3.6, llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 core"
  virtual std::string Description() const = 0;
};

// An OpenGL 3.3 core context on OSMesa (llvmpipe). Throws std::runtime_error if it cannot be made.
std::unique_ptr<GlContext> CreateOsMesaContext();

// The default offscreen context of this build (OSMesa today).
std::unique_ptr<GlContext> CreateOffscreenContext();

}  // namespace refshape::render
