// GlContext on EGL without a surface (EGL_MESA_platform_surfaceless): the replacement for OSMesa on
// Mesa >= 25.1. Built instead of gl_context_osmesa.cc with -DREFSHAPE_GL_BACKEND=egl; the gl* entry
// points then come from libOpenGL (glvnd), so libOSMesa must not be linked into the same program.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdio>
#include <stdexcept>
#include <string>

#include "refshape/render/gl_context.h"

namespace refshape::render {
namespace {

std::string EglError(const char* what) {
  char code[16];
  std::snprintf(code, sizeof(code), "0x%04x", static_cast<unsigned>(eglGetError()));
  return std::string("EGL: ") + what + " (error " + code + ")";
}

class EglContext final : public GlContext {
 public:
  EglContext() {
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_display) throw std::runtime_error("EGL: no eglGetPlatformDisplayEXT");
    display_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0, minor = 0;
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, &major, &minor))
      throw std::runtime_error(EglError("cannot initialise the surfaceless display"));
    if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error(EglError("no desktop OpenGL"));
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                              EGL_NONE};
    // No config: the renderer draws into its own framebuffer objects (EGL_KHR_no_config_context).
    context_ = eglCreateContext(display_, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (context_ == EGL_NO_CONTEXT) {
      eglTerminate(display_);
      throw std::runtime_error(EglError("cannot create an OpenGL 3.3 core context"));
    }
    MakeCurrent();
  }
  ~EglContext() override {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    // The display is shared per process (EGL keeps one per platform): not terminated here, since
    // another Renderer may still use it.
  }
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void MakeCurrent() override {
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw std::runtime_error(EglError("cannot make the context current"));
  }

  std::string Description() const override {
    auto str = [](GLenum name) {
      const GLubyte* s = glGetString(name);
      return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return "EGL surfaceless, " + str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
  }

 private:
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> CreateEglContext() { return std::make_unique<EglContext>(); }

std::unique_ptr<GlContext> CreateOffscreenContext() { return CreateEglContext(); }

}  // namespace refshape::render
