// The OSMesa backend. Only this file includes osmesa.h (which drags in the legacy GL/gl.h).
// The context renders into the renderer's own frame buffer object; the OSMesa colour buffer is a
// token 16x16 RGBA buffer that exists only because OSMesaMakeCurrent requires one.
//
// libOSMesa is loaded on the first OSMesa context (dlopen), not linked: as a link dependency it is
// loaded and relocated at every start of every program and Python process that links the renderer,
// with libLLVM-15, z3, icu and libxml2 behind it, ~20 ms of CPU per start (~30 ms under ASan;
// measured 2026-12-25 on empty programs linking the renderer's libraries with and without it), and
// the test command starts ~2,000 such processes, few of which draw. Only the four entry points
// below are called by name; every gl* function comes from OSMesaGetProcAddress (gl_api.h), as
// before. RTLD_LOCAL: its gl* exports stay out of the global namespace (nothing of ours links
// libGL; STACK.md). The library is never unloaded (Mesa keeps process-wide state, see
// test/lsan_osmesa.supp).
#include <GL/osmesa.h>
#include <dlfcn.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "gl_context.h"

namespace netcatch::render::detail {
namespace {

// The entry points, resolved once per process (a function-local static: thread-safe, and retried
// on the next context when loading threw).
struct OsmesaApi {
  decltype(&OSMesaCreateContextAttribs) create_context_attribs = nullptr;
  decltype(&OSMesaDestroyContext) destroy_context = nullptr;
  decltype(&OSMesaMakeCurrent) make_current = nullptr;
  decltype(&OSMesaGetProcAddress) get_proc_address = nullptr;
};

template <typename F>
void ResolveEntry(void* lib, const char* name, F& f) {
  f = reinterpret_cast<F>(dlsym(lib, name));
  if (!f) throw std::runtime_error(std::string("libOSMesa has no ") + name);
}

OsmesaApi LoadOsmesa() {
  // The library's run-time name (its SONAME, from the build's libOSMesa), then the file the build
  // linked against (render/CMakeLists.txt).
  void* lib = nullptr;
  std::string tried;
  for (const char* name : {NETCATCH_OSMESA_SONAME, NETCATCH_OSMESA_FILE}) {
    lib = dlopen(name, RTLD_NOW | RTLD_LOCAL);
    if (lib) break;
    const char* err = dlerror();
    tried += std::string(tried.empty() ? "" : "; ") + (err ? err : name);
  }
  if (!lib) throw std::runtime_error("cannot load libOSMesa (" + tried + ")");
  OsmesaApi api;
  ResolveEntry(lib, "OSMesaCreateContextAttribs", api.create_context_attribs);
  ResolveEntry(lib, "OSMesaDestroyContext", api.destroy_context);
  ResolveEntry(lib, "OSMesaMakeCurrent", api.make_current);
  ResolveEntry(lib, "OSMesaGetProcAddress", api.get_proc_address);
  return api;
}

const OsmesaApi& Osmesa() {
  static const OsmesaApi api = LoadOsmesa();
  return api;
}

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : api_(Osmesa()), buffer_(16 * 16 * 4) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = api_.create_context_attribs(attribs, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextAttribs failed (no GL 3.3 core context)");
    MakeCurrent();
  }
  ~OsmesaContext() override {
    api_.make_current(nullptr, nullptr, 0, 0, 0);  // release the frame buffer before the context
    api_.destroy_context(ctx_);
  }
  void MakeCurrent() override {
    if (!api_.make_current(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 16, 16))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  GlProc GetProc(const char* name) override { return reinterpret_cast<GlProc>(api_.get_proc_address(name)); }
  std::string Backend() const override { return "osmesa"; }

 private:
  const OsmesaApi& api_;
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> MakeOsmesaContext() { return std::make_unique<OsmesaContext>(); }

}  // namespace netcatch::render::detail
