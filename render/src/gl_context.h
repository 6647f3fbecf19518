// render/src/gl_context.h (private) — an offscreen OpenGL 3.3 core context behind a tiny interface,
// so the renderer does not know whether OSMesa or EGL made it. GL entry points are fetched through
// GetProc (OSMesaGetProcAddress / eglGetProcAddress): nothing links libGL or libOpenGL.
//
// One context per thread at a time: OSMesa and EGL share Mesa's dispatch underneath, so a process
// should use one backend per thread (the renderer makes its context current before every frame).
#pragma once

#include <memory>
#include <string>

namespace netcatch::render::detail {

using GlProc = void (*)();

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual void MakeCurrent() = 0;
  virtual GlProc GetProc(const char* name) = 0;
  virtual std::string Backend() const = 0;
};

/// OSMesa core 3.3 context (llvmpipe). Throws std::runtime_error when it cannot be created.
std::unique_ptr<GlContext> MakeOsmesaContext();
/// EGL surfaceless core 3.3 context. Throws std::runtime_error when it cannot be created.
std::unique_ptr<GlContext> MakeEglContext();

}  // namespace netcatch::render::detail
