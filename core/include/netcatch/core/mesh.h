// netcatch/core/mesh.h — triangle meshes of the vehicles: loading (assimp), writing (OBJ) and the
// geometric checks a collision mesh must pass.
//
// Frame and units of every mesh netcatch ships (data/meshes/README.md): the vehicle's body frame FLU
// (x forward, y left, z up), metres, origin at the vehicle's centre of mass. LoadMesh does not move,
// scale or rotate anything beyond the node transforms stored in the file itself.
//
// A collision mesh shares its vertices between triangles: LoadMesh drops normals, texture
// coordinates, tangents and colours before joining identical vertices, so two triangles that meet
// at a corner refer to the same vertex index (an STL file, one vertex per face corner, becomes
// shared-vertex too). Closedness and orientation are checked on those shared indices.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace netcatch {

/// An indexed triangle mesh. Triangles are counter-clockwise seen from outside (outward normal
/// (v1 - v0) x (v2 - v0)) for the meshes netcatch ships.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;       // m, in the mesh's own frame (body FLU for vehicles)
  std::vector<std::array<int, 3>> triangles;   // 0-based indices into `vertices`
};

/// An axis-aligned box [min, max] (m).
struct AxisAlignedBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d max = Eigen::Vector3d::Zero();  // m
  /// max - min (m): the extent along x, y, z.
  Eigen::Vector3d size() const { return max - min; }
};

/// Axis-aligned bounds of the vertices that triangles use (unused vertices are ignored).
/// A mesh with no triangles gives a zero box at the origin.
AxisAlignedBox Bounds(const TriangleMesh& mesh);

/// Total area of the triangles (m^2).
double SurfaceArea(const TriangleMesh& mesh);

/// Signed enclosed volume (m^3) by the divergence theorem: sum over triangles of
/// v0 . (v1 x v2) / 6. Positive for a closed mesh with outward-facing triangles; for several
/// closed shells it is the sum of their volumes (overlaps counted twice).
double SignedVolume(const TriangleMesh& mesh);

/// True when every edge is shared by exactly two triangles (and no triangle repeats an index):
/// the surface is closed, i.e. watertight.
bool IsClosed(const TriangleMesh& mesh);

/// True when every directed edge (a -> b) of a triangle appears exactly once and its reverse
/// (b -> a) also exactly once: closed and consistently oriented (all outward or all inward;
/// SignedVolume's sign tells which).
bool IsConsistentlyOriented(const TriangleMesh& mesh);

/// Loads a mesh file with assimp (OBJ, STL, PLY, glTF/GLB, COLLADA, FBX, ...): triangulates
/// polygons, joins identical vertices after dropping normals/texture coordinates, and merges all
/// meshes of the scene into one, each transformed by its node's accumulated transform. Points and
/// lines are ignored.
/// @param path  the mesh file
/// @throws ConfigError with key "mesh" and the path as value when the file does not exist, cannot
///   be parsed, or contains no triangles.
TriangleMesh LoadMesh(const std::string& path);

/// Writes `mesh` as a Wavefront OBJ file: `header_comment` first, each of its lines prefixed by
/// "# ", then one "v x y z" line per vertex (shortest decimal form that reads back to the same
/// double) and one "f i j k" line per triangle (1-based). The output depends only on the inputs,
/// so it is byte-for-byte reproducible.
/// @throws std::invalid_argument when a triangle index is out of range;
///   ConfigError (key "mesh") when the file cannot be written.
void WriteObj(const TriangleMesh& mesh, const std::string& path, const std::string& header_comment);

}  // namespace netcatch
