// netcatch_make_meshes — writes the vehicle meshes shipped in data/meshes/:
//
//   target_mavic.obj   DJI Mavic-class quadrotor (the target)
//   pursuer_m300.obj   DJI M300-class quadrotor (a pursuer)
//
// usage: netcatch_make_meshes <output_dir>        (regenerate: netcatch_make_meshes data/meshes)
//
// Each vehicle is a union of simple primitives (boxes and cylinders), each primitive its own closed,
// outward-oriented triangle shell; shells may overlap (an arm runs into the body) but never share a
// vertex, so every edge belongs to exactly two triangles of one shell. No randomness: every
// coordinate is computed from the constants below and rounded to 1 micrometre, and WriteObj prints
// the shortest decimal that reads back to the same double, so the files are byte-for-byte
// reproducible.
//
// Frame: body FLU (x forward, y left, z up), metres, origin at the centre of mass, taken as the
// centre of the body box (the battery and electronics dominate the mass). The dimensions and their
// sources are in data/meshes/README.md.
#include <array>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

#include <Eigen/Geometry>

#include "netcatch/core/mesh.h"

namespace {

using netcatch::TriangleMesh;
using Eigen::Vector3d;

constexpr double kPerMetre = 1e6;  // 1/m: every coordinate is rounded to 1 micrometre

/// Appends a box: centre c, orthonormal right-handed axes (e0, e1, e2), half-extents h (m).
void AddBox(TriangleMesh& m, const Vector3d& c, const Vector3d& e0, const Vector3d& e1, const Vector3d& e2,
            const Vector3d& h) {
  const int base = static_cast<int>(m.vertices.size());
  // Corner i has sign + along e0 if bit 0 is set, along e1 if bit 1, along e2 if bit 2.
  for (int i = 0; i < 8; ++i) {
    const double s0 = (i & 1) ? 1 : -1, s1 = (i & 2) ? 1 : -1, s2 = (i & 4) ? 1 : -1;
    m.vertices.push_back(c + s0 * h[0] * e0 + s1 * h[1] * e1 + s2 * h[2] * e2);
  }
  // Faces counter-clockwise seen from outside: -e2, +e2, -e1, +e1, -e0, +e0.
  static constexpr int kQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : kQuads) {
    m.triangles.push_back({base + q[0], base + q[1], base + q[2]});
    m.triangles.push_back({base + q[0], base + q[2], base + q[3]});
  }
}

/// Appends an axis-aligned box with centre c and half-extents h (m).
void AddBox(TriangleMesh& m, const Vector3d& c, const Vector3d& h) {
  AddBox(m, c, Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ(), h);
}

/// Appends a horizontal box from point a to point b (same z): half-width hw across, half-height
/// hh vertically (m). Used for the Mavic's flat arms.
void AddBeam(TriangleMesh& m, const Vector3d& a, const Vector3d& b, double hw, double hh) {
  const Vector3d e0 = (b - a).normalized();
  const Vector3d e2 = Vector3d::UnitZ();
  const Vector3d e1 = e2.cross(e0);
  AddBox(m, 0.5 * (a + b), e0, e1, e2, Vector3d(0.5 * (b - a).norm(), hw, hh));
}

/// Appends a closed cylinder from cap centre a to cap centre b, radius r (m), n segments. The
/// first rim vertex lies along the world axis least aligned with the cylinder's axis (x for a
/// vertical cylinder), so with n a multiple of 4 a vertical cylinder reaches exactly +-r in x and y.
void AddCylinder(TriangleMesh& m, const Vector3d& a, const Vector3d& b, double r, int n) {
  const Vector3d w = (b - a).normalized();
  Eigen::Index k_min = 0;
  w.cwiseAbs().minCoeff(&k_min);
  const Vector3d u = (Vector3d::Unit(k_min) - w * w[k_min]).normalized();
  const Vector3d v = w.cross(u);
  const int base = static_cast<int>(m.vertices.size());
  // Vertices: bottom rim 0..n-1, top rim n..2n-1, bottom centre 2n, top centre 2n+1.
  for (int cap = 0; cap < 2; ++cap)
    for (int k = 0; k < n; ++k) {
      const double t = 2 * std::numbers::pi * k / n;
      m.vertices.push_back((cap ? b : a) + r * (std::cos(t) * u + std::sin(t) * v));
    }
  m.vertices.push_back(a);
  m.vertices.push_back(b);
  const int bc = base + 2 * n, tc = base + 2 * n + 1;
  for (int k = 0; k < n; ++k) {
    const int b0 = base + k, b1 = base + (k + 1) % n, t0 = b0 + n, t1 = b1 + n;
    m.triangles.push_back({b0, b1, t1});  // side: (b1 - b0) x (t1 - b0) points along +u at k = 0
    m.triangles.push_back({b0, t1, t0});
    m.triangles.push_back({tc, t0, t1});  // top cap, normal +w
    m.triangles.push_back({bc, b1, b0});  // bottom cap, normal -w
  }
}

