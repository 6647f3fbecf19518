// The EGL surfaceless backend (EGL_MESA_platform_surfaceless): a GL 3.3 core context with no
// surface at all; the renderer draws into its own frame buffer object. Only libEGL is linked;
// gl* entry points come from eglGetProcAddress (EGL_KHR_get_all_proc_addresses).
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <stdexcept>
#include <string>

#include "gl_context.h"

namespace netcatch::render::detail {
namespace {

class EglContext final : public GlContext {
 public:
  EglContext() {
    auto get_platform_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (!get_platform_display) throw std::runtime_error("EGL: eglGetPlatformDisplayEXT is not available");
    dpy_ = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (dpy_ == EGL_NO_DISPLAY) throw std::runtime_error("EGL: no surfaceless display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(dpy_, &major, &minor)) throw std::runtime_error("EGL: eglInitialize failed");
    // EGL_SURFACE_TYPE defaults to EGL_WINDOW_BIT, which a surfaceless display has none of.
    const EGLint cfg_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig cfg = nullptr;
    EGLint n = 0;
    if (!eglChooseConfig(dpy_, cfg_attribs, &cfg, 1, &n) || n < 1)
      throw std::runtime_error("EGL: no config with EGL_OPENGL_BIT");
    if (!eglBindAPI(EGL_OPENGL_API)) throw std::runtime_error("EGL: eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                  EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    ctx_ = eglCreateContext(dpy_, cfg, EGL_NO_CONTEXT, ctx_attribs);
    if (ctx_ == EGL_NO_CONTEXT) throw std::runtime_error("EGL: eglCreateContext (GL 3.3 core) failed");
    MakeCurrent();
  }
  // The display is not terminated: eglGetPlatformDisplay returns the same display to every
  // renderer of the process, and eglTerminate would pull it from under the others.
  ~EglContext() override {
    eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(dpy_, ctx_);
  }
  void MakeCurrent() override {
    if (!eglMakeCurrent(dpy_, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx_))
      throw std::runtime_error("EGL: eglMakeCurrent (surfaceless) failed");
  }
  GlProc GetProc(const char* name) override { return reinterpret_cast<GlProc>(eglGetProcAddress(name)); }
  std::string Backend() const override { return "egl"; }

 private:
  EGLDisplay dpy_ = EGL_NO_DISPLAY;
  EGLContext ctx_ = EGL_NO_CONTEXT;
};

}  // namespace

std::unique_ptr<GlContext> MakeEglContext() { return std::make_unique<EglContext>(); }

}  // namespace netcatch::render::detail
