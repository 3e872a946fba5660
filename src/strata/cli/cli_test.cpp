// The command line as users meet it: every bad input exits with code 2 and ONE line on stderr that
// names the file and the place, and leaves no output file behind.
#include "strata/cli/cli.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "strata/image/image.h"
#include "tests/support/render.h"

namespace strata {
namespace {

using test::CliResult;
CliResult run(std::vector<std::string> args) { return test::runStrata(std::move(args)); }

const char* kCamera =
    R"("camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40})";
const char* kFilm = R"("film": {"width": 8, "height": 8})";
const char* kRender = R"("render": {"spp": 1, "max_depth": 1})";
const char* kMaterials = R"("materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}})";
const char* kShapes = R"("shapes": [{"type": "obj", "file": "tri.obj", "material": "a"}])";

std::string scene(const std::string& camera = kCamera, const std::string& film = kFilm,
                  const std::string& render = kRender, const std::string& materials = kMaterials,
                  const std::string& shapes = kShapes) {
  return "{" + camera + ",\n" + film + ",\n" + render + ",\n" + materials + ",\n" + shapes + "}";
}

struct BadInput {
  const char* name;
  std::string sceneJson;  // written to s.json; empty: not written
  std::string objText;    // written to tri.obj
  std::vector<std::string> extraArgs;
  std::string expected;  // substring of the one error line
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

class CliBadInput : public testing::TestWithParam<BadInput> {};

TEST_P(CliBadInput, ExitsWithCode2AndOneLineNamingThePlace) {
  const BadInput& c = GetParam();
  const std::string dir = test::makeTempDir();
  if (!c.sceneJson.empty()) test::writeFile(dir + "/s.json", c.sceneJson);
  test::writeFile(dir + "/tri.obj",
                  c.objText.empty() ? "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n" : c.objText);
  std::vector<std::string> args = {"render", dir + "/s.json", "-o", dir + "/out.exr", "--quiet"};
  args.insert(args.end(), c.extraArgs.begin(), c.extraArgs.end());
  const CliResult r = run(args);
  EXPECT_EQ(r.code, kExitBadInput) << r.err;
  EXPECT_NE(r.err.find(c.expected), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.exr"));
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".strata-tmp"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CliBadInput,
    testing::Values(
        BadInput{"missing_file", "", "", {}, "s.json: no such file"},
        BadInput{"malformed_json",
                 "{\n  \"camera\": {,\n}",
                 "",
                 {},
                 "s.json: line 2, column 14: invalid JSON"},
        BadInput{"truncated_json", scene().substr(0, 60), "", {}, "invalid JSON"},
        BadInput{
            "not_an_object", "[1, 2]", "", {}, "top level: a scene file must be a JSON object"},
        BadInput{"unknown_top_field",
                 "{\"bogus\": 1, " + scene().substr(1),
                 "",
                 {},
                 "s.json: bogus: unknown field"},
        BadInput{
            "unknown_camera_field",
            scene(
                R"("camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov": 40})"),
            "",
            {},
            "camera.fov: unknown field"},
        BadInput{
            "missing_fov",
            scene(
                R"("camera": {"type": "perspective", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0]})"),
            "",
            {},
            "camera: missing required field \"fov_y\""},
        BadInput{
            "unknown_camera_type",
            scene(
                R"("camera": {"type": "fisheye", "position": [0,0,5], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40})"),
            "",
            {},
            "camera.type: unknown camera type"},
        BadInput{
            "camera_looks_at_itself",
            scene(
                R"("camera": {"type": "perspective", "position": [0,0,0], "look_at": [0,0,0], "up": [0,1,0], "fov_y": 40})"),
            "",
            {},
            "camera.look_at: must differ"},
        BadInput{"wrong_type",
                 scene(kCamera, R"("film": {"width": "wide", "height": 8})"),
                 "",
                 {},
                 "film.width: must be a whole number, not a string"},
        BadInput{"zero_film",
                 scene(kCamera, R"("film": {"width": 0, "height": 8})"),
                 "",
                 {},
                 "film.width: must lie in [1, 16384]"},
        BadInput{"absurd_film",
                 scene(kCamera, R"("film": {"width": 16384, "height": 16384})"),
                 "",
                 {},
                 "film: film of 16384x16384 pixels exceeds"},
        BadInput{"huge_number",
                 scene(kCamera, R"("film": {"width": 1e300, "height": 8})"),
                 "",
                 {},
                 "film.width: must be a whole number"},
        BadInput{"negative_spp",
                 scene(kCamera, kFilm, R"("render": {"spp": -1, "max_depth": 1})"),
                 "",
                 {},
                 "render.spp: must lie in"},
        BadInput{"absurd_depth",
                 scene(kCamera, kFilm, R"("render": {"spp": 1, "max_depth": 100000})"),
                 "",
                 {},
                 "render.max_depth: must lie in"},
        BadInput{"negative_albedo",
                 scene(kCamera, kFilm, kRender,
                       R"("materials": {"a": {"type": "diffuse", "albedo": [0.5, -0.5, 0.5]}})"),
                 "",
                 {},
                 "materials.a.albedo[1]: must lie in [0, 1]"},
        BadInput{"albedo_above_one",
                 scene(kCamera, kFilm, kRender,
                       R"("materials": {"a": {"type": "diffuse", "albedo": [1.5, 0.5, 0.5]}})"),
                 "",
                 {},
                 "materials.a.albedo[0]: must lie in [0, 1]"},
        BadInput{
            "negative_emission",
            scene(
                kCamera, kFilm, kRender,
                R"("materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5], "emission": [-1, 0, 0]}})"),
            "",
            {},
            "materials.a.emission[0]: must lie in"},
        BadInput{"short_vector",
                 scene(kCamera, kFilm, kRender,
                       R"("materials": {"a": {"type": "diffuse", "albedo": [0.5, 0.5]}})"),
                 "",
                 {},
                 "materials.a.albedo: must be an array of 3 numbers"},
        BadInput{"unknown_material_type",
                 scene(kCamera, kFilm, kRender,
                       R"("materials": {"a": {"type": "velvet", "albedo": [0.5, 0.5, 0.5]}})"),
                 "",
                 {},
                 "materials.a.type: unknown material type \"velvet\""},
        BadInput{"missing_shape_material",
                 scene(kCamera, kFilm, kRender, kMaterials,
                       R"("shapes": [{"type": "obj", "file": "tri.obj", "material": "b"}])"),
                 "",
                 {},
                 "shapes[0].material: no material named \"b\""},
        BadInput{"missing_obj",
                 scene(kCamera, kFilm, kRender, kMaterials,
                       R"("shapes": [{"type": "obj", "file": "nope.obj"}])"),
                 "",
                 {},
                 "shapes[0].file: cannot read the mesh"},
        BadInput{"unknown_shape_type",
                 scene(kCamera, kFilm, kRender, kMaterials, R"("shapes": [{"type": "torus"}])"),
                 "",
                 {},
                 "shapes[0].type: unknown shape type \"torus\""},
        BadInput{"usemtl_undefined",
                 scene(kCamera, kFilm, kRender, kMaterials,
                       R"("shapes": [{"type": "obj", "file": "tri.obj"}])"),
                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl nowhere\nf 1 2 3\n",
                 {},
                 "tri.obj: line 4: material 'nowhere'"},
        BadInput{"face_without_material",
                 scene(kCamera, kFilm, kRender, kMaterials,
                       R"("shapes": [{"type": "obj", "file": "tri.obj"}])"),
                 "",
                 {},
                 "tri.obj: line 4: face without a material"},
        BadInput{"obj_index_out_of_range",
                 scene(),
                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n",
                 {},
                 "tri.obj: line 4: vertex index 7 is out of range"},
        BadInput{"obj_negative_index",
                 scene(),
                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n",
                 {},
                 "tri.obj: line 4: vertex index -9 is out of range"},
        BadInput{"obj_zero_index",
                 scene(),
                 "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
                 {},
                 "tri.obj: line 4: vertex index 0"},
        BadInput{"missing_mtl",
                 scene(kCamera, kFilm, kRender, kMaterials,
                       R"("shapes": [{"type": "obj", "file": "tri.obj"}])"),
                 "mtllib gone.mtl\nv 0 0 0\n",
                 {},
                 "tri.obj: line 1: cannot read the material library 'gone.mtl'"},
        BadInput{"unknown_builtin", "", "", {}, "no such file"},
        BadInput{"bad_output_extension",
                 scene(),
                 "",
                 {"-o", "/tmp/x.jpg"},
                 "x.jpg: unknown output format '.jpg'"},
        BadInput{"spp_flag_out_of_range", scene(), "", {"--spp", "0"}, "command line: --spp"},
        BadInput{
            "width_flag_not_a_number", scene(), "", {"--width", "big"}, "command line: --width"},
        BadInput{"unknown_integrator",
                 scene(),
                 "",
                 {"--integrator", "magic"},
                 "command line: --integrator"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Cli, ThreadCountDoesNotChangeTheExrPixels) {
  const std::string dir = test::makeTempDir();
  const std::vector<std::string> common = {"render",  "cornell-box", "--spp",    "4",
                                           "--width", "40",          "--height", "32",
                                           "--quiet", "--max-depth", "6"};
  auto withThreads = [&](const std::string& n) {
    std::vector<std::string> a = common;
    a.insert(a.end(), {"--threads", n, "-o", dir + "/t" + n + ".exr"});
    return a;
  };
  ASSERT_EQ(run(withThreads("1")).code, kExitOk);
  ASSERT_EQ(run(withThreads("2")).code, kExitOk);
  const Image a = readExr(dir + "/t1.exr"), b = readExr(dir + "/t2.exr");
  ASSERT_EQ(a.rgb.size(), 40u * 32u * 3u);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.variance, b.variance);
  EXPECT_EQ(a.metadata.at("spp"), "4");
  EXPECT_EQ(a.metadata.at("integrator"), "reference");
  EXPECT_EQ(a.metadata.at("seed"), "0");
  EXPECT_TRUE(a.metadata.count("seconds"));
}

TEST(Cli, WritesAllImageFormatsAndStats) {
  const std::string dir = test::makeTempDir();
  const CliResult r = run({"render", "furnace", "--spp", "2", "--quiet", "-o", dir + "/f.exr", "-o",
                           dir + "/f.png", "-o", dir + "/f.pfm", "--stats", dir + "/f.json"});
  ASSERT_EQ(r.code, kExitOk) << r.err;
  for (const char* f : {"/f.exr", "/f.png", "/f.pfm", "/f.json"})
    EXPECT_GT(std::filesystem::file_size(dir + f), 0u) << f;
  // PFM: header + 32×32 float RGB.
  EXPECT_EQ(std::filesystem::file_size(dir + "/f.pfm"),
            std::string("PF\n32 32\n-1\n").size() + 32 * 32 * 12);
}

TEST(Cli, HelpAndVersionSucceed) {
  EXPECT_EQ(run({"--version"}).code, kExitOk);
  EXPECT_EQ(run({"render", "--help"}).code, kExitOk);
  EXPECT_EQ(run({"scenes"}).code, kExitOk);
  EXPECT_EQ(run({}).code, kExitBadInput);
}

}  // namespace
}  // namespace strata