/// Rounds every coordinate to 1 micrometre (and -0 to 0). Dividing the integer count of
/// micrometres by 1e6 gives the double nearest to that decimal, which prints short.
void Quantise(TriangleMesh& m) {
  for (auto& p : m.vertices)
    for (int d = 0; d < 3; ++d) {
      p[d] = std::round(p[d] * kPerMetre) / kPerMetre;
      if (p[d] == 0) p[d] = 0;
    }
}

// The four motor positions (x, y) of an X quadrotor with motors at (+-x, +-y), front first.
std::array<Vector3d, 4> Motors(double x, double y, double z) {
  return {Vector3d(x, y, z), Vector3d(x, -y, z), Vector3d(-x, -y, z), Vector3d(-x, y, z)};
}

/// DJI Mavic-class target (Mavic 2 unfolded: about 0.32 x 0.24 x 0.08 m, 0.9 kg).
TriangleMesh MakeTargetMavic() {
  TriangleMesh m;
  AddBox(m, Vector3d(0, 0, 0), Vector3d(0.100, 0.045, 0.030));         // body 0.20 x 0.09 x 0.06
  AddBox(m, Vector3d(0.085, 0, -0.031), Vector3d(0.018, 0.020, 0.005));  // gimbal camera, under the nose
  const double mx = 0.102, my = 0.062;  // motor axes at (+-mx, +-my)
  for (const Vector3d& p : Motors(mx, my, 0)) {
    const Vector3d root(0.060 * (p.x() > 0 ? 1 : -1), 0.035 * (p.y() > 0 ? 1 : -1), 0.012);
    AddBeam(m, root, Vector3d(p.x(), p.y(), 0.012), 0.007, 0.006);        // arm 14 x 12 mm
    AddCylinder(m, p + Vector3d(0, 0, 0.004), p + Vector3d(0, 0, 0.041), 0.014, 16);  // motor
    AddCylinder(m, p + Vector3d(0, 0, 0.040), p + Vector3d(0, 0, 0.044), 0.058, 32);  // rotor disc
  }
  Quantise(m);
  return m;
}

/// DJI M300-class pursuer: quad, 0.8 m motor-to-motor diagonal, rotor discs, skid landing gear
/// (the real M300 RTK unfolded without propellers: 0.81 x 0.67 x 0.43 m, about 6.3 kg).
TriangleMesh MakePursuerM300() {
  TriangleMesh m;
  AddBox(m, Vector3d(0, 0, 0), Vector3d(0.17, 0.11, 0.06));        // body 0.34 x 0.22 x 0.12
  AddBox(m, Vector3d(0.17, 0, -0.10), Vector3d(0.05, 0.05, 0.05));  // gimbal camera, under the nose
  const double mx = 0.32, my = 0.24;  // motor axes at (+-mx, +-my): diagonal 2 * 0.4 = 0.8 m
  for (const Vector3d& p : Motors(mx, my, 0)) {
    const double sx = p.x() > 0 ? 1 : -1, sy = p.y() > 0 ? 1 : -1;
    AddCylinder(m, Vector3d(0.10 * sx, 0.075 * sy, 0.03), Vector3d(p.x(), p.y(), 0.03), 0.02, 12);  // arm tube
    AddCylinder(m, p, p + Vector3d(0, 0, 0.105), 0.045, 24);                                       // motor
    AddCylinder(m, p + Vector3d(0, 0, 0.100), p + Vector3d(0, 0, 0.110), 0.22, 48);                // rotor disc
    // Landing-gear leg: from under the body out and down to the skid's centre line.
    AddCylinder(m, Vector3d(0.10 * sx, 0.08 * sy, -0.05), Vector3d(0.10 * sx, 0.20 * sy, -0.305), 0.012, 8);
  }
  for (double sy : {1.0, -1.0}) AddBox(m, Vector3d(0, 0.20 * sy, -0.305), Vector3d(0.25, 0.015, 0.015));  // skids
  Quantise(m);
  return m;
}

