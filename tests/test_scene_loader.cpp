// The scene loader: every fixed scene loads, and every kind of bad scene gets an error that names
// the file, the line and what was expected.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "rt/scene.hpp"
#include "scene_files.hpp"

using namespace rt;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

// A valid scene, one field per line so that tests can break a known line.
const std::string kValid = R"({
  "image": {"width": 64, "height": 48},
  "camera": {"eye": [0, 0, 4], "target": [0, 0, 0], "up": [0, 1, 0], "half_angle": 30},
  "light": {"position": [3, 4, 5]},
  "background": [0.1, 0.1, 0.15],
  "spheres": [
    {"center": [0, 0, 0], "radius": 1, "color": [0.9, 0.3, 0.2]}
  ],
  "triangles": [
    {"vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "color": [0.3, 0.7, 0.9]}
  ]
})";

std::string replaced(std::string text, const std::string& from, const std::string& to)
{
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    return text.replace(at, from.size(), to);
}

std::string errorOf(const std::string& text, const std::string& path = "bad.json")
{
    try {
        parseScene(text, path);
    } catch (const SceneError& e) {
        return e.what();
    }
    FAIL("expected a SceneError for:\n" << text);
    return {};
}

struct TempDir {
    std::filesystem::path path;
    TempDir()
    {
        path = std::filesystem::temp_directory_path() / ("rt-scene-test-" + std::to_string(::getpid()));
        std::filesystem::create_directories(path);
    }
    ~TempDir() { std::filesystem::remove_all(path); }
    std::string write(const std::string& name, const std::string& text) const
    {
        std::ofstream(path / name) << text;
        return (path / name).string();
    }
};

}  // namespace

TEST_CASE("SceneLoader, every fixed scene loads", "[scene]")
{
    for (const std::string& path : rt::test::fixedScenes()) {
        INFO(path);
        const Scene scene = loadScene(path);
        CHECK(scene.width == 512);
        CHECK(scene.height == 512);
        CHECK(scene.spheres.size() + scene.triangleCount() > 0);
    }
}

TEST_CASE("SceneLoader, reads every field of a valid scene", "[scene]")
{
    const Scene s = parseScene(kValid, "dir/valid.json");
    CHECK(s.name == "valid");
    CHECK(s.width == 64);
    CHECK(s.height == 48);
    CHECK(s.light.position == vec3(3, 4, 5));
    REQUIRE(s.spheres.size() == 1);
    CHECK(s.spheres[0].shape.radius == real(1));
    CHECK(s.spheres[0].color == vec3(real(0.9), real(0.3), real(0.2)));
    REQUIRE(s.triangles.size() == 1);
    CHECK(s.triangles[0].shape.p[1] == vec3(1, 0, 0));
    // The slides' convention: look points back at the eye, right = up x look.
    CHECK(s.camera.look == vec3(0, 0, 1));
    CHECK(s.camera.right == vec3(1, 0, 0));
    CHECK(s.camera.halfAngle == Approx(glm::radians(30.0)));
}

TEST_CASE("SceneLoader, the mesh of ten thousand triangles loads with its BVH", "[scene]")
{
    const Scene s = loadScene(rt::test::sourcePath("scenes/torus_knot_mesh.json"));
    REQUIRE(s.meshes.size() == 1);
    CHECK(s.meshes[0].triangles.size() == 10000);
    CHECK_FALSE(s.meshes[0].bvh.empty());
}

TEST_CASE("SceneLoader, a missing file is named", "[scene][error]")
{
    try {
        loadScene("no/such/scene.json");
        FAIL("loaded a missing file");
    } catch (const SceneError& e) {
        CHECK_THAT(e.what(), StartsWith("no/such/scene.json: cannot open the scene file"));
    }
}

TEST_CASE("SceneLoader, invalid JSON names the line and column", "[scene][error]")
{
    const std::string text = replaced(kValid, "\"light\": {\"position\": [3, 4, 5]},", "\"light\": {\"position\": [3, 4, 5]}");
    CHECK_THAT(errorOf(text), StartsWith("bad.json:5:") && Contains("not valid JSON"));
}

TEST_CASE("SceneLoader, an unknown key is named with its line and the keys expected", "[scene][error]")
{
    const std::string text = replaced(kValid, "\"radius\": 1,", "\"radius\": 1, \"radiu\": 2,");
    CHECK(errorOf(text) == "bad.json:7: spheres[0].radiu: unknown field (expected one of: center, radius, color)");
    CHECK_THAT(errorOf(replaced(kValid, "\"background\"", "\"backgroud\"")),
               StartsWith("bad.json:5: backgroud: unknown field"));
}

TEST_CASE("SceneLoader, a missing field is named", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"radius\": 1, ", "")) == "bad.json:7: spheres[0]: missing field \"radius\"");
    CHECK(errorOf(replaced(kValid, "  \"light\": {\"position\": [3, 4, 5]},\n", "")) == "bad.json:1: missing field \"light\"");
}

