// The OpenGL renderer of a gimbal camera (renderer.h): one GL 3.3 core context (OSMesa or EGL),
// a frame buffer object of the requested size, two programs:
//   background: a screen-space grid; each node casts the ray R_WC K^-1 [x, y, 1]^T of its pixel; above the horizon a sky gradient, the sun and a cloud layer (a tileable fBm texture on
//     the plane z = cloud_altitude), below it the ground plane z = 0 with a tileable field texture
//     and a detail texture, lit by the sun and faded into the horizon haze with distance;
//   mesh: the vehicles, flat-shaded (one normal per face), sun Lambert term + hemispheric ambient.
// The projection maps the optical frame straight to clip space with K (no view-matrix conventions
// to translate) and flips y so that GL row r is image row r: the read-back is already top-down.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include <Eigen/Geometry>

#include "gl_api.h"
#include "gl_context.h"
#include "netcatch/core/mesh.h"
#include "netcatch/core/rng.h"
#include "netcatch/render/renderer.h"

namespace netcatch::render {
namespace {

using detail::GlApi;
using detail::GlContext;

constexpr double kDeg = M_PI / 180.0;

// ---- procedural, tileable textures (deterministic in the seed) -------------------------------
double Lattice(std::uint64_t seed, int ix, int iy) {
  const std::uint64_t h = SplitMix64(seed ^ SplitMix64((static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) |
                                                        static_cast<std::uint32_t>(iy)));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Value noise with period `period` lattice cells over the unit square (u, v in [0, 1)).
double ValueNoise(std::uint64_t seed, double u, double v, int period) {
  const double x = u * period, y = v * period;
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  const double fx = x - ix, fy = y - iy;
  auto w = [](int i, int p) { return ((i % p) + p) % p; };
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = Lattice(seed, w(ix, period), w(iy, period)), b = Lattice(seed, w(ix + 1, period), w(iy, period));
  const double c = Lattice(seed, w(ix, period), w(iy + 1, period)), d = Lattice(seed, w(ix + 1, period), w(iy + 1, period));
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

double Fbm(std::uint64_t seed, double u, double v, int base_period, int octaves) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(seed + 977 * o, u, v, base_period << o);
    norm += amp;
    amp *= 0.5;
  }
  return sum / norm;
}

std::vector<unsigned char> CloudTexture(std::uint64_t seed, int n) {
  std::vector<unsigned char> t(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double f = Fbm(seed, (i + 0.5) / n, (j + 0.5) / n, 4, 6);
      // Stretch the fBm's narrow histogram to [0, 1] around its mean.
      t[static_cast<std::size_t>(j) * n + i] = static_cast<unsigned char>(std::clamp((f - 0.5) * 2.6 + 0.5, 0.0, 1.0) * 255 + 0.5);
    }
  return t;
}

std::vector<unsigned char> GroundTexture(std::uint64_t seed, int n) {
  // Fields: a few crop/grass/soil colours blended by two low-frequency noises, with a fine grain.
  const double palette[4][3] = {{0.30, 0.38, 0.17}, {0.47, 0.44, 0.27}, {0.40, 0.32, 0.23}, {0.19, 0.26, 0.13}};
  std::vector<unsigned char> t(static_cast<std::size_t>(n) * n * 3);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double u = (i + 0.5) / n, v = (j + 0.5) / n;
      const double a = std::clamp((Fbm(seed + 11, u, v, 3, 4) - 0.5) * 3 + 0.5, 0.0, 1.0);
      const double b = std::clamp((Fbm(seed + 23, u, v, 5, 3) - 0.5) * 3 + 0.5, 0.0, 1.0);
      const double grain = 0.9 + 0.2 * ValueNoise(seed + 37, u, v, 256);
      for (int c = 0; c < 3; ++c) {
        const double lo = palette[0][c] + (palette[1][c] - palette[0][c]) * a;
        const double hi = palette[3][c] + (palette[2][c] - palette[3][c]) * a;
        const double col = (lo + (hi - lo) * b) * grain;
        t[(static_cast<std::size_t>(j) * n + i) * 3 + c] = static_cast<unsigned char>(std::clamp(col, 0.0, 1.0) * 255 + 0.5);
      }
    }
  return t;
}

std::vector<unsigned char> DetailTexture(std::uint64_t seed, int n) {
  std::vector<unsigned char> t(static_cast<std::size_t>(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      t[static_cast<std::size_t>(j) * n + i] =
          static_cast<unsigned char>(std::clamp(Fbm(seed + 51, (i + 0.5) / n, (j + 0.5) / n, 8, 4), 0.0, 1.0) * 255 + 0.5);
  return t;
}

// ---- shaders ---------------------------------------------------------------------------------
// The background is shaded per vertex of a screen-space grid (one node every background_cell px)
// and interpolated across the cells: the sky and the distant ground are smooth, and llvmpipe's
// per-fragment cost of a full-screen textured shader (about 20 ms at 640x480 on one core) would
// otherwise dominate the frame. Texture levels of detail are chosen by hand (no derivatives in a
// vertex shader) from the ground or cloud footprint of one cell.
const char* kBackgroundVs = R"(#version 330 core
layout(location = 0) in vec2 aPix;  // OpenCV pixel coordinates of this grid node
uniform vec2 uSize;         // image width, height (px)
uniform mat3 uRay;          // R_WC K^-1: pixel [x, y, 1] -> world ray
uniform vec3 uCam;          // camera centre, world (m)
uniform vec3 uSun;          // unit direction to the sun, world
uniform float uCloudCover;  // [0, 1]
uniform float uCloudAlt;    // m
uniform float uCellAngle;   // rad, angle subtended by one grid cell (cell / fx)
uniform sampler2D uClouds;  // 512^2, one tile = 6000 m
uniform sampler2D uGround;  // 512^2, one tile = 400 m
uniform sampler2D uDetail;  // 256^2, one tile = 16 m
out vec3 vColor;
const vec3 kHorizon = vec3(0.80, 0.85, 0.91);
const vec3 kZenith = vec3(0.27, 0.47, 0.82);
const vec3 kSunColor = vec3(1.0, 0.96, 0.88);
float Lod(float footprint_m, float texels_per_m) { return log2(max(footprint_m * texels_per_m, 1e-6)); }
void main() {
  // Same mapping as the meshes: NDC = 2 (pixel + 0.5) / size - 1, with y not flipped, so GL row r
  // is image row r.
  gl_Position = vec4(2.0 * (aPix + 0.5) / uSize - 1.0, 0.0, 1.0);
  vec3 d = normalize(uRay * vec3(aPix, 1.0));
  vec3 col;
  if (d.z >= 0.0) {
    float e = d.z;
    col = mix(kHorizon, kZenith, pow(e, 0.6));
    float s = max(dot(d, uSun), 0.0);
    col += kSunColor * (0.35 * pow(s, 40.0) + 0.6 * pow(s, 600.0));
    if (s > 0.99999) col = vec3(1.0);  // the sun disc (0.26 deg radius)
    if (e > 1e-4 && uCam.z < uCloudAlt) {
      float t = (uCloudAlt - uCam.z) / e;
      vec2 p = uCam.xy + d.xy * t;
      float n = textureLod(uClouds, p / 6000.0, Lod(t * uCellAngle / max(e, 0.05), 512.0 / 6000.0)).r;
      float c = smoothstep(1.0 - uCloudCover - 0.12, 1.0 - uCloudCover + 0.12, n);
      c *= smoothstep(0.0, 0.12, e);
      vec3 cloud = mix(vec3(0.70, 0.72, 0.76), vec3(0.97, 0.97, 0.98), clamp(1.4 - n, 0.0, 1.0));
      col = mix(col, cloud, c * 0.92);
    }
  } else {
    float t = -uCam.z / d.z;
    vec2 p = uCam.xy + d.xy * t;
    float foot = t * uCellAngle / max(-d.z, 0.05);
    vec3 albedo = textureLod(uGround, p / 400.0, Lod(foot, 512.0 / 400.0)).rgb *
                  (0.8 + 0.4 * textureLod(uDetail, p / 16.0, Lod(foot, 256.0 / 16.0)).r);
    vec3 lit = albedo * (kSunColor * max(uSun.z, 0.0) + vec3(0.45, 0.50, 0.58));
    float fog = 1.0 - exp(-t / 3000.0);
    col = mix(lit, kHorizon, fog);
  }
  vColor = clamp(col, 0.0, 1.0);
})";

const char* kBackgroundFs = R"(#version 330 core
in vec3 vColor;
out vec4 frag;
void main() { frag = vec4(vColor, 1.0); })";

const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 aPos;     // body frame, m
layout(location = 1) in vec3 aNormal;  // body frame
uniform mat4 uMvp;                     // body -> clip
uniform mat3 uRwb;                     // body -> world rotation
flat out vec3 vNormal;
void main() {
  vNormal = uRwb * aNormal;
  gl_Position = uMvp * vec4(aPos, 1.0);
})";