/// Throws unless the mesh is closed, consistently outward oriented and no two vertices coincide
/// (a shared position would be joined by LoadMesh and break the closedness of the reloaded mesh).
void Check(const TriangleMesh& m, const std::string& name) {
  std::set<std::tuple<long, long, long>> seen;
  for (const auto& p : m.vertices)
    if (!seen.emplace(std::lround(p.x() * kPerMetre), std::lround(p.y() * kPerMetre), std::lround(p.z() * kPerMetre)).second)
      throw std::runtime_error(name + ": two vertices coincide");
  if (!netcatch::IsClosed(m)) throw std::runtime_error(name + ": not closed");
  if (!netcatch::IsConsistentlyOriented(m)) throw std::runtime_error(name + ": not consistently oriented");
  if (!(netcatch::SignedVolume(m) > 0)) throw std::runtime_error(name + ": not outward oriented");
}

std::string Fixed(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

/// The provenance / dimensions block at the top of each OBJ file (measured from the mesh itself).
std::string Header(const TriangleMesh& m, const std::string& file, const std::string& what,
                   const std::string& layout, double mass_kg) {
  const netcatch::AxisAlignedBox box = netcatch::Bounds(m);
  const Vector3d s = box.size();
  std::string h;
  h += file + ": " + what + "\n";
  h += "generated by netcatch_make_meshes (apps/make_meshes.cc), do not edit;\n";
  h += "regenerate with: netcatch_make_meshes data/meshes (see data/meshes/README.md)\n";
  h += "frame: body FLU (x forward, y left, z up), origin at the centre of mass (body box centre)\n";
  h += "units: metres\n";
  h += "overall extent x y z: " + Fixed(s.x(), 3) + " x " + Fixed(s.y(), 3) + " x " + Fixed(s.z(), 3) + " m, from (" +
       Fixed(box.min.x(), 3) + ", " + Fixed(box.min.y(), 3) + ", " + Fixed(box.min.z(), 3) + ") to (" +
       Fixed(box.max.x(), 3) + ", " + Fixed(box.max.y(), 3) + ", " + Fixed(box.max.z(), 3) + ")\n";
  h += layout + "\n";
  h += "mass: " + Fixed(mass_kg, 1) + " kg (documentation only: netcatch takes masses from its vehicle parameters)\n";
  h += "surface: closed outward-oriented shells, one per primitive (they overlap; no shared vertices)\n";
  h += "vertices: " + std::to_string(m.vertices.size()) + ", triangles: " + std::to_string(m.triangles.size()) +
       ", shell volume sum: " + Fixed(netcatch::SignedVolume(m) * 1e6, 1) + " cm^3, area: " +
       Fixed(netcatch::SurfaceArea(m), 4) + " m^2";
  return h;
}

void Write(const TriangleMesh& m, const std::filesystem::path& dir, const std::string& file, const std::string& what,
           const std::string& layout, double mass_kg) {
  Check(m, file);
  const std::filesystem::path path = dir / file;
  netcatch::WriteObj(m, path.string(), Header(m, file, what, layout, mass_kg));
  const Vector3d s = netcatch::Bounds(m).size();
  std::printf("%s: %zu vertices, %zu triangles, extent %.4f x %.4f x %.4f m\n", path.string().c_str(),
              m.vertices.size(), m.triangles.size(), s.x(), s.y(), s.z());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s <output_dir>   (the shipped meshes: %s data/meshes)\n", argv[0], argv[0]);
    return 2;
  }
  try {
    const std::filesystem::path dir = argv[1];
    std::filesystem::create_directories(dir);
    Write(MakeTargetMavic(), dir, "target_mavic.obj", "DJI Mavic-class quadrotor (target), simplified",
          "body 0.200 x 0.090 x 0.060 m box; gimbal camera box under the nose; 4 flat arms; motors\n"
          "(0.028 m dia.) at (+-0.102, +-0.062) m (motor diagonal 0.239 m); rotor discs 0.116 m dia., 4 mm thick,\n"
          "top at z = +0.044 m; body bottom / camera at z = -0.036 m",
          0.9);
    Write(MakePursuerM300(), dir, "pursuer_m300.obj", "DJI M300-class quadrotor (pursuer), simplified",
          "body 0.340 x 0.220 x 0.120 m box; gimbal camera box under the nose; 4 arm tubes (0.04 m dia.);\n"
          "motors (0.09 m dia.) at (+-0.32, +-0.24) m: motor-to-motor diagonal 0.800 m; rotor discs 0.44 m dia.,\n"
          "10 mm thick, top at z = +0.110 m; 4 slanted legs to 2 skids 0.50 m long, bottom at z = -0.320 m",
          6.3);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netcatch_make_meshes: %s\n", e.what());
    return 1;
  }
  return 0;
}
