// The OSMesa backend. Only this file includes osmesa.h (which drags in the legacy GL/gl.h).
// The context renders into the renderer's own frame buffer object; the OSMesa colour buffer is a
// token 16x16 RGBA buffer that exists only because OSMesaMakeCurrent requires one.
#include <GL/osmesa.h>

#include <stdexcept>
#include <vector>

#include "gl_context.h"

namespace netcatch::render::detail {
namespace {

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : buffer_(16 * 16 * 4) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                           OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextAttribs failed (no GL 3.3 core context)");
    MakeCurrent();
  }
  ~OsmesaContext() override {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);  // release the frame buffer before the context
    OSMesaDestroyContext(ctx_);
  }
  void MakeCurrent() override {
    if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, 16, 16))
      throw std::runtime_error("OSMesaMakeCurrent failed");
  }
  GlProc GetProc(const char* name) override { return reinterpret_cast<GlProc>(OSMesaGetProcAddress(name)); }
  std::string Backend() const override { return "osmesa"; }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<unsigned char> buffer_;
};

}  // namespace

std::unique_ptr<GlContext> MakeOsmesaContext() { return std::make_unique<OsmesaContext>(); }

}  // namespace netcatch::render::detail
