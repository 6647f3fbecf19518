// core/mesh: the shipped vehicle meshes (closed, outward, documented size), the geometric helpers
// against closed-form values, OBJ round trip, clear errors for bad files, and byte-for-byte
// regeneration of data/meshes by netcatch_make_meshes.
#include "netcatch/core/mesh.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "netcatch/core/config.h"

namespace netcatch {
namespace {

namespace fs = std::filesystem;

std::string MeshPath(const std::string& file) { return DataDir() + "/meshes/" + file; }

// A fresh temporary directory per test (tests may run as parallel processes under ctest).
fs::path TempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() / ("netcatch_mesh_test_" + std::to_string(::getpid()) + "_" +
                                                     info->test_suite_name() + "_" + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// Expects LoadMesh(path) to throw ConfigError naming "mesh", the path, and `fragment`.
void ExpectLoadError(const std::string& path, const std::string& fragment) {
  try {
    LoadMesh(path);
    ADD_FAILURE() << "no error loading " << path;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "mesh");
    EXPECT_EQ(e.value(), path);
    EXPECT_NE(e.expected().find(fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

// A unit cube [0,1]^3, triangles counter-clockwise from outside.
TriangleMesh UnitCube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// Signed volume of each connected component (triangles linked through shared vertices).
std::vector<double> ShellVolumes(const TriangleMesh& m) {
  std::vector<int> parent(m.vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  const auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& t : m.triangles) {
    parent[find(t[1])] = find(t[0]);
    parent[find(t[2])] = find(t[0]);
  }
  std::map<int, TriangleMesh> shells;
  for (const auto& t : m.triangles) shells[find(t[0])].triangles.push_back(t);
  std::vector<double> volumes;
  for (auto& [root, shell] : shells) {
    shell.vertices = m.vertices;
    volumes.push_back(SignedVolume(shell));
  }
  return volumes;
}

// --- the shipped meshes -------------------------------------------------------------------------

struct ShippedMesh {
  const char* file;
  double x, y, z;       // m, documented overall extent (data/meshes/README.md)
  double volume_min;    // m^3, sane range of the shell-volume sum
  double volume_max;
};

class ShippedMeshSize : public ::testing::TestWithParam<ShippedMesh> {};

TEST_P(ShippedMeshSize, ClosedOutwardAndOfTheDocumentedSize) {
  const ShippedMesh& s = GetParam();
  const TriangleMesh m = LoadMesh(MeshPath(s.file));
  EXPECT_TRUE(IsClosed(m)) << "every edge must be shared by exactly two triangles";
  EXPECT_TRUE(IsConsistentlyOriented(m));
  const double volume = SignedVolume(m);
  EXPECT_GT(volume, 0) << "triangles must face outward";
  EXPECT_GT(volume, s.volume_min);
  EXPECT_LT(volume, s.volume_max);
  // Every shell (connected component) on its own faces outward, not just the sum of them.
  const std::vector<double> shells = ShellVolumes(m);
  EXPECT_GE(shells.size(), 10u);
  for (double v : shells) EXPECT_GT(v, 0);
  // Nothing was joined or dropped on loading: one loaded vertex per "v" line of the file.
  std::istringstream lines(ReadAll(MeshPath(s.file)));
  size_t v_lines = 0, f_lines = 0;
  for (std::string line; std::getline(lines, line);) {
    v_lines += line.rfind("v ", 0) == 0;
    f_lines += line.rfind("f ", 0) == 0;
  }
  EXPECT_EQ(m.vertices.size(), v_lines);
  EXPECT_EQ(m.triangles.size(), f_lines);
  EXPECT_GE(m.triangles.size(), 200u);
  EXPECT_LE(m.triangles.size(), 3000u);

  // Overall extent within 1 % of the documented size (the meshes are built to it exactly, up to
  // assimp's single-precision vertices).
  const AxisAlignedBox box = Bounds(m);
  EXPECT_NEAR(box.size().x(), s.x, 0.01 * s.x);
  EXPECT_NEAR(box.size().y(), s.y, 0.01 * s.y);
  EXPECT_NEAR(box.size().z(), s.z, 0.01 * s.z);
  // Symmetric left/right and front/back about the origin (the centre of mass) in the plane.
  EXPECT_NEAR(box.min.x(), -box.max.x(), 1e-6);
  EXPECT_NEAR(box.min.y(), -box.max.y(), 1e-6);
  EXPECT_LT(box.min.z(), 0);
  EXPECT_GT(box.max.z(), 0);
}

INSTANTIATE_TEST_SUITE_P(Meshes, ShippedMeshSize,
                         ::testing::Values(ShippedMesh{"target_mavic.obj", 0.32, 0.24, 0.08, 1e-4, 2e-3},
                                           ShippedMesh{"pursuer_m300.obj", 1.08, 0.92, 0.43, 5e-3, 5e-2}),
                         [](const auto& info) {
                           const std::string f = info.param.file;
                           return f.substr(0, f.find('_'));
                         });

TEST(ShippedMeshes, FilesStartWithProvenance) {
  for (const char* file : {"target_mavic.obj", "pursuer_m300.obj"}) {
    const std::string text = ReadAll(MeshPath(file));
    EXPECT_EQ(text.rfind("# ", 0), 0u) << file;
    for (const char* needle : {"generated by netcatch_make_meshes", "do not edit", "frame: body FLU", "units: metres",
                               "mass: ", "overall extent"})
      EXPECT_NE(text.find(needle), std::string::npos) << file << " lacks '" << needle << "'";
  }
}

TEST(ShippedMeshes, M300MotorDiagonalIs08m) {
  // The motor axes are the vertical cylinders whose top-cap centre sits at z = 0.105 m; their
  // centres are at (+-0.32, +-0.24) m, so opposite motors are 0.8 m apart.
  const TriangleMesh m = LoadMesh(MeshPath("pursuer_m300.obj"));
  int found = 0;
  for (const auto& p : m.vertices)
    if (std::abs(p.z() - 0.105) < 1e-6 && std::abs(std::abs(p.x()) - 0.32) < 1e-6 &&
        std::abs(std::abs(p.y()) - 0.24) < 1e-6) {
      ++found;
      EXPECT_NEAR(2 * std::hypot(p.x(), p.y()), 0.8, 1e-6);
    }
  EXPECT_EQ(found, 4);
}

#ifdef NETCATCH_MAKE_MESHES_EXE
TEST(ShippedMeshes, GeneratorReproducesShippedFilesByteForByte) {
  const fs::path dir = TempDir();
  const std::string cmd = std::string("\"") + NETCATCH_MAKE_MESHES_EXE + "\" \"" + dir.string() + "\" > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* file : {"target_mavic.obj", "pursuer_m300.obj"}) {
    const std::string fresh = ReadAll(dir / file), shipped = ReadAll(MeshPath(file));
    ASSERT_FALSE(fresh.empty()) << file;
    EXPECT_TRUE(fresh == shipped) << file << " differs from the generator's output: rerun netcatch_make_meshes data/meshes";
  }
  fs::remove_all(dir);
}
#endif

// --- helpers against closed-form values ---------------------------------------------------------

TEST(MeshHelpers, UnitCubeVolumeAreaBounds) {
  const TriangleMesh cube = UnitCube();
  EXPECT_DOUBLE_EQ(SignedVolume(cube), 1.0);
  EXPECT_DOUBLE_EQ(SurfaceArea(cube), 6.0);
  EXPECT_TRUE(IsClosed(cube));
  EXPECT_TRUE(IsConsistentlyOriented(cube));
  const AxisAlignedBox box = Bounds(cube);
  EXPECT_EQ(box.min, Eigen::Vector3d(0, 0, 0));
  EXPECT_EQ(box.max, Eigen::Vector3d(1, 1, 1));

  // The volume does not depend on where the origin is; flipping every triangle negates it.
  TriangleMesh moved = cube;
  for (auto& p : moved.vertices) p += Eigen::Vector3d(-3.5, 2.25, 10);
  EXPECT_NEAR(SignedVolume(moved), 1.0, 1e-12);
  TriangleMesh flipped = cube;
  for (auto& t : flipped.triangles) std::swap(t[1], t[2]);
  EXPECT_DOUBLE_EQ(SignedVolume(flipped), -1.0);
  EXPECT_TRUE(IsConsistentlyOriented(flipped));
}

TEST(MeshHelpers, ClosednessAndOrientationChecks) {
  TriangleMesh open = UnitCube();
  open.triangles.pop_back();  // a hole
  EXPECT_FALSE(IsClosed(open));
  EXPECT_FALSE(IsConsistentlyOriented(open));

  TriangleMesh one_flipped = UnitCube();
  std::swap(one_flipped.triangles[0][1], one_flipped.triangles[0][2]);  // still closed, not oriented
  EXPECT_TRUE(IsClosed(one_flipped));
  EXPECT_FALSE(IsConsistentlyOriented(one_flipped));

  TriangleMesh doubled = UnitCube();  // a face twice: its edges have 3 or 4 triangles
  doubled.triangles.push_back(doubled.triangles[0]);
  doubled.triangles.push_back(doubled.triangles[1]);
  EXPECT_FALSE(IsClosed(doubled));

  EXPECT_FALSE(IsClosed(TriangleMesh{}));
}

// --- OBJ round trip ------------------------------------------------------------------------------

TEST(MeshObj, WriteThenLoadRoundTrips) {
  const fs::path dir = TempDir();
  for (const char* file : {"target_mavic.obj", "pursuer_m300.obj"}) {
    const TriangleMesh a = LoadMesh(MeshPath(file));
    const std::string path = (dir / file).string();
    WriteObj(a, path, "round trip of " + std::string(file) + "\nsecond line");
    const std::string text = ReadAll(path);
    EXPECT_EQ(text.rfind("# round trip of ", 0), 0u);
    EXPECT_NE(text.find("\n# second line\n"), std::string::npos);
    const TriangleMesh b = LoadMesh(path);
    EXPECT_EQ(b.vertices.size(), a.vertices.size()) << file;
    EXPECT_EQ(b.triangles.size(), a.triangles.size()) << file;
    EXPECT_NEAR(SignedVolume(b), SignedVolume(a), 1e-9 * SignedVolume(a)) << file;
    EXPECT_NEAR(SurfaceArea(b), SurfaceArea(a), 1e-9 * SurfaceArea(a)) << file;
  }
  // A hand-made mesh (exactly representable coordinates) survives too, vertex for vertex.
  const TriangleMesh cube = UnitCube();
  const std::string path = (dir / "cube.obj").string();
  WriteObj(cube, path, "unit cube");
  const TriangleMesh back = LoadMesh(path);
  EXPECT_EQ(back.vertices.size(), 8u);
  EXPECT_EQ(back.triangles.size(), 12u);
  EXPECT_DOUBLE_EQ(SignedVolume(back), 1.0);
  EXPECT_DOUBLE_EQ(SurfaceArea(back), 6.0);
  EXPECT_TRUE(IsConsistentlyOriented(back));
  fs::remove_all(dir);
}

TEST(MeshObj, WriteIsDeterministicAndRejectsBadIndices) {
  const fs::path dir = TempDir();
  const TriangleMesh cube = UnitCube();
  WriteObj(cube, (dir / "a.obj").string(), "x");
  WriteObj(cube, (dir / "b.obj").string(), "x");
  EXPECT_EQ(ReadAll(dir / "a.obj"), ReadAll(dir / "b.obj"));
  EXPECT_NE(ReadAll(dir / "a.obj").find("\nv 1 1 1\n"), std::string::npos);
  EXPECT_NE(ReadAll(dir / "a.obj").find("\nf 1 3 4\n"), std::string::npos);

  TriangleMesh bad = cube;
  bad.triangles.push_back({0, 1, 8});
  EXPECT_THROW(WriteObj(bad, (dir / "bad.obj").string(), ""), std::invalid_argument);
  EXPECT_THROW(WriteObj(cube, (dir / "no_such_dir" / "c.obj").string(), ""), ConfigError);
  fs::remove_all(dir);
}

TEST(MeshObj, LoadAppliesNodeTransformsAndMergesMeshes) {
  // Two objects in one OBJ are two assimp meshes: both end up in the one TriangleMesh.
  const fs::path dir = TempDir();
  std::ostringstream obj;
  obj << "o first\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  obj << "o second\nv 5 0 0\nv 6 0 0\nv 5 1 0\nv 5 0 1\nf 5 7 6\nf 5 6 8\nf 5 8 7\nf 6 7 8\n";
  WriteText(dir / "two.obj", obj.str());
  const TriangleMesh m = LoadMesh((dir / "two.obj").string());
  EXPECT_EQ(m.vertices.size(), 8u);
  EXPECT_EQ(m.triangles.size(), 8u);
  EXPECT_TRUE(IsClosed(m));
  EXPECT_NEAR(SignedVolume(m), 2.0 / 6.0, 1e-12);
  EXPECT_NEAR(Bounds(m).max.x(), 6.0, 1e-12);

  // A glTF node with a translation and a uniform scale of 2 moves and scales its mesh.
  // One triangle, positions as base64 float32: (0,0,0), (1,0,0), (0,1,0).
  const std::string gltf = R"({
    "asset": {"version": "2.0"},
    "scene": 0, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0, "translation": [10, 0, 0], "scale": [2, 2, 2]}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "buffers": [{"byteLength": 36,
      "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 1, 0]}]
  })";
  WriteText(dir / "node.gltf", gltf);
  const TriangleMesh t = LoadMesh((dir / "node.gltf").string());
  ASSERT_EQ(t.triangles.size(), 1u);
  const AxisAlignedBox box = Bounds(t);
  EXPECT_NEAR(box.min.x(), 10, 1e-6);
  EXPECT_NEAR(box.max.x(), 12, 1e-6);
  EXPECT_NEAR(box.max.y(), 2, 1e-6);
  EXPECT_NEAR(SurfaceArea(t), 2.0, 1e-6);
  fs::remove_all(dir);
}

TEST(MeshObj, SharedVerticesFromSeparateCorners) {
  // Normals and per-corner duplicates are joined: a tetrahedron written with per-face normals is
  // closed after loading (4 vertices, not 12).
  const fs::path dir = TempDir();
  WriteText(dir / "tet.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
            "vn 0 0 -1\nvn 0 -1 0\nvn -1 0 0\nvn 1 1 1\n"
            "f 1//1 3//1 2//1\nf 1//2 2//2 4//2\nf 1//3 4//3 3//3\nf 2//4 3//4 4//4\n");
  const TriangleMesh m = LoadMesh((dir / "tet.obj").string());
  EXPECT_EQ(m.vertices.size(), 4u);
  EXPECT_TRUE(IsClosed(m));
  EXPECT_TRUE(IsConsistentlyOriented(m));
  EXPECT_NEAR(SignedVolume(m), 1.0 / 6.0, 1e-12);
  fs::remove_all(dir);
}

// --- errors ---------------------------------------------------------------------------------------

TEST(MeshErrors, MissingFile) {
  const std::string path = (fs::temp_directory_path() / "netcatch_no_such_mesh.obj").string();
  ExpectLoadError(path, "must be an existing mesh file");
  ExpectLoadError(fs::temp_directory_path().string(), "must be an existing mesh file");  // a directory
}

TEST(MeshErrors, MalformedFile) {
  const fs::path dir = TempDir();
  WriteText(dir / "garbage.obj", "this is not a mesh\n@@@ %%% \x01\x02\x03\n");
  ExpectLoadError((dir / "garbage.obj").string(), "could not be parsed");
  std::string bytes;
  for (int i = 0; i < 512; ++i) bytes += static_cast<char>((i * 131 + 7) % 256);
  WriteText(dir / "bytes.obj", bytes);
  ExpectLoadError((dir / "bytes.obj").string(), "could not be parsed");
  WriteText(dir / "badindex.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  ExpectLoadError((dir / "badindex.obj").string(), "could not be parsed");
  WriteText(dir / "empty.obj", "");
  ExpectLoadError((dir / "empty.obj").string(), "could not be parsed");
  // (A truncated ASCII STL is rejected too, "could not be parsed: Normal buffer size does not match
  // position buffer size", but assimp 5.2's STL importer leaks on that path, which would fail the
  // NETCATCH_SANITIZE build, so it is not exercised here.)
  fs::remove_all(dir);
}

TEST(MeshErrors, NoTriangles) {
  const fs::path dir = TempDir();
  WriteText(dir / "points.obj", "# vertices only\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
  ExpectLoadError((dir / "points.obj").string(), "contains no triangles");
  WriteText(dir / "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n");
  ExpectLoadError((dir / "lines.obj").string(), "contains no triangles");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace netcatch
