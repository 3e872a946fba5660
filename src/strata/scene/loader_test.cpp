#include "strata/scene/loader.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "strata/core/error.h"
#include "tests/support/render.h"

namespace strata {
namespace {

// The parameters of material `name`, which must be of kind K (a default K, after a failure, if
// not).
template <class K>
K kindOf(const Scene& scene, const std::string& name);

const Material& byName(const Scene& scene, const std::string& name) {
  for (const Material& m : scene.materials)
    if (m.name == name) return m;
  throw std::runtime_error("no material " + name);
}

template <class K>
K kindOf(const Scene& scene, const std::string& name) {
  const K* k = byName(scene, name).as<K>();
  EXPECT_NE(k, nullptr) << name << " is a " << byName(scene, name).kindName() << ", not a "
                        << K::kName;
  return k ? *k : K{};
}

// The reference example of the format, from the repository's copy of the measured Cornell box.
TEST(Loader, CornellBoxFromDisk) {
  const Scene scene = loadSceneByPathOrName(STRATA_SOURCE_DIR "/scenes/cornell-box/scene.json");
  // 16 quads: floor, ceiling, back wall, red and green walls, light, 5 + 5 block faces.
  EXPECT_EQ(scene.mesh.size(), 32u);
  EXPECT_EQ(scene.mesh.positions.size(), 64u);
  EXPECT_EQ(scene.skippedDegenerateTriangles, 0u);
  ASSERT_EQ(scene.materials.size(), 4u);
  EXPECT_EQ(kindOf<DiffuseMaterial>(scene, "white").albedo, Color(0.725f, 0.71f, 0.68f));
  EXPECT_EQ(kindOf<DiffuseMaterial>(scene, "red").albedo, Color(0.63f, 0.065f, 0.05f));
  EXPECT_EQ(kindOf<DiffuseMaterial>(scene, "green").albedo, Color(0.14f, 0.45f, 0.091f));
  EXPECT_EQ(kindOf<DiffuseMaterial>(scene, "light").albedo, Color(0.78f, 0.78f, 0.78f));
  EXPECT_EQ(byName(scene, "light").emission, Color(17, 12, 4));
  EXPECT_FALSE(byName(scene, "white").isEmissive());
  EXPECT_EQ(scene.camera.position, Vec3(278, 273, -800));
  EXPECT_EQ(scene.camera.lookAt, Vec3(278, 273, 0));
  EXPECT_EQ(scene.camera.up, Vec3(0, 1, 0));
  EXPECT_FLOAT_EQ(scene.camera.fovYDegrees, 39.3077f);
  EXPECT_EQ(scene.settings.width, 512);
  EXPECT_EQ(scene.settings.height, 512);
  EXPECT_EQ(scene.settings.spp, 64);
  EXPECT_EQ(scene.settings.maxDepth, 64);
  // The light's two triangles face down into the box (its emitting, counter-clockwise side).
  int lightTriangles = 0;
  for (size_t t = 0; t < scene.mesh.size(); ++t) {
    if (scene.materials[scene.mesh.materialIds[t]].name != "light") continue;
    ++lightTriangles;
    const Vec3 n = cross(scene.mesh.vertex(t, 1) - scene.mesh.vertex(t, 0),
                         scene.mesh.vertex(t, 2) - scene.mesh.vertex(t, 0));
    EXPECT_LT(n.y, 0.0f);
  }
  EXPECT_EQ(lightTriangles, 2);
}

TEST(Loader, BuiltinCornellBoxIsTheSameScene) {
  const Scene disk = loadSceneByPathOrName(STRATA_SOURCE_DIR "/scenes/cornell-box/scene.json");
  const Scene builtin = loadSceneByPathOrName("cornell-box");
  EXPECT_EQ(builtin.name, "cornell-box");
  ASSERT_EQ(builtin.mesh.size(), disk.mesh.size());
  for (size_t i = 0; i < disk.mesh.positions.size(); ++i)
    EXPECT_EQ(builtin.mesh.positions[i], disk.mesh.positions[i]);
  EXPECT_EQ(builtin.mesh.materialIds, disk.mesh.materialIds);
}

// slit-room's only light is outside the room (x < 0, in the light box behind the left wall) and
// faces down into the box, so the room sees it only through the slit (scenes/slit-room).
TEST(Loader, SlitRoomsStripLightsOnlyItsBox) {
  const Scene scene = loadSceneByPathOrName("slit-room");
  EXPECT_EQ(scene.mesh.size(), 30u);
  int emitters = 0;
  for (size_t t = 0; t < scene.mesh.size(); ++t) {
    if (!scene.materials[scene.mesh.materialIds[t]].isEmissive()) continue;
    ++emitters;
    for (int v = 0; v < 3; ++v) EXPECT_LT(scene.mesh.vertex(t, v).x, 0.0f);
    const Vec3 n = cross(scene.mesh.vertex(t, 1) - scene.mesh.vertex(t, 0),
                         scene.mesh.vertex(t, 2) - scene.mesh.vertex(t, 0));
    EXPECT_LT(n.y, 0.0f);
  }
  EXPECT_EQ(emitters, 2);
}

// Scene materials win over the MTL; faces with a shape-level material use it; n-gons fan out.
TEST(Loader, MaterialResolutionAndTriangulation) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/m.mtl", "newmtl a\nKd 0.1 0.2 0.3\nnewmtl b\nKd 0.5 0.5 0.5\nKe 1 2 3\n");
  test::writeFile(dir + "/m.obj",
                  "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\n"
                  "usemtl a\nf 1 2 3 4 5\nusemtl b\nf -5 -4 -3\n");
  test::writeFile(dir + "/s.json", R"({
    "camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40},
    "film": {"width": 8, "height": 8}, "render": {"spp": 1, "max_depth": 1, "seed": 3},
    "materials": {"a": {"type": "diffuse", "albedo": [0.9, 0.8, 0.7]}},
    "shapes": [{"type": "obj", "file": "m.obj"}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/s.json");
  EXPECT_EQ(scene.mesh.size(), 4u);  // a pentagon (3 triangles) and a triangle
  EXPECT_EQ(scene.settings.seed, 3);
  EXPECT_EQ(scene.materials[scene.mesh.materialIds[0]].as<DiffuseMaterial>()->albedo,
            Color(0.9f, 0.8f, 0.7f));
  EXPECT_EQ(scene.materials[scene.mesh.materialIds[3]].emission, Color(1, 2, 3));
  EXPECT_EQ(scene.mesh.triangles[3], (std::array<uint32_t, 3>{0, 1, 2}));  // negative indices
}

// OBJ vn and vt: kept per corner (normalised normals), through fan triangulation and negative
// indices; faces without them have none, even after ones that have them; a face with them on only
// some corners, or an index beyond the list, is an error naming the line.
std::string objScene(const std::string& dir, const std::string& obj) {
  test::writeFile(dir + "/m.obj", obj);
  test::writeFile(dir + "/s.json", R"({
    "camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40},
    "film": {"width": 8, "height": 8}, "render": {"spp": 1, "max_depth": 1},
    "environment": {"radiance": [0.5, 0.25, 1]},
    "materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
    "shapes": [{"type": "obj", "file": "m.obj", "material": "a"}]})");
  return dir + "/s.json";
}

// The message loading objScene(dir, obj) fails with, or "no error".
std::string objSceneError(const std::string& dir, const std::string& obj) {
  try {
    loadSceneByPathOrName(objScene(dir, obj));
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

TEST(Loader, NormalsAndTextureCoordinates) {
  const std::string dir = test::makeTempDir();
  const Scene scene = loadSceneByPathOrName(objScene(dir,
                                                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                                     "vn 0 0 2\nvn 0 1 1\nvt 0 0\nvt 1 0\nvt 1 1\n"
                                                     "f 1 2 3\n"                    // no vn, no vt
                                                     "f 1/1/1 2/2/2 3/3/1 4/1/2\n"  // a quad
                                                     "f -4//-1 -3//-2 -2//-1\n"));
  ASSERT_EQ(scene.mesh.size(), 4u);
  ASSERT_EQ(scene.mesh.normals.size(), 2u);
  EXPECT_EQ(scene.mesh.normals[0], Vec3(0, 0, 1));  // normalised
  EXPECT_FLOAT_EQ(scene.mesh.normals[1].y, float(M_SQRT1_2));
  EXPECT_FALSE(scene.mesh.hasNormals(0));
  EXPECT_FALSE(scene.mesh.hasUvs(0));
  ASSERT_TRUE(scene.mesh.hasNormals(1) && scene.mesh.hasNormals(2) && scene.mesh.hasNormals(3));
  EXPECT_EQ(scene.mesh.normalIndices[1], (TriangleMesh::Corners{0, 1, 0}));  // fan (1, 2, 3)
  EXPECT_EQ(scene.mesh.normalIndices[2], (TriangleMesh::Corners{0, 0, 1}));  // fan (1, 3, 4)
  EXPECT_EQ(scene.mesh.uvIndices[2], (TriangleMesh::Corners{0, 2, 0}));
  EXPECT_FALSE(scene.mesh.hasUvs(3));
  EXPECT_EQ(scene.mesh.normalIndices[3], (TriangleMesh::Corners{1, 0, 1}));  // negative indices
  EXPECT_EQ(scene.environment()->radiance, Color(0.5f, 0.25f, 1));

  auto error = [&](const std::string& obj) { return objSceneError(dir, obj); };
  const std::string v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n";
  EXPECT_NE(error(v + "f 1//1 2 3//1\n").find("m.obj: line 5: a face gives normals for only some"),
            std::string::npos);
  EXPECT_NE(error(v + "f 1//1 2//2 3//1\n")
                .find("m.obj: line 5: normal index 2 is out of range (1 normals defined so far)"),
            std::string::npos);
  EXPECT_NE(error(v + "f 1/1 2/1 3/1\n").find("texture coordinate index 1 is out of range"),
            std::string::npos);
  // tinyobjloader alone would read each of these as 0 or fill in 0.
  for (const char* bad : {"vn 1e40 0 1", "vn nan 0 1", "vn a b c", "vn 0 0x 1", "vt inf 0"})
    EXPECT_NE(error(v + bad + "\n").find("m.obj: line 5: "), std::string::npos) << bad;
  EXPECT_NE(error(v + "vn nan 0 1\n").find("normal (vn) must be finite numbers, got 'nan'"),
            std::string::npos);
  EXPECT_NE(error(v + "vn 0 1\n").find("normal (vn) needs 3 numbers, got 2"), std::string::npos);
  EXPECT_NE(error(v + "vt 0 0 0 0\n").find("texture coordinate (vt) needs 1 to 3 numbers"),
            std::string::npos);
  EXPECT_NE(
      error(v + "f 1//4294967298 2//1 3//1\n").find("normal index 4294967298 is out of range"),
      std::string::npos);
}

// Statements reach tinyobjloader in runs of many (obj_mesh.cpp); errors still name their own line,
// and the first error in the file is the one reported, whichever check finds it.
TEST(Loader, BatchedStatementsKeepTheirLineNumbers) {
  const std::string dir = test::makeTempDir();
  auto error = [&](const std::string& obj) { return objSceneError(dir, obj); };
  std::string big;  // 60000 vertices and 30000 faces: several batches
  for (int i = 0; i < 30000; ++i)
    big += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nf " +
           std::to_string(2 * i + 1) + " " + std::to_string(2 * i + 2) + " 1\n";
  const Scene scene = loadSceneByPathOrName(objScene(dir, big));
  EXPECT_EQ(scene.mesh.size(), 29999u);  // the first face is degenerate (1, 2, 1)
  // A face error found by a callback deep in a batch: line 90001.
  EXPECT_NE(
      error(big + "f 1 2 60001\n").find("m.obj: line 90001: vertex index 60001 is out of range"),
      std::string::npos)
      << error(big + "f 1 2 60001\n");
  // The batched face error at line 90001 comes before the checked vn error at 90002.
  EXPECT_NE(error(big + "f 1 2 60001\nvn nan 0 1\n").find("line 90001: vertex index"),
            std::string::npos);
  // And a checked error before a batched one is reported as itself.
  EXPECT_NE(error(big + "vn nan 0 1\nf 1 2 60001\n").find("line 90001: normal (vn) must be finite"),
            std::string::npos);
}

// An OBJ of several chunks (obj_mesh.cpp parses chunks of about 1 MiB in parallel, then replays
// them in order): the mesh comes out in file order, with relative indices, usemtl and per-corner
// normals and uvs carried across chunk boundaries; and the first error in the file is reported
// even when a later chunk's check found its own first.
TEST(Loader, ChunksParsedInParallelGiveTheMeshInFileOrder) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/m.mtl", "newmtl b\nKd 0.5 0.5 0.5\n");
  test::writeFile(dir + "/s.json", R"({
    "camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40},
    "film": {"width": 8, "height": 8}, "render": {"spp": 1, "max_depth": 1},
    "materials": {"a": {"type": "diffuse", "albedo": [0.9, 0.8, 0.7]}},
    "shapes": [{"type": "obj", "file": "m.obj"}]})");
  // A strip of quads, each after its two new vertices and named by negative indices; a usemtl
  // every 1000 quads; every third quad with a normal and uv at each corner. About 5 MB.
  const int quads = 120000;
  std::string obj = "mtllib m.mtl\nvn 0 0 1\nvt 0.5 0.5\nv 0 0 0\nv 0 1 0\n";
  for (int i = 1; i <= quads; ++i) {
    obj += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\n";
    if ((i - 1) % 1000 == 0) obj += (i - 1) % 2000 == 0 ? "usemtl a\n" : "usemtl b\n";
    obj += i % 3 == 0 ? "f -4/1/1 -2/1/1 -1/1/1 -3/1/1\n" : "f -4 -2 -1 -3\n";
  }
  ASSERT_GT(obj.size(), size_t(4) << 20);  // five chunks at least
  test::writeFile(dir + "/m.obj", obj);
  const Scene scene = loadSceneByPathOrName(dir + "/s.json");
  const TriangleMesh& mesh = scene.mesh;
  ASSERT_EQ(mesh.size(), size_t(2 * quads));
  ASSERT_EQ(mesh.normalIndices.size(), mesh.size());
  ASSERT_EQ(mesh.uvIndices.size(), mesh.size());
  const uint32_t a = mesh.materialIds[0], b = mesh.materialIds[2000];
  EXPECT_EQ(scene.materials[a].name, "a");
  EXPECT_EQ(scene.materials[b].name, "b");
  int wrong = 0;
  for (uint32_t i = 1; i <= uint32_t(quads); ++i) {
    const size_t t = 2 * (i - 1);  // the quad's fan: (2i-2, 2i, 2i+1) and (2i-2, 2i+1, 2i-1)
    const bool corners = i % 3 == 0;
    const TriangleMesh::Corners none = {TriangleMesh::kNone, TriangleMesh::kNone,
                                        TriangleMesh::kNone};
    const TriangleMesh::Corners given = corners ? TriangleMesh::Corners{0, 0, 0} : none;
    wrong += mesh.triangles[t] != TriangleMesh::Corners{2 * i - 2, 2 * i, 2 * i + 1} ||
             mesh.triangles[t + 1] != TriangleMesh::Corners{2 * i - 2, 2 * i + 1, 2 * i - 1} ||
             mesh.materialIds[t] != ((i - 1) / 1000 % 2 == 0 ? a : b) ||
             mesh.materialIds[t + 1] != mesh.materialIds[t] || mesh.normalIndices[t] != given ||
             mesh.uvIndices[t + 1] != given;
  }
  EXPECT_EQ(wrong, 0);

  auto error = [&](const std::string& text) {
    test::writeFile(dir + "/m.obj", text);
    try {
      loadSceneByPathOrName(dir + "/s.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const int lines = int(std::count(obj.begin(), obj.end(), '\n'));
  EXPECT_NE(error(obj + "f 1 2 999999\n")
                .find("m.obj: line " + std::to_string(lines + 1) + ": vertex index 999999"),
            std::string::npos);
  // An index error of the first chunk, found by the replay, before a check error of the last.
  const size_t at = obj.find("usemtl a\n") + 9;
  const std::string early = obj.substr(0, at) + "f 1 2 999999\n" + obj.substr(at) + "vn nan 0 1\n";
  const std::string earlyLine = std::to_string(std::count(obj.begin(), obj.begin() + at, '\n') + 1);
  EXPECT_NE(error(early).find("m.obj: line " + earlyLine + ": vertex index 999999 is out of range"),
            std::string::npos)
      << error(early);
  // A check error of the first chunk before an index error of the last.
  const std::string check = "vn nan 0 1\n" + obj + "f 1 2 999999\n";
  EXPECT_NE(error(check).find("m.obj: line 1: normal (vn) must be finite"), std::string::npos)
      << error(check);
}

TEST(Loader, DegenerateTrianglesAreSkippedAndCounted) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/m.obj",
                  "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv nan 0 0\nf 1 2 3\nf 1 2 4\nf 1 4 5\n");
  test::writeFile(dir + "/s.json", R"({
    "camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40},
    "film": {"width": 8, "height": 8}, "render": {"spp": 1, "max_depth": 1},
    "materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
    "shapes": [{"type": "obj", "file": "m.obj", "material": "a"}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/s.json");
  EXPECT_EQ(scene.mesh.size(), 1u);
  EXPECT_EQ(scene.skippedDegenerateTriangles, 2u);
}

// The other reference example of the format: glossy plates from scene materials (no MTL), spheres.
TEST(Loader, VeachMisAsItIs) {
  const Scene scene = loadSceneByPathOrName(STRATA_SOURCE_DIR "/scenes/veach-mis/scene.json");
  ASSERT_EQ(scene.spheres.size(), 5u);
  EXPECT_FLOAT_EQ(scene.spheres[1].radius, 0.03333f);
  EXPECT_EQ(scene.materials[scene.spheres[1].materialId].emission, Color(901.803f));
  EXPECT_FLOAT_EQ(kindOf<GlossyMaterial>(scene, "plate1").roughness, 0.005f);
  EXPECT_FLOAT_EQ(kindOf<GlossyMaterial>(scene, "plate4").roughness, 0.1f);
  for (uint32_t id : scene.mesh.materialIds) EXPECT_LT(id, scene.materials.size());
  EXPECT_EQ(scene.settings.width, 768);
}

// MTL → material mapping of docs/scene-format.md.
TEST(Loader, MtlMapping) {
  const std::string dir = test::makeTempDir();
  test::writeFile(dir + "/m.mtl",
                  "newmtl glass\nillum 7\nNi 1.33\n"
                  "newmtl chrome\nillum 5\nKs 0.9 0.8 0.7\n"
                  "newmtl mirror\nillum 3\n"
                  "newmtl shiny\nKd 0.2 0.2 0.2\nKs 0.5 0.5 0.5\nNs 198\n"
                  "newmtl matte\nKd 0.3 0.4 0.5\nKe 1 2 3\n");
  std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
  for (const char* m : {"glass", "chrome", "mirror", "shiny", "matte"})
    obj += std::string("usemtl ") + m + "\nf 1 2 3\n";
  test::writeFile(dir + "/m.obj", obj);
  test::writeFile(dir + "/s.json", R"({
    "camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40},
    "film": {"width": 8, "height": 8}, "render": {"spp": 1, "max_depth": 1},
    "shapes": [{"type": "obj", "file": "m.obj"}]})");
  const Scene scene = loadSceneByPathOrName(dir + "/s.json");
  EXPECT_FLOAT_EQ(kindOf<DielectricMaterial>(scene, "glass").ior, 1.33f);
  EXPECT_EQ(kindOf<MirrorMaterial>(scene, "chrome").reflectance, Color(0.9f, 0.8f, 0.7f));
  EXPECT_EQ(kindOf<MirrorMaterial>(scene, "mirror").reflectance, Color(1.0f));
  EXPECT_FLOAT_EQ(kindOf<GlossyMaterial>(scene, "shiny").roughness,
                  0.1f);  // sqrt(2 / (198 + 2)), as veach-mis's plate4
  EXPECT_NE(byName(scene, "matte").as<DiffuseMaterial>(), nullptr);
  EXPECT_EQ(byName(scene, "matte").emission, Color(1, 2, 3));
}

}  // namespace
}  // namespace strata
