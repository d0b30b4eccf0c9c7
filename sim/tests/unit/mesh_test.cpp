#include "easel/sim/mesh.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>

#include "easel/testing/test_support.hpp"

namespace easel::sim {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& file, const std::string& text) {
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
}

// A unit right triangle in the xy plane, stretched to 2 along y.
const char* kObj = "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n";
const char* kStl =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 2 "
    "0\nendloop\nendfacet\n"
    "endsolid t\n";

std::string collada(const std::string& unit_metres, const std::string& up_axis) {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="u" meter=")" +
         unit_metres + R"("/><up_axis>)" + up_axis + R"(</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 2 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n">
    <instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

const char* kGltf =
    R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAEAAAAAA"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36}],
"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,2,0]}]})";

TEST(LoadMesh, ReadsObjAndStlWithUrdfScale) {
  testing::ScratchDir dir;
  write(dir / "t.obj", kObj);
  write(dir / "t.stl", kStl);
  for (const char* name : {"t.obj", "t.stl"}) {
    MeshLoadOptions options;
    options.scale = Eigen::Vector3d(2.0, 3.0, 1.0);
    const TriangleMesh mesh = load_mesh(dir / name, options);
    EXPECT_EQ(mesh.triangles.size(), 1u) << name;
    EXPECT_NEAR(mesh.max_corner().x(), 2.0, 1e-9) << name;
    EXPECT_NEAR(mesh.max_corner().y(), 6.0, 1e-9) << name;
  }
}

TEST(LoadMesh, ColladaHonoursUnitAndKeepsCoordinatesByDefault) {
  testing::ScratchDir dir;
  write(dir / "cm.dae", collada("0.01", "Z_UP"));
  const TriangleMesh mesh = load_mesh(dir / "cm.dae");
  EXPECT_NEAR(mesh.max_corner().x(), 0.01, 1e-9);
  EXPECT_NEAR(mesh.max_corner().y(), 0.02, 1e-9);
  EXPECT_NEAR(mesh.max_corner().z(), 0.0, 1e-9);
}

TEST(LoadMesh, ColladaYUpConvertsToZUpWhenAsked) {
  testing::ScratchDir dir;
  write(dir / "y.dae", collada("1", "Y_UP"));
  write(dir / "z.dae", collada("1", "Z_UP"));
  MeshLoadOptions options;
  options.collada_up_axis = UpAxisPolicy::convert_to_z_up;
  const TriangleMesh y_up = load_mesh(dir / "y.dae", options);
  EXPECT_NEAR(y_up.max_corner().z(), 2.0, 1e-6);  // the file's up (+y) is now +z
  const TriangleMesh z_up = load_mesh(dir / "z.dae", options);
  EXPECT_NEAR(z_up.max_corner().y(), 2.0, 1e-6);  // already z-up: unchanged
  EXPECT_NEAR(z_up.max_corner().z(), 0.0, 1e-6);
}

TEST(LoadMesh, GltfIsYUpAndConvertedByDefault) {
  testing::ScratchDir dir;
  write(dir / "t.gltf", kGltf);
  const TriangleMesh converted = load_mesh(dir / "t.gltf");
  EXPECT_NEAR(converted.max_corner().z(), 2.0, 1e-6);
  EXPECT_NEAR(converted.max_corner().y(), 0.0, 1e-6);
  MeshLoadOptions raw;
  raw.gltf_up_axis = UpAxisPolicy::as_link_frame;
  EXPECT_NEAR(load_mesh(dir / "t.gltf", raw).max_corner().y(), 2.0, 1e-6);
}

TEST(LoadMesh, MissingOrBrokenFileNamesIt) {
  testing::ScratchDir dir;
  write(dir / "broken.stl", "solid x\nthis is not an stl\n");
  try {
    (void)load_mesh(dir / "absent.stl");
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("absent.stl"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)load_mesh(dir / "broken.stl"), std::invalid_argument);
}

TEST(ResolveMeshPath, PackageRelativeAndSuffixRules) {
  testing::ScratchDir dir;
  write(dir / "robot" / "meshes" / "a.stl", kStl);
  write(dir / "pkgroot" / "meshes" / "b.stl", kStl);
  const fs::path urdf_dir = dir / "robot" / "urdf";
  fs::create_directories(urdf_dir);

  EXPECT_EQ(resolve_mesh_path("../meshes/a.stl", urdf_dir), (dir / "robot" / "meshes" / "a.stl"));
  EXPECT_EQ(resolve_mesh_path("package://robot/meshes/a.stl", urdf_dir),
            (dir / "robot" / "meshes" / "a.stl"));
  // Inner package folders dropped when the description was copied out of its package.
  EXPECT_EQ(resolve_mesh_path("package://other/robots/x_description/meshes/a.stl", urdf_dir),
            (dir / "robot" / "meshes" / "a.stl"));
  MeshSearchOptions explicit_root;
  explicit_root.packages = {{"mine", dir / "pkgroot"}};
  EXPECT_EQ(resolve_mesh_path("package://mine/meshes/b.stl", urdf_dir, explicit_root),
            (dir / "pkgroot" / "meshes" / "b.stl"));
  MeshSearchOptions strict;
  strict.match_path_suffixes = false;
  EXPECT_THROW((void)resolve_mesh_path("package://other/robots/x/meshes/a.stl", urdf_dir, strict),
               std::invalid_argument);
  try {
    (void)resolve_mesh_path("package://robot/meshes/missing.stl", urdf_dir);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("missing.stl"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)resolve_mesh_path("package://", urdf_dir), std::invalid_argument);
}

}  // namespace
}  // namespace easel::sim