const char* kMeshFs = R"(#version 330 core
uniform vec3 uAlbedo;
uniform vec3 uSun;
flat in vec3 vNormal;
out vec4 frag;
void main() {
  vec3 n = normalize(vNormal);
  vec3 ambient = mix(vec3(0.22, 0.24, 0.20), vec3(0.50, 0.55, 0.62), 0.5 + 0.5 * n.z);
  vec3 col = uAlbedo * (vec3(1.0, 0.96, 0.88) * max(dot(n, uSun), 0.0) + ambient);
  frag = vec4(clamp(col, 0.0, 1.0), 1.0);
})";

TriangleMesh LoadVehicleMesh(const char* key, const std::string& path) {
  try {
    return LoadMesh(ResolveDataPath(path));
  } catch (const ConfigError& e) {
    throw ConfigError(key, path, "a readable mesh file with triangles (" + e.expected() + ")");
  }
}

struct GpuMesh {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
};

class GlRenderer final : public Renderer {
 public:
  explicit GlRenderer(const RenderConfig& cfg, std::unique_ptr<GlContext> ctx) : cfg_(cfg), ctx_(std::move(ctx)) {
    gl_.Load(*ctx_);
    description_ = ctx_->Backend() + ": " + reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER)) + ", " +
                   reinterpret_cast<const char*>(gl_.GetString(GL_VERSION));
    GLint rb = 0, vp[2] = {0, 0};
    gl_.GetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &rb);
    gl_.GetIntegerv(GL_MAX_VIEWPORT_DIMS, vp);
    max_side_ = std::min({rb, vp[0], vp[1]});
    bg_prog_ = Program(kBackgroundVs, kBackgroundFs);
    mesh_prog_ = Program(kMeshVs, kMeshFs);
    const TriangleMesh target = LoadVehicleMesh("render.target_mesh", cfg.target_mesh);
    const TriangleMesh pursuer = LoadVehicleMesh("render.pursuer_mesh", cfg.pursuer_mesh);
    target_vertices_ = target.vertices;
    pursuer_vertices_ = pursuer.vertices;
    target_gpu_ = Upload(target);
    pursuer_gpu_ = Upload(pursuer);
    const std::uint64_t seed = SplitMix64(static_cast<std::uint64_t>(cfg.texture_seed));
    clouds_tex_ = Texture(CloudTexture(seed, 512), 512, 1);
    ground_tex_ = Texture(GroundTexture(seed + 1, 512), 512, 3);
    detail_tex_ = Texture(DetailTexture(seed + 2, 256), 256, 1);
    Check("initialisation");
  }

  ~GlRenderer() override {
    ctx_->MakeCurrent();
    for (GpuMesh* m : {&target_gpu_, &pursuer_gpu_}) {
      gl_.DeleteBuffers(1, &m->vbo);
      gl_.DeleteVertexArrays(1, &m->vao);
    }
    gl_.DeleteVertexArrays(1, &grid_vao_);
    gl_.DeleteBuffers(1, &grid_vbo_);
    gl_.DeleteBuffers(1, &grid_ibo_);
    const GLuint tex[] = {clouds_tex_, ground_tex_, detail_tex_};
    gl_.DeleteTextures(3, tex);
    gl_.DeleteProgram(bg_prog_);
    gl_.DeleteProgram(mesh_prog_);
    FreeFramebuffer();
  }

  int MaxImageSide() const override { return max_side_; }

  Frame Render(const SceneSnapshot& scene, const Intrinsics& K, const CameraPose& cam) override {
    Frame f;
    f.truth = RenderInto(scene, K, cam, f.image);
    return f;
  }

  std::vector<ObjectTruth> RenderInto(const SceneSnapshot& scene, const Intrinsics& K, const CameraPose& cam,
                                      Image& out) override {
    ctx_->MakeCurrent();
    EnsureFramebuffer(K.width, K.height);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.Viewport(0, 0, K.width, K.height);
    gl_.Clear(GL_DEPTH_BUFFER_BIT);

    const Eigen::Vector3d sun(std::cos(cfg_.sun_elevation_deg * kDeg) * std::cos(cfg_.sun_azimuth_deg * kDeg),
                              std::cos(cfg_.sun_elevation_deg * kDeg) * std::sin(cfg_.sun_azimuth_deg * kDeg),
                              std::sin(cfg_.sun_elevation_deg * kDeg));
    // Background pass: no depth.
    gl_.Disable(GL_DEPTH_TEST);
    gl_.DepthMask(GL_FALSE);
    gl_.UseProgram(bg_prog_);
    const Eigen::Matrix3f ray = (cam.R_WC * K.KInverse()).cast<float>();
    gl_.UniformMatrix3fv(gl_.GetUniformLocation(bg_prog_, "uRay"), 1, GL_FALSE, ray.data());
    gl_.Uniform3f(gl_.GetUniformLocation(bg_prog_, "uCam"), float(cam.p_WCam.x()), float(cam.p_WCam.y()),
                  float(cam.p_WCam.z()));
    gl_.Uniform3f(gl_.GetUniformLocation(bg_prog_, "uSun"), float(sun.x()), float(sun.y()), float(sun.z()));
    gl_.Uniform1f(gl_.GetUniformLocation(bg_prog_, "uCloudCover"), float(cfg_.cloud_cover));
    gl_.Uniform1f(gl_.GetUniformLocation(bg_prog_, "uCloudAlt"), float(cfg_.cloud_altitude));
    gl_.Uniform2f(gl_.GetUniformLocation(bg_prog_, "uSize"), float(K.width), float(K.height));
    gl_.Uniform1f(gl_.GetUniformLocation(bg_prog_, "uCellAngle"), float(cfg_.background_cell / K.fx));
    const GLuint tex[] = {clouds_tex_, ground_tex_, detail_tex_};
    const char* names[] = {"uClouds", "uGround", "uDetail"};
    for (int i = 0; i < 3; ++i) {
      gl_.ActiveTexture(GL_TEXTURE0 + i);
      gl_.BindTexture(GL_TEXTURE_2D, tex[i]);
      gl_.Uniform1i(gl_.GetUniformLocation(bg_prog_, names[i]), i);
    }
    gl_.BindVertexArray(grid_vao_);
    gl_.DrawElements(GL_TRIANGLES, grid_count_, GL_UNSIGNED_INT, nullptr);

    // Vehicles.
    gl_.Enable(GL_DEPTH_TEST);
    gl_.DepthMask(GL_TRUE);
    gl_.DepthFunc(GL_LESS);
    gl_.UseProgram(mesh_prog_);
    gl_.Uniform3f(gl_.GetUniformLocation(mesh_prog_, "uSun"), float(sun.x()), float(sun.y()), float(sun.z()));
    const Eigen::Matrix4d P = Projection(K);
    auto draw = [&](const BodyPose& b, const GpuMesh& m, const Vec3d& albedo) {
      Eigen::Matrix4d MV = Eigen::Matrix4d::Identity();
      MV.topLeftCorner<3, 3>() = cam.R_WC.transpose() * b.R_WB;
      MV.topRightCorner<3, 1>() = cam.R_WC.transpose() * (b.p_W - cam.p_WCam);  // camera-relative in double
      const Eigen::Matrix4f mvp = (P * MV).cast<float>();
      const Eigen::Matrix3f rwb = b.R_WB.cast<float>();
      gl_.UniformMatrix4fv(gl_.GetUniformLocation(mesh_prog_, "uMvp"), 1, GL_FALSE, mvp.data());
      gl_.UniformMatrix3fv(gl_.GetUniformLocation(mesh_prog_, "uRwb"), 1, GL_FALSE, rwb.data());
      gl_.Uniform3f(gl_.GetUniformLocation(mesh_prog_, "uAlbedo"), float(albedo[0]), float(albedo[1]), float(albedo[2]));
      gl_.BindVertexArray(m.vao);
      gl_.DrawArrays(GL_TRIANGLES, 0, m.count);
    };
    draw(scene.target, target_gpu_, cfg_.target_color);
    for (std::size_t j = 0; j < scene.pursuers.size(); ++j)
      if (static_cast<int>(j) != scene.observer) draw(scene.pursuers[j], pursuer_gpu_, cfg_.pursuer_color);

    out.width = K.width;
    out.height = K.height;
    out.rgb.resize(static_cast<std::size_t>(K.width) * K.height * 3);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.ReadPixels(0, 0, K.width, K.height, GL_RGB, GL_UNSIGNED_BYTE, out.rgb.data());
    Check("render");
    return GroundTruthBoxes(K, cam, scene, target_vertices_, pursuer_vertices_, cfg_.near);
  }

  std::string Description() const override { return description_; }

 private:
  // Optical frame -> clip space from K, y flipped so that GL row r is image row r (see top).
  Eigen::Matrix4d Projection(const Intrinsics& K) const {
    const double n = cfg_.near, f = cfg_.far, W = K.width, H = K.height;
    Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
    P(0, 0) = 2 * K.fx / W;
    P(0, 2) = 2 * (K.cx + 0.5) / W - 1;
    P(1, 1) = 2 * K.fy / H;
    P(1, 2) = 2 * (K.cy + 0.5) / H - 1;
    P(2, 2) = (f + n) / (f - n);
    P(2, 3) = -2 * f * n / (f - n);
    P(3, 2) = 1;
    return P;
  }

  void Check(const char* where) {
    const GLenum e = gl_.GetError();
    if (e != GL_NO_ERROR) throw std::runtime_error(std::string("GL error 0x") + std::to_string(e) + " in " + where);
  }

  GLuint Shader(GLenum type, const char* src) {
    const GLuint s = gl_.CreateShader(type);
    gl_.ShaderSource(s, 1, &src, nullptr);
    gl_.CompileShader(s);
    GLint ok = 0;
    gl_.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      gl_.GetShaderInfoLog(s, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("shader compile: ") + log);
    }
    return s;
  }

  GLuint Program(const char* vs, const char* fs) {
    const GLuint v = Shader(GL_VERTEX_SHADER, vs), f = Shader(GL_FRAGMENT_SHADER, fs);
    const GLuint p = gl_.CreateProgram();
    gl_.AttachShader(p, v);
    gl_.AttachShader(p, f);
    gl_.LinkProgram(p);
    gl_.DeleteShader(v);
    gl_.DeleteShader(f);
    GLint ok = 0;
    gl_.GetProgramiv(p, GL_LINK_STATUS, &ok);
    if (!ok) {
      char log[2048] = {0};
      gl_.GetProgramInfoLog(p, sizeof log, nullptr, log);
      throw std::runtime_error(std::string("program link: ") + log);
    }
    return p;
  }

  // Triangle soup with one normal per face (flat shading without a geometry shader).
  GpuMesh Upload(const TriangleMesh& mesh) {
    std::vector<float> buf;
    buf.reserve(mesh.triangles.size() * 18);
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d& a = mesh.vertices[t[0]];
      const Eigen::Vector3d& b = mesh.vertices[t[1]];
      const Eigen::Vector3d& c = mesh.vertices[t[2]];
      Eigen::Vector3d n = (b - a).cross(c - a);
      if (n.norm() > 0) n.normalize();
      for (const Eigen::Vector3d* v : {&a, &b, &c})
        for (double x : {v->x(), v->y(), v->z(), n.x(), n.y(), n.z()}) buf.push_back(static_cast<float>(x));
    }
    GpuMesh m;
    m.count = static_cast<GLsizei>(mesh.triangles.size() * 3);
    gl_.GenVertexArrays(1, &m.vao);
    gl_.BindVertexArray(m.vao);
    gl_.GenBuffers(1, &m.vbo);
    gl_.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
    gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(float)), buf.data(), GL_STATIC_DRAW);
    gl_.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    gl_.EnableVertexAttribArray(0);
    gl_.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
    gl_.EnableVertexAttribArray(1);
    gl_.BindVertexArray(0);
    return m;
  }

  GLuint Texture(const std::vector<unsigned char>& data, int n, int channels) {
    GLuint t = 0;
    gl_.GenTextures(1, &t);
    gl_.BindTexture(GL_TEXTURE_2D, t);
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    const GLenum fmt = channels == 3 ? GL_RGB : GL_RED;
    gl_.TexImage2D(GL_TEXTURE_2D, 0, channels == 3 ? GL_RGB8 : GL_R8, n, n, 0, fmt, GL_UNSIGNED_BYTE, data.data());
    gl_.GenerateMipmap(GL_TEXTURE_2D);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    return t;
  }

  void EnsureFramebuffer(int w, int h) {
    if (fbo_ && w == fb_w_ && h == fb_h_) return;
    FreeFramebuffer();
    gl_.GenFramebuffers(1, &fbo_);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl_.GenRenderbuffers(1, &color_rb_);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, color_rb_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb_);
    gl_.GenRenderbuffers(1, &depth_rb_);
    gl_.BindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
    gl_.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    gl_.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
    if (gl_.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("GL frame buffer incomplete at " + std::to_string(w) + "x" + std::to_string(h));
    fb_w_ = w;
    fb_h_ = h;
    MakeGrid(w, h);
  }

  // Background grid: nodes every background_cell px from -0.5 to size - 0.5 (the image edges).
  void MakeGrid(int w, int h) {
    const int cell = cfg_.background_cell;
    const int nx = (w + cell - 1) / cell + 1, ny = (h + cell - 1) / cell + 1;
    std::vector<float> nodes;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        nodes.push_back(std::min(-0.5f + i * cell, w - 0.5f));
        nodes.push_back(std::min(-0.5f + j * cell, h - 0.5f));
      }
    std::vector<GLuint> idx;
    for (int j = 0; j + 1 < ny; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const GLuint a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
        for (GLuint k : {a, b, d, a, d, c}) idx.push_back(k);
      }
    if (!grid_vao_) {
      gl_.GenVertexArrays(1, &grid_vao_);
      gl_.GenBuffers(1, &grid_vbo_);
      gl_.GenBuffers(1, &grid_ibo_);
    }
    gl_.BindVertexArray(grid_vao_);
    gl_.BindBuffer(GL_ARRAY_BUFFER, grid_vbo_);
    gl_.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(nodes.size() * sizeof(float)), nodes.data(), GL_STATIC_DRAW);
    gl_.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    gl_.EnableVertexAttribArray(0);
    gl_.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, grid_ibo_);
    gl_.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(GLuint)), idx.data(), GL_STATIC_DRAW);
    gl_.BindVertexArray(0);
    grid_count_ = static_cast<GLsizei>(idx.size());
  }

  void FreeFramebuffer() {
    if (!fbo_) return;
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteRenderbuffers(1, &color_rb_);
    gl_.DeleteRenderbuffers(1, &depth_rb_);
    fbo_ = color_rb_ = depth_rb_ = 0;
  }

  RenderConfig cfg_;
  std::unique_ptr<GlContext> ctx_;
  GlApi gl_;
  std::string description_;
  GLuint bg_prog_ = 0, mesh_prog_ = 0, grid_vao_ = 0, grid_vbo_ = 0, grid_ibo_ = 0;
  GLsizei grid_count_ = 0;
  GLuint clouds_tex_ = 0, ground_tex_ = 0, detail_tex_ = 0;
  GLuint fbo_ = 0, color_rb_ = 0, depth_rb_ = 0;
  int fb_w_ = 0, fb_h_ = 0;
  int max_side_ = 0;  // px, MaxImageSide()
  GpuMesh target_gpu_, pursuer_gpu_;
  std::vector<Eigen::Vector3d> target_vertices_, pursuer_vertices_;
};

}  // namespace

void CheckImageSize(const Renderer& r, const CameraConfig& camera, const std::string& prefix) {
  const int max = r.MaxImageSide();
  for (const auto& [key, v] : {std::pair{"width", camera.width}, std::pair{"height", camera.height}})
    if (v > max)
      throw ConfigError(JoinKey(prefix, key), std::to_string(v),
                        "must be <= " + std::to_string(max) + " px, the largest image this OpenGL context draws (" +
                            r.Description() + ": GL_MAX_RENDERBUFFER_SIZE / GL_MAX_VIEWPORT_DIMS)");
}

std::unique_ptr<Renderer> MakeRenderer(const RenderConfig& cfg) {
  std::unique_ptr<detail::GlContext> ctx;
  try {
    ctx = cfg.backend == "egl" ? detail::MakeEglContext() : detail::MakeOsmesaContext();
  } catch (const std::runtime_error& e) {
    throw ConfigError("render.backend", cfg.backend, std::string("a working GL 3.3 context (") + e.what() + ")");
  }
  return std::make_unique<GlRenderer>(cfg, std::move(ctx));
}

}  // namespace netcatch::render
