// GlContext on OSMesa. libOSMesa also exports the OpenGL entry points the renderer calls, so render/
// links only it (not libGL); an EGL backend would link libOpenGL + libEGL instead.
#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

#include "refshape/render/gl_context.h"

namespace refshape::render {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                           OSMESA_DEPTH_BITS, 0,
                           OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3,
                           0};
    context_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!context_) throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core context");
    MakeCurrent();
  }
  ~OsMesaContext() override { OSMesaDestroyContext(context_); }
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  void MakeCurrent() override {
    // The renderer draws into its own framebuffer object; this buffer only satisfies OSMesa.
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, kSide, kSide))
      throw std::runtime_error("OSMesa: cannot make the context current");
  }

  std::string Description() const override {
    auto str = [](GLenum name) {
      const GLubyte* s = glGetString(name);
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return "OSMesa, " + str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
  }

 private:
  static constexpr int kSide = 8;
  OSMesaContext context_ = nullptr;
  std::vector<unsigned char> buffer_ = std::vector<unsigned char>(kSide * kSide * 4);
};

}  // namespace

std::unique_ptr<GlContext> CreateOsMesaContext() { return std::make_unique<OsMesaContext>(); }

std::unique_ptr<GlContext> CreateOffscreenContext() { return CreateOsMesaContext(); }

}  // namespace refshape::render
