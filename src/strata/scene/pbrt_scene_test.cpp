// pbrt-v4 scene files: tokens and their places, every transform directive against hand-computed
// matrices, the camera's handedness and fov, parameter types, PLY in all its encodings, and the
// built-in Cornell box, veach-mis and a lights room read from .pbrt rendering the JSON scene's
// image (block z-test, with a wrong twin the same test rejects).
#include "strata/scene/pbrt_scene.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <map>

#include "strata/core/error.h"
#include "strata/image/image.h"
#include "strata/lab/statistics.h"
#include "strata/scene/camera.h"
#include "strata/scene/loader.h"
#include "strata/scene/pbrt_tokenizer.h"
#include "strata/scene/pbrt_transform.h"
#include "strata/scene/ply_mesh.h"
#include "tests/support/render.h"
#include "tests/support/stats.h"

namespace strata {
namespace {

class MemoryFiles : public FileSource {
 public:
  std::map<std::string, std::string> files;
  std::string read(const std::string& path) const override {
    const auto it = files.find(path);
    if (it == files.end()) throw InputError(path, "", "no such file");
    return it->second;
  }
};

Scene load(const std::string& text, MemoryFiles files = {}) {
  files.files["s.pbrt"] = text;
  return loadPbrtScene(files, "s.pbrt");
}
std::string loadError(const std::string& text, MemoryFiles files = {}) {
  try {
    load(text, files);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
void expectNear(const Vec3& a, const Vec3& b, float tolerance = 1e-5f) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], tolerance) << k;
}
const std::string kTriangle =
    "Shape \"trianglemesh\" \"point3 P\" [1 0 0  0 1 0  0 0 1] \"integer indices\" [0 1 2]\n";

TEST(PbrtTokenizer, TokensCarryLineAndColumnAndSkipComments) {
  PbrtTokenizer t("Shape # a comment\n  \"tri \\\"q\\\"\" [ -1.5e1 ]", "f");
  const auto a = t.next(), b = t.next(), c = t.next(), d = t.next(), e = t.next();
  ASSERT_TRUE(a && b && c && d && e);
  EXPECT_EQ(a->text, "Shape");
  EXPECT_EQ(b->kind, PbrtToken::Kind::String);
  EXPECT_EQ(b->text, "tri \"q\"");
  EXPECT_EQ(b->line, 2);
  EXPECT_EQ(b->column, 3);
  EXPECT_EQ(c->kind, PbrtToken::Kind::Open);
  EXPECT_EQ(d->number, -15.0);
  EXPECT_EQ(e->kind, PbrtToken::Kind::Close);
  EXPECT_FALSE(t.next());
  PbrtTokenizer bad("Shape\n  \"open", "f");
  bad.next();
  EXPECT_THROW(bad.next(), InputError);
  try {
    PbrtTokenizer n("  1.2.3", "f.pbrt");
    n.next();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.pbrt: line 1, column 3: malformed number '1.2.3'");
  }
}

// Every transform directive against matrices computed by hand.
TEST(PbrtTransform, DirectivesComposeAsPbrtSays) {
  // Rotate 90 about z takes x to y; Translate then Rotate: the rotation acts first.
  Scene s = load("Translate 1 2 3\nRotate 90 0 0 1\n" + kTriangle);
  expectNear(s.mesh.positions[0], {1, 3, 3});  // (1,0,0) → (0,1,0) → +(1,2,3)
  expectNear(s.mesh.positions[1], {0, 2, 3});  // (0,1,0) → (−1,0,0) → +(1,2,3)
  s = load("Scale 2 3 4\nTranslate 1 1 1\n" + kTriangle);
  expectNear(s.mesh.positions[0], {4, 3, 4});
  // Transform gives columns: the translation is numbers 12–14. ConcatTransform multiplies.
  s = load(
      "Transform [1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1]\nConcatTransform [2 0 0 0 0 2 0 0 0 0 2 0 0 "
      "0 0 1]\n" +
      kTriangle);
  expectNear(s.mesh.positions[0], {7, 6, 7});
  // Identity, TransformBegin/End, AttributeBegin/End restore; CoordSysTransform returns.
  s = load(
      "Translate 9 9 9\nCoordinateSystem \"nine\"\nIdentity\nAttributeBegin\nTranslate 1 0 0\n"
      "AttributeEnd\nTransformBegin\nTranslate 0 1 0\nTransformEnd\n" +
      kTriangle + "CoordSysTransform \"nine\"\n" + kTriangle);
  expectNear(s.mesh.positions[0], {1, 0, 0});
  expectNear(s.mesh.positions[3], {10, 9, 9});
  // LookAt: camera-from-world of a camera at (0 0 5) looking at the origin: world (0 0 0) is 5
  // ahead (+z), world +x lies at camera +x (pbrt's right = up × dir = (0 1 0) × (0 0 −1) = −x... ).
  const auto m = pbrtLookAt({0, 0, 5}, {0, 0, 0}, {0, 1, 0});
  ASSERT_TRUE(m);
  expectNear(m->point({0, 0, 0}), {0, 0, 5});
  expectNear(m->point({1, 0, 5}), {-1, 0, 0});  // right = (0 1 0) × (0 0 −1) = (−1 0 0)
  expectNear(m->point({0, 1, 5}), {0, 1, 0});
  // A rotation about an arbitrary axis leaves the axis fixed and keeps lengths.
  const PbrtMatrix r = PbrtMatrix::rotate(37, 1, 2, 3);
  expectNear(r.vector({1, 2, 3}), {1, 2, 3});
  EXPECT_NEAR(length(r.vector({3, 0, -1})), std::sqrt(10.0f), 1e-5f);
  const auto inv = (PbrtMatrix::translate(1, 2, 3) * r).inverse();
  ASSERT_TRUE(inv);
  expectNear((*inv * PbrtMatrix::translate(1, 2, 3) * r).point({4, 5, 6}), {4, 5, 6}, 1e-4f);
}

// ReverseOrientation and a mirroring transform each turn the front face (where area lights
// emit); both together cancel, as in pbrt-v4's Triangle.
TEST(PbrtTransform, ReverseOrientationAndMirrorsTurnTheFrontFace) {
  auto frontNormal = [](const std::string& prefix) {
    const Scene s = load(prefix + "AreaLightSource \"diffuse\"\n" + kTriangle);
    const auto& t = s.mesh.triangles[0];
    return normalize(cross(s.mesh.positions[t[1]] - s.mesh.positions[t[0]],
                           s.mesh.positions[t[2]] - s.mesh.positions[t[0]]));
  };
  const Vec3 n = normalize(Vec3(1, 1, 1));
  expectNear(frontNormal(""), n);
  expectNear(frontNormal("ReverseOrientation\n"), -n);
  // Under Scale −1 1 1 the front is the mirrored object normal (−1 1 1)/√3, although the mirrored
  // corners wind the other way.
  expectNear(frontNormal("Scale -1 1 1\n"), Vec3(-n.x, n.y, n.z));
  expectNear(frontNormal("ReverseOrientation\nScale -1 1 1\n"), Vec3(n.x, -n.y, -n.z));
}

// pbrt's camera is left-handed: without `Scale -1 1 1` the image is mirrored; fov spans the
// shorter axis.
TEST(PbrtCamera, HandednessAndFovOnTheShorterAxis) {
  const std::string look = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n";
  Scene s = load("Scale -1 1 1\n" + look +
                 "Film \"rgb\" \"integer xresolution\" 200 "
                 "\"integer yresolution\" 100\n");
  EXPECT_FALSE(s.camera.mirrored);
  expectNear(s.camera.position, {0, 0, 5});
  expectNear(s.camera.lookAt, {0, 0, 4});
  EXPECT_NEAR(s.camera.fovYDegrees, 40, 1e-4);
  EXPECT_EQ(s.settings.width, 200);
  s = load(look + "Film \"rgb\" \"integer xresolution\" 100 \"integer yresolution\" 200\n");
  EXPECT_TRUE(s.camera.mirrored);
  // Portrait: fov is horizontal, so fov_y = 2 atan(tan 20° · 200/100).
  EXPECT_NEAR(s.camera.fovYDegrees, 2 * std::atan(std::tan(20 * kPi / 180) * 2) * 180 / kPi, 1e-3);
  s = load(look +
           "Sampler \"halton\" \"integer pixelsamples\" 8\nIntegrator \"path\" "
           "\"integer maxdepth\" 7\n");
  EXPECT_EQ(s.settings.spp, 8);
  EXPECT_EQ(s.settings.maxDepth, 7);
  EXPECT_EQ(s.sampler, "sobol");
}

// Parameter types: the values land where the file says, converted where strata has no such type.
TEST(PbrtParams, TypesAndConversions) {
  Scene s = load(
      "Material \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" "
      "\"metal-Au-k\" \"float roughness\" 0.04\n" +
      kTriangle + "Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"\n" + kTriangle +
      "Material \"coateddiffuse\" \"rgb reflectance\" [0.2 0.3 0.4] \"float roughness\" 0.01 "
      "\"bool remaproughness\" false\n" +
      kTriangle +
      "AttributeBegin\nAreaLightSource \"diffuse\" \"blackbody L\" 6500 \"float power\" 10\n" +
      kTriangle + "AttributeEnd\n" +
      "LightSource \"point\" \"rgb I\" [1 2 3] \"float power\" 100 \"point3 from\" [1 2 3]\n");
  const GlossyMaterial* gold = s.materials[s.mesh.materialIds[0]].as<GlossyMaterial>();
  ASSERT_TRUE(gold);
  EXPECT_NEAR(gold->roughness, 0.2f, 1e-6);  // remaproughness: α = √0.04
  // F0 = ((η−1)² + k²)/((η+1)² + k²) of gold's red: η 0.143, k 3.983.
  EXPECT_NEAR(gold->reflectance.x,
              (0.857f * 0.857f + 3.983f * 3.983f) / (1.143f * 1.143f + 3.983f * 3.983f), 1e-3);
  EXPECT_NEAR(s.materials[s.mesh.materialIds[1]].as<DielectricMaterial>()->ior, 1.5168f, 1e-5);
  const auto* coated = s.materials[s.mesh.materialIds[2]].as<MetallicRoughnessMaterial>();
  ASSERT_TRUE(coated);
  expectNear(coated->baseColor, {0.2f, 0.3f, 0.4f});
  EXPECT_NEAR(coated->roughness, 0.1f, 1e-6);  // α = 0.01 = roughness²
  // power Φ = 10 W from a triangle of area √3/2: L·Y = Φ / (π A), the blackbody of luminance 1.
  const Color L = s.materials[s.mesh.materialIds[3]].emission;
  EXPECT_NEAR(luminance(L), 10 / (kPi * std::sqrt(3.0f) / 2), 2e-2);
  EXPECT_GT(L.z, L.x * 0.8f);  // 6500 K is about white
  const auto& point = std::get<PointLightDesc>(s.lights.at(0)).emitter;
  expectNear(point.position, {1, 2, 3});
  expectNear(point.intensity, Color(1, 2, 3) * (100 / (4 * kPi)), 1e-4f);
  EXPECT_FALSE(s.warnings.empty());  // the blackbody and the coat are approximations
  // Typed mistakes are one-line errors at the declaration.
  EXPECT_EQ(loadError("Shape \"sphere\" \"float radius\" \"one\""),
            "s.pbrt: line 1, column 31: \"float radius\": expected a number");
  EXPECT_EQ(loadError("Shape \"sphere\" \"integer radius\" 1.5"),
            "s.pbrt: line 1, column 33: \"integer radius\": expected an integer");
  EXPECT_EQ(loadError("Shape \"sphere\" \"float zmax\" 0.5"),
            "s.pbrt: line 1, column 1: Shape \"sphere\": partial spheres (zmin, zmax, phimax) are "
            "not supported");
  EXPECT_NE(loadError("Shape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 0 1 0]").find("subdivision"),
            std::string::npos);
  EXPECT_NE(loadError("AttributeEnd").find("AttributeEnd without AttributeBegin"),
            std::string::npos);
}

// Unread parameters and unsupported features warn once each; nothing is dropped silently.
TEST(PbrtParams, UnreadParametersWarnOnce) {
  const Scene s = load(
      "Shape \"trianglemesh\" \"point3 P\" [1 0 0 0 1 0 0 0 1] \"vector3 S\" "
      "[1 0 0 1 0 0 1 0 0] \"float bogus\" 1\n"
      "Shape \"trianglemesh\" \"point3 P\" [1 0 0 0 1 0 0 0 1] \"float bogus\" 2\n");
  int bogus = 0, tangents = 0;
  for (const std::string& w : s.warnings) {
    bogus += w.find("\"float bogus\" is not read") != std::string::npos;
    tangents += w.find("\"vector3 S\" is not read") != std::string::npos;
  }
  EXPECT_EQ(bogus, 1);
  EXPECT_EQ(tangents, 1);
}

TEST(PbrtScene, IncludeNamedMaterialsInstancesAndBilinearPatches) {
  MemoryFiles files;
  files.files["sub/part.pbrt"] = "NamedMaterial \"red\"\n" + kTriangle;
  const Scene s = load(
      "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"rgb reflectance\" [1 0 0]\n"
      "Include \"sub/part.pbrt\"\n"
      "ObjectBegin \"o\"\n" +
          kTriangle +
          "ObjectEnd\n"
          "Translate 10 0 0\nObjectInstance \"o\"\nTranslate 10 0 0\nObjectInstance \"o\"\n"
          "Shape \"bilinearmesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0 1 1 0]\n",
      files);
  ASSERT_EQ(s.mesh.size(), 5u);
  expectNear(s.materials[s.mesh.materialIds[0]].as<DiffuseMaterial>()->albedo, {1, 0, 0});
  expectNear(s.mesh.positions[s.mesh.triangles[1][0]], {11, 0, 0});
  expectNear(s.mesh.positions[s.mesh.triangles[2][0]], {21, 0, 0});
  EXPECT_NE(
      loadError("Include \"missing.pbrt\"").find("line 1, column 9: cannot read the included file"),
      std::string::npos);
}

std::string plyHeader(const std::string& format, int vertices, int faces) {
  return "ply\nformat " + format + " 1.0\nelement vertex " + std::to_string(vertices) +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
         std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}
template <class T>
void put(std::string& out, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}
std::string binaryPly(bool big) {
  std::string s = plyHeader(big ? "binary_big_endian" : "binary_little_endian", 4, 1);
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 1.f, 1.f, 0.f, 0.f, 1.f, 0.f}) put(s, v, big);
  put(s, uint8_t(4), big);
  for (int i : {0, 1, 2, 3}) put(s, int32_t(i), big);
  return s;
}
std::string gzip(const std::string& plain) {
  z_stream z{};
  deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY);
  std::string out(deflateBound(&z, plain.size()) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(plain.data()));
  z.avail_in = uInt(plain.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

TEST(Ply, AsciiBinaryAndGzipGiveTheSameMesh) {
  const std::string ascii = plyHeader("ascii", 4, 1) + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  for (const std::string& bytes :
       {ascii, binaryPly(false), binaryPly(true), gzip(binaryPly(true))}) {
    const PlyMesh m = readPly(bytes, "m.ply");
    ASSERT_EQ(m.positions.size(), 4u);
    expectNear(m.positions[2], {1, 1, 0});
    ASSERT_EQ(m.quads.size(), 1u);
    EXPECT_EQ(m.quads[0][3], 3u);
  }
  auto error = [](const std::string& bytes) {
    try {
      readPly(bytes, "m.ply");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(plyHeader("ascii", 3, 1) + "0 0 0\n1 0 0\n1 1 0\n3 0 1 7\n"),
            "m.ply: face data: vertex index 7 is out of range (3 vertices)");
  EXPECT_EQ(error(plyHeader("binary_little_endian", 1000000000, 1)),
            "m.ply: byte 178: element 'vertex' claims 1000000000 entries, more than the file's "
            "remaining bytes can hold");
  EXPECT_EQ(error("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"),
            "m.ply: header line 5: the header ends before end_header");
  EXPECT_EQ(error(gzip(ascii).substr(0, 20)), "m.ply: truncated gzip data");
}

// Film "cropwindow" [x0 x1 y0 y1] takes pixels [⌈x0·W⌉, ⌈x1·W⌉) × [⌈y0·H⌉, ⌈y1·H⌉) (pbrt-v4's
// RGBFilm::Create): on a 40 × 30 film, [0.1 0.55 0.7 0.2] is x [4, 22), y [6, 21) — the y pair
// given in reverse order. The image is that size, and its camera ray for pixel (x, y) is, bit for
// bit, the whole film's ray for (x + 4, y + 6). "pixelbounds" names the pixels, clipped to the
// film; a window without pixels is refused.
TEST(PbrtScene, CropWindowRendersItsPartOfTheWholeFilm) {
  const std::string camera =
      "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
      "Film \"rgb\" \"integer xresolution\" 40 \"integer yresolution\" 30 ";
  const Scene whole = load(camera + "\nWorldBegin\n" + kTriangle);
  const Scene cropped =
      load(camera + "\"float cropwindow\" [0.1 0.55 0.7 0.2]\nWorldBegin\n" + kTriangle);
  EXPECT_EQ(cropped.settings.width, 18);
  EXPECT_EQ(cropped.settings.height, 15);
  ASSERT_TRUE(cropped.camera.crop);
  EXPECT_EQ(cropped.camera.crop->fullWidth, 40);
  EXPECT_EQ(cropped.camera.crop->fullHeight, 30);
  EXPECT_EQ(cropped.camera.crop->x0, 4);
  EXPECT_EQ(cropped.camera.crop->y0, 6);
  EXPECT_EQ(cropped.camera.fovYDegrees, whole.camera.fovYDegrees);  // the whole film's axis
  const Camera full(whole.camera, 40, 30), part(cropped.camera, 18, 15);
  for (Point2i p : {Point2i{0, 0}, Point2i{17, 14}, Point2i{5, 9}}) {
    const CameraSample sample{{0.25f, 0.75f}, {0.5f, 0.5f}, 0};
    const Ray a = part.generateRay(p, sample), b = full.generateRay({p.x + 4, p.y + 6}, sample);
    EXPECT_EQ(a.direction, b.direction) << p.x << " " << p.y;
    EXPECT_EQ(a.origin, b.origin);
  }
  const Scene bounds =
      load(camera + "\"integer pixelbounds\" [30 50 -2 3]\nWorldBegin\n" + kTriangle);
  EXPECT_EQ(bounds.settings.width, 10);
  EXPECT_EQ(bounds.settings.height, 3);
  EXPECT_EQ(bounds.camera.crop->x0, 30);
  EXPECT_EQ(bounds.camera.crop->y0, 0);
  EXPECT_FALSE(whole.camera.crop);
  EXPECT_EQ(loadError(camera + "\"float cropwindow\" [0.5 0.5 0 1]\nWorldBegin\n" + kTriangle),
            "s.pbrt: line 3, column 62: \"float cropwindow\": the window holds no pixel of the "
            "film");
}

// A twosided area light emits from its back face too. A floor point (albedo ρ) below a square
// light of side 2a at height h that faces away from it (its front face up) receives
// E = π L F, F the point-to-parallel-square form factor, 4 × the corner rectangle's
// F(X, Y) = (X/√(1+X²) atan(Y/√(1+X²)) + Y/√(1+Y²) atan(X/√(1+Y²))) / 2π with X = Y = a/h
// (Howell's catalogue, C-11): the floor's radiance is ρ L F. A 1-pixel camera between them sees
// only that point; its mean under mis is z-tested against ρ L F with the film's own variance
// (α = 0.01), and the same light one-sided (pbrt's default) must fail — it leaves the floor dark.
TEST(PbrtScene, TwoSidedAreaLightsEmitFromTheirBackFaceAsTheFormFactorSays) {
  auto scene = [](bool twoSided) {
    return load(std::string("LookAt 0 0.25 0  0 0 0  0 0 1\n"
                            "Camera \"perspective\" \"float fov\" 0.001\n"
                            "Film \"rgb\" \"integer xresolution\" 1 \"integer yresolution\" 1\n"
                            "Integrator \"path\" \"integer maxdepth\" 2\nWorldBegin\n"
                            "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
                            "Shape \"trianglemesh\" \"point3 P\" [-10 0 -10  -10 0 10  10 0 10  "
                            "10 0 -10] \"integer indices\" [0 1 2 0 2 3]\n"
                            "AttributeBegin\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n"
                            "AreaLightSource \"diffuse\" \"rgb L\" [2 2 2] \"bool twosided\" ") +
                (twoSided ? "true" : "false") +
                "\nShape \"trianglemesh\" \"point3 P\" [-0.5 0.5 -0.5  -0.5 0.5 0.5  0.5 0.5 0.5  "
                "0.5 0.5 -0.5] \"integer indices\" [0 1 2 0 2 3]\nAttributeEnd\n");
  };
  const double X = 0.5 / 0.5, s = std::sqrt(1 + X * X);
  const double F = 4 * (2 * X / s * std::atan(X / s)) / (2 * M_PI);
  const double expected = 0.5 * 2 * F;
  const double threshold = zThreshold(0.01);
  for (bool twoSided : {true, false}) {
    const Scene sc = scene(twoSided);
    const auto r = test::renderScene(sc, test::presetSettings(sc, "mis"), 4096);
    const test::Estimate e = test::imageMean(r.film, 0);
    const double z = (e.mean - expected) / std::sqrt(e.variance);
    if (twoSided)
      EXPECT_LT(std::fabs(z), threshold) << e.mean << " vs " << expected;
    else
      EXPECT_GT(std::fabs(z), threshold) << "a one-sided light lit the floor behind it";
  }
}

// pbrt-v4 makes one light per triangle (or bilinear patch) of a mesh, each emitting `power`
// (scene.cpp, per Shape object; DiffuseAreaLight::Create divides by that shape's area and by 2
// when twosided): a quad of two triangles of 0.5 m² each with power 6 has L = 6 / (π · 0.5) on
// both, halved twosided.
TEST(PbrtScene, AreaLightPowerIsPerTriangleAsPbrtV4MakesIt) {
  for (bool twoSided : {false, true}) {
    const Scene s = load(std::string("AreaLightSource \"diffuse\" \"float power\" 6 "
                                     "\"bool twosided\" ") +
                         (twoSided ? "true" : "false") +
                         "\nShape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  1 1 0  0 1 0] "
                         "\"integer indices\" [0 1 2 0 2 3]\n");
    ASSERT_EQ(s.mesh.size(), 2u);
    for (uint32_t t = 0; t < 2; ++t) {
      const Material& m = s.materials[s.mesh.materialIds[t]];
      expectNear(m.emission, Color(float(6 / (kPi * 0.5 * (twoSided ? 2 : 1)))), 1e-4f);
      EXPECT_EQ(m.emissionTwoSided, twoSided);
    }
  }
  // A bilinear patch is one pbrt shape: the same unit square as a patch of area 1 emits
  // L = 6 / π from both of its triangles.
  const Scene patch = load(
      "AreaLightSource \"diffuse\" \"float power\" 6\n"
      "Shape \"bilinearmesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0  1 1 0]\n");
  ASSERT_EQ(patch.mesh.size(), 2u);
  for (uint32_t t = 0; t < 2; ++t)
    expectNear(patch.materials[patch.mesh.materialIds[t]].emission, Color(float(6 / kPi)), 1e-4f);
}

// pbrt-v4's spot: "coneangle" is the outer cone, "conedeltaangle" the width of its smoothstep
// falloff (SpotLight::Create), and `power` divides by 2π((1 − cos start) + (cos start − cos
// end)/2).
TEST(PbrtScene, SpotReadsConeDeltaAngleAndFallsOffBySmoothstep) {
  const Scene s = load(
      "LightSource \"spot\" \"float coneangle\" 40 \"float conedeltaangle\" 15 "
      "\"float power\" 10\n" +
      kTriangle);
  const PunctualEmitter& e = std::get<SpotLightDesc>(s.lights.at(0)).emitter;
  EXPECT_EQ(e.falloff, PunctualEmitter::Falloff::Smoothstep);
  EXPECT_NEAR(e.outerConeRadians, 40 * kPi / 180, 1e-6);
  EXPECT_NEAR(e.innerConeRadians, 25 * kPi / 180, 1e-6);
  const double cs = std::cos(25 * M_PI / 180), ce = std::cos(40 * M_PI / 180);
  expectNear(e.intensity, Color(float(10 / (2 * M_PI * ((1 - cs) + (cs - ce) / 2)))), 1e-5f);
  for (const std::string& w : s.warnings) EXPECT_EQ(w.find("conedelta"), std::string::npos) << w;
}

// "illuminance" E of an equal-area map scales it as pbrt-v4's ImageInfiniteLight::Create does:
// by E / k, k = Σ Y cos θ · 2π/N over the upper half's texels. For a uniform map of Y = c the
// sum of cos θ = 1 − (|u| + |v|)² is N²/4 in the limit (∫ over the diamond |u| + |v| < 1 of
// 1 − r² is 1 in [−1, 1]², each texel 4/N² of it), so k → c π/2 and the sky's radiance → 2E/π
// — twice the E/π a uniform sky of illuminance E has, pbrt-v4's factor kept. At N = 64 the
// texel sum is 1 − 4/N² = 1023/1024 of the limit (summed in double beside this test: the
// texels on the diamond's edge fall out), so the radiance is 2E/π · 1024/1023 to float rounding.
// A lat-long map's illuminance warns and leaves the map as it is.
TEST(PbrtScene, InfiniteMapIlluminanceScalesItAsPbrtV4Does) {
  const std::string dir = test::makeTempDir();
  auto write = [&](const std::string& name, int w, int h) {
    Image map;
    map.width = w;
    map.height = h;
    map.rgb.assign(size_t(3 * w * h), 0.3f);
    writeExr(map, dir + "/" + name);
  };
  write("square.exr", 64, 64);
  write("latlong.exr", 64, 32);
  auto sky = [&](const std::string& map) {
    test::writeFile(dir + "/s.pbrt", "LightSource \"infinite\" \"string filename\" \"" + map +
                                         "\" \"float illuminance\" 5\n" + kTriangle);
    return loadScene(DiskFileSource(), dir + "/s.pbrt");
  };
  const Scene square = sky("square.exr");
  const EnvironmentDesc& env = std::get<EnvironmentDesc>(square.lights.at(0));
  ASSERT_TRUE(env.map);
  EXPECT_NEAR(env.map->texel(10, 10).rgb.y, 2 * 5 / kPi * 1024 / 1023, 1e-5);
  const Scene latlong = sky("latlong.exr");
  EXPECT_NEAR(std::get<EnvironmentDesc>(latlong.lights.at(0)).map->texel(10, 10).rgb.y, 0.3f, 1e-6);
  bool warned = false;
  for (const std::string& w : latlong.warnings)
    warned |= w.find("illuminance") != std::string::npos;
  EXPECT_TRUE(warned);
}

// The scene from .pbrt and from JSON under `mis` (independent samples, other seeds), in 4 × 4
// pixel blocks: every block mean must agree within the Šidák threshold of α = 0.01 over all
// blocks, and a .pbrt scene whose lights are 3 % dimmer must be rejected by the same test.
void expectSameImage(const std::string& jsonPath, const std::string& pbrtPath, int spp) {
  Scene json = loadScene(DiskFileSource(), jsonPath);
  Scene pbrt = loadScene(DiskFileSource(), pbrtPath);
  for (Scene* s : {&json, &pbrt}) {
    s->settings.width = 16 * s->settings.width / s->settings.height;
    s->settings.height = 16;
    s->settings.maxDepth = 6;
  }
  EXPECT_EQ(json.settings.width, pbrt.settings.width);
  const Film reference = test::renderScene(json, test::presetSettings(json, "mis"), spp, 0, 1).film;
  auto worst = [&](const Scene& scene) {
    const BlockZTest z = test::misBlockZTest(scene, reference, spp, 4, 2);
    return std::pair{std::fabs(z.worstZ), z.comparisons};
  };
  const auto [honest, comparisons] = worst(pbrt);
  const double threshold = test::zThreshold(0.01, 2 * comparisons);
  EXPECT_LT(honest, threshold) << pbrtPath;
  Scene dimmer = pbrt;
  for (Material& m : dimmer.materials) m.emission = m.emission * 0.97f;
  for (LightDesc& l : dimmer.lights)
    std::visit(
        [](auto& d) {
          if constexpr (requires { d.emitter; }) d.emitter.intensity = d.emitter.intensity * 0.97f;
        },
        l);
  EXPECT_GT(worst(dimmer).first, threshold) << pbrtPath;
}

TEST(PbrtScene, CornellBoxRendersTheJsonImage) {
  expectSameImage(STRATA_SOURCE_DIR "/scenes/cornell-box/scene.json",
                  STRATA_SOURCE_DIR "/scenes/cornell-box/scene.pbrt", 1024);
}
TEST(PbrtScene, VeachMisRendersTheJsonImage) {
  expectSameImage(STRATA_SOURCE_DIR "/scenes/veach-mis/scene.json",
                  STRATA_SOURCE_DIR "/scenes/veach-mis/scene.pbrt", 512);
}
TEST(PbrtScene, LightsRoomRendersTheJsonImage) {
  expectSameImage(STRATA_SOURCE_DIR "/tests/pbrt/lights/scene.json",
                  STRATA_SOURCE_DIR "/tests/pbrt/lights/scene.pbrt", 4096);
}

}  // namespace
}  // namespace strata