TEST_CASE("SceneLoader, a wrong type says what was expected", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": \"one\"")) ==
          "bad.json:7: spheres[0].radius: expected a number, got \"one\"");
    CHECK(errorOf(replaced(kValid, "\"center\": [0, 0, 0]", "\"center\": [0, 0]")) ==
          "bad.json:7: spheres[0].center: expected an array of 3 numbers, got [0,0]");
    CHECK(errorOf(replaced(kValid, "\"color\": [0.9, 0.3, 0.2]", "\"color\": [0.9, 1.3, 0.2]")) ==
          "bad.json:7: spheres[0].color[1]: expected a colour component in [0, 1], got 1.3");
    const std::string spheresNotArray = kValid.substr(0, kValid.find("  \"spheres\"")) + "  \"spheres\": 5\n}";
    CHECK(errorOf(spheresNotArray) == "bad.json:6: spheres: expected an array, got 5");
}

TEST_CASE("SceneLoader, a non-positive radius is refused", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": -1")) ==
          "bad.json:7: spheres[0].radius: expected a number > 0, got -1");
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": 0")) ==
          "bad.json:7: spheres[0].radius: expected a number > 0, got 0");
}

TEST_CASE("SceneLoader, a degenerate camera basis is refused", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"target\": [0, 0, 0]", "\"target\": [0, 0, 4]")) ==
          "bad.json:3: camera.target: expected a target different from the eye");
    CHECK(errorOf(replaced(kValid, "\"up\": [0, 1, 0]", "\"up\": [0, 0, 2]")) ==
          "bad.json:3: camera.up: expected an up vector that is not parallel to the view direction");
    CHECK(errorOf(replaced(kValid, "\"half_angle\": 30", "\"half_angle\": 90")) ==
          "bad.json:3: camera.half_angle: expected the half-angle field of view in degrees, between 0 and 90 (exclusive), got 90");
    const std::string explicitBasis = replaced(kValid, "\"target\": [0, 0, 0], \"up\": [0, 1, 0]",
                                               "\"right\": [1, 0, 0], \"up\": [0, 1, 0], \"look\": [1, 0, 0]");
    CHECK(errorOf(explicitBasis) == "bad.json:3: camera: expected right, up and look to be perpendicular to each other (within 1e-3)");
    CHECK_NOTHROW(parseScene(replaced(explicitBasis, "\"look\": [1, 0, 0]", "\"look\": [0, 0, 1]"), "ok.json"));
}

TEST_CASE("SceneLoader, an absurd image size is refused", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"width\": 64", "\"width\": 100000")) ==
          "bad.json:2: image.width: expected a whole number from 2 to 8192, got 100000");
    CHECK(errorOf(replaced(kValid, "\"height\": 48", "\"height\": 1.5")) ==
          "bad.json:2: image.height: expected a whole number from 2 to 8192, got 1.5");
    CHECK(errorOf(replaced(kValid, "\"height\": 48", "\"height\": 0")) ==
          "bad.json:2: image.height: expected a whole number from 2 to 8192, got 0");
}

TEST_CASE("SceneLoader, an unreadable mesh is named", "[scene][error]")
{
    TempDir dir;
    const std::string meshScene = replaced(kValid, "\"triangles\": [", "\"meshes\": [{\"file\": \"m.obj\", \"color\": [1, 1, 1]}],\n  \"triangles\": [");
    const std::string scenePath = dir.write("s.json", meshScene);
    const std::string objPath = (dir.path / "m.obj").string();

    SECTION("missing")
    {
        CHECK_THROWS_WITH(loadScene(scenePath), scenePath + ":9: meshes[0].file: cannot read mesh " + objPath + ": no such file");
    }
    SECTION("no faces")
    {
        dir.write("m.obj", "v 0 0 0\nv 1 0 0\n");
        CHECK_THROWS_WITH(loadScene(scenePath), scenePath + ":9: meshes[0].file: mesh " + objPath + " has no faces");
    }
    SECTION("a face refers to a missing vertex")
    {
        dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
        CHECK_THROWS_WITH(loadScene(scenePath), Contains(scenePath + ":9: meshes[0].file: ") && Contains(objPath));
    }
    SECTION("a folder instead of a file")
    {
        std::filesystem::create_directories(dir.path / "m.obj");
        CHECK_THROWS_WITH(loadScene(scenePath), Contains("cannot read mesh " + objPath));
    }
    SECTION("a valid mesh loads")
    {
        dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
        const Scene s = loadScene(scenePath);
        REQUIRE(s.meshes.size() == 1);
        CHECK(s.meshes[0].triangles.size() == 2);  // the quad is triangulated
    }
}

TEST_CASE("SceneLoader, a number too large for a float is refused", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": 1e999")) == "bad.json: not a usable number: number overflow parsing '1e999'");
}
