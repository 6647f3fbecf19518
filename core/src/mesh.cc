// Triangle meshes: assimp loading into one shared-vertex mesh, OBJ writing, geometric checks.
#include "netcatch/core/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <Eigen/Geometry>

#include "netcatch/core/config.h"

namespace netcatch {
namespace {

namespace fs = std::filesystem;

constexpr const char* kKey = "mesh";

// Directed-edge counts: key (a, b) for the edge a -> b.
std::map<std::pair<int, int>, int> DirectedEdges(const TriangleMesh& mesh, bool* degenerate) {
  std::map<std::pair<int, int>, int> edges;
  *degenerate = false;
  for (const auto& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) *degenerate = true;
    for (int k = 0; k < 3; ++k) ++edges[{t[k], t[(k + 1) % 3]}];
  }
  return edges;
}

// Appends the triangles of `node` and its children to `out`; `parent` is the accumulated
// transform of the node's parent (assimp's aiMatrix4x4 is row-major, column vectors).
void AppendNode(const aiScene& scene, const aiNode& node, const Eigen::Matrix4d& parent, TriangleMesh& out) {
  Eigen::Matrix4d local;
  const aiMatrix4x4& m = node.mTransformation;
  local << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3, m.d4;
  const Eigen::Matrix4d world = parent * local;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[i]];
    const int base = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& p = mesh.mVertices[v];
      const Eigen::Vector4d q = world * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      out.vertices.emplace_back(q.head<3>() / q[3]);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: not part of a surface
      std::array<int, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        if (face.mIndices[k] >= mesh.mNumVertices)
          throw std::out_of_range("face " + std::to_string(f) + " of mesh '" + mesh.mName.C_Str() +
                                  "' refers to vertex " + std::to_string(face.mIndices[k]) + " of " +
                                  std::to_string(mesh.mNumVertices));
        tri[k] = base + static_cast<int>(face.mIndices[k]);
      }
      out.triangles.push_back(tri);
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) AppendNode(scene, *node.mChildren[c], world, out);
}

// Drops vertices no triangle uses (point clouds, line vertices) and renumbers the rest in order.
void DropUnusedVertices(TriangleMesh& mesh) {
  std::vector<int> remap(mesh.vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (auto& t : mesh.triangles)
    for (int& i : t) {
      if (remap[i] < 0) {
        remap[i] = static_cast<int>(kept.size());
        kept.push_back(mesh.vertices[i]);
      }
      i = remap[i];
    }
  mesh.vertices = std::move(kept);
}

void AppendDouble(std::string& s, double x) {
  if (x == 0) x = 0;  // print -0 as 0
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  s.append(buf, r.ptr);
}

}  // namespace

AxisAlignedBox Bounds(const TriangleMesh& mesh) {
  AxisAlignedBox box;
  bool first = true;
  for (const auto& t : mesh.triangles)
    for (int i : t) {
      const Eigen::Vector3d& p = mesh.vertices[i];
      if (first) {
        box.min = box.max = p;
        first = false;
      } else {
        box.min = box.min.cwiseMin(p);
        box.max = box.max.cwiseMax(p);
      }
    }
  return box;
}

double SurfaceArea(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    area += 0.5 * (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).norm();
  }
  return area;
}

double SignedVolume(const TriangleMesh& mesh) {
  // Divergence theorem with F = x/3: V = (1/3) sum_T (centroid . n_T) area_T = sum_T v0.(v1 x v2)/6.
  double six_v = 0;
  for (const auto& t : mesh.triangles)
    six_v += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]]));
  return six_v / 6.0;
}

bool IsClosed(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  bool degenerate = false;
  const auto directed = DirectedEdges(mesh, &degenerate);
  if (degenerate) return false;
  std::map<std::pair<int, int>, int> undirected;
  for (const auto& [e, n] : directed) undirected[{std::min(e.first, e.second), std::max(e.first, e.second)}] += n;
  return std::all_of(undirected.begin(), undirected.end(), [](const auto& kv) { return kv.second == 2; });
}

bool IsConsistentlyOriented(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  bool degenerate = false;
  const auto directed = DirectedEdges(mesh, &degenerate);
  if (degenerate) return false;
  for (const auto& [e, n] : directed) {
    if (n != 1) return false;
    const auto rev = directed.find({e.second, e.first});
    if (rev == directed.end() || rev->second != 1) return false;
  }
  return true;
}

TriangleMesh LoadMesh(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw ConfigError(kKey, path, "must be an existing mesh file (OBJ, STL, PLY, glTF...)");

  Assimp::Importer importer;
  // A collision mesh needs shared vertices: without this, corners that differ only in their
  // normal or texture coordinate stay separate and no edge is ever shared.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                                          aiComponent_COLORS | aiComponent_TEXCOORDS);
  const unsigned flags = aiProcess_Triangulate | aiProcess_RemoveComponent | aiProcess_JoinIdenticalVertices;
  const aiScene* scene = importer.ReadFile(path, flags);
  if (scene == nullptr)
    throw ConfigError(kKey, path, std::string("could not be parsed: ") + importer.GetErrorString());
  if (scene->mRootNode == nullptr || scene->mNumMeshes == 0)
    throw ConfigError(kKey, path, "could not be parsed: no geometry found (not a mesh file, or an empty scene)");

  TriangleMesh mesh;
  try {
    AppendNode(*scene, *scene->mRootNode, Eigen::Matrix4d::Identity(), mesh);
  } catch (const std::out_of_range& e) {
    throw ConfigError(kKey, path, std::string("could not be parsed: ") + e.what());
  }
  if (mesh.triangles.empty()) throw ConfigError(kKey, path, "contains no triangles");
  DropUnusedVertices(mesh);
  for (const auto& p : mesh.vertices)
    if (!p.allFinite()) throw ConfigError(kKey, path, "could not be parsed: a vertex is not finite");
  return mesh;
}

void WriteObj(const TriangleMesh& mesh, const std::string& path, const std::string& header_comment) {
  const auto n = static_cast<std::int64_t>(mesh.vertices.size());
  for (const auto& t : mesh.triangles)
    for (int i : t)
      if (i < 0 || i >= n)
        throw std::invalid_argument("WriteObj: triangle index " + std::to_string(i) + " out of range [0, " +
                                    std::to_string(n) + ")");

  std::string s;
  std::istringstream lines(header_comment);
  for (std::string line; std::getline(lines, line);) s += line.empty() ? "#\n" : "# " + line + "\n";
  for (const auto& v : mesh.vertices) {
    s += "v";
    for (int d = 0; d < 3; ++d) {
      s += ' ';
      AppendDouble(s, v[d]);
    }
    s += '\n';
  }
  for (const auto& t : mesh.triangles)
    s += "f " + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "\n";

  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw ConfigError(kKey, path, "could not be opened for writing");
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
  out.close();
  if (!out) throw ConfigError(kKey, path, "could not be written");
}

}  // namespace netcatch
