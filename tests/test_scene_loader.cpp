// The scene loader: every fixed scene loads, and every kind of bad scene gets an error that names
// the file, the line and what was expected.
#include "catch_compat.hpp"

#include <filesystem>
#include <fstream>
#include <type_traits>

#include <sys/stat.h>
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

// What the loader says every number must be, in the precision this build renders in.
const bool kFloat = std::is_same_v<real, float>;
const std::string kRange = kFloat ? "a finite number in float (magnitude at most 3.4e38)"
                                  : "a finite number in double (magnitude at most 1.8e308)";

std::string repeated(const std::string& s, int n)
{
    std::string out;
    out.reserve(s.size() * std::size_t(n));
    for (int i = 0; i < n; ++i) out += s;
    return out;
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
        CHECK_THROWS_WITH(loadScene(scenePath), scenePath + ":9: meshes[0].file: cannot read mesh " + objPath + ": is a folder");
    }
    SECTION("a FIFO, refused without waiting for a writer")
    {
        REQUIRE(::mkfifo(objPath.c_str(), 0600) == 0);
        CHECK_THROWS_WITH(loadScene(scenePath), scenePath + ":9: meshes[0].file: cannot read mesh " + objPath + ": is a FIFO");
    }
    SECTION("a device, refused without reading it")
    {
        const std::string devScene = dir.write("dev.json", replaced(meshScene, "\"m.obj\"", "\"/dev/zero\""));
        CHECK_THROWS_WITH(loadScene(devScene), devScene + ":9: meshes[0].file: cannot read mesh /dev/zero: is a device");
    }
    SECTION("a vertex that is not a finite number")
    {
        for (const std::string bad : {"nan", "inf", "-infinity", "NaN", "1e400", "0x10", "1.5.2"}) {
            INFO(bad);
            dir.write("m.obj", "# a triangle\nv 0 0 0\nv 1 " + bad + " 0\nv 0 1 0\nf 1 2 3\n");
            CHECK_THROWS_WITH(loadScene(scenePath), scenePath + ":9: meshes[0].file: mesh " + objPath +
                                                        ":3: vertex 2: expected " + kRange + ", got " + bad);
        }
        // Too small to tell from 0 is 0, as in the scene file.
        dir.write("m.obj", "v 0 0 0\nv 1 1e-400 0\nv 0 1 0\nf 1 2 3\n");
        CHECK(loadScene(scenePath).meshes[0].triangles[0].p[1] == vec3(1, 0, 0));
        dir.write("m.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n");
        CHECK_THROWS_WITH(loadScene(scenePath),
                          scenePath + ":9: meshes[0].file: mesh " + objPath + ":2: vertex 2: expected 3 coordinates, got 2");
        if (kFloat) {
            dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1e39 0\nf 1 2 3\n");
            CHECK_THROWS_WITH(loadScene(scenePath), scenePath + ":9: meshes[0].file: mesh " + objPath +
                                                        ":3: vertex 3: expected " + kRange + ", got 1e39");
        }
    }
    SECTION("a valid mesh loads")
    {
        dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
        const Scene s = loadScene(scenePath);
        REQUIRE(s.meshes.size() == 1);
        CHECK(s.meshes[0].triangles.size() == 2);  // the quad is triangulated
    }
}

TEST_CASE("SceneLoader, a number beyond double's range is refused with its line and field", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": 1e999")) ==
          "bad.json:7: spheres[0].radius: expected " + kRange + ", got 1e999");
    CHECK(errorOf(replaced(kValid, "[0.1, 0.1, 0.15]", "[0.1, -1e400, 0.15]")) ==
          "bad.json:5: background[1]: expected " + kRange + ", got -1e400");
    const std::string huge = "1" + std::string(400, '0');
    CHECK(errorOf(replaced(kValid, "\"width\": 64", "\"width\": " + huge)) ==
          "bad.json:2: image.width: expected " + kRange + ", got " + huge);
    // Too small to tell from 0 is 0, as in any JSON reader; the radius check then names it.
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": 1e-400")) ==
          "bad.json:7: spheres[0].radius: expected a number > 0, got 1e-400");
}

TEST_CASE("SceneLoader, a number the build's precision cannot hold is refused", "[scene][error]")
{
    const std::string farCentre = replaced(kValid, "\"center\": [0, 0, 0]", "\"center\": [1e39, 0, 0]");
    const std::string hugeRadius = replaced(kValid, "\"radius\": 1", "\"radius\": 1e30");
    if (kFloat) {
        CHECK(errorOf(farCentre) == "bad.json:7: spheres[0].center[0]: expected " + kRange + ", got 1e39");
        // r² = 1e60 overflows float: the sphere would vanish from every render.
        CHECK(errorOf(hugeRadius) ==
              "bad.json:7: spheres[0].radius: expected a radius whose square is finite in float (at most 1.8e19), got 1e30");
        CHECK(errorOf(replaced(kValid, "[3, 4, 5]", "[3, -4e38, 5]")) ==
              "bad.json:4: light.position[1]: expected " + kRange + ", got -4e38");
    } else {
        CHECK(parseScene(farCentre, "ok.json").spheres[0].shape.center.x == real(1e39));
        CHECK(parseScene(hugeRadius, "ok.json").spheres[0].shape.radius == real(1e30));
        CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": 1e200")) ==
              "bad.json:7: spheres[0].radius: expected a radius whose square is finite in double (at most 1.3e154), got 1e200");
    }
}

TEST_CASE("SceneLoader, a duplicate field is refused at its own line", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "\"radius\": 1, ", "\"radius\": 1,\n     \"radius\": 2, ")) ==
          "bad.json:8: spheres[0].radius: duplicate field (first given on line 7)");
    CHECK(errorOf(replaced(kValid, "\"half_angle\": 30}", "\"half_angle\": 30,\n    \"eye\": [0, 0, 5]}")) ==
          "bad.json:4: camera.eye: duplicate field (first given on line 3)");
    CHECK(errorOf(replaced(kValid, "  \"background\"", "  \"light\": {\"position\": [0, 0, 9]},\n  \"background\"")) ==
          "bad.json:5: light: duplicate field (first given on line 4)");
}

TEST_CASE("SceneLoader, nesting deeper than a scene needs is refused at once", "[scene][error]")
{
    const int n = 100000;
    {
        // The 65th level, 63 '[' after {"spheres": (12 characters).
        CHECK(errorOf("{\"spheres\": " + repeated("[", n) + repeated("]", n) + "}") ==
              "bad.json:1:76: expected at most 64 levels of arrays and objects nested in each other (a scene needs 5)");
        CHECK(errorOf(repeated("[", n) + repeated("]", n)) ==
              "bad.json:1:1: expected an object {...} at the top of the file, got '['");
        // The 65th level, after {"camera":  (11 characters) and 63 times {"eye":  (8 characters).
        CHECK(errorOf("{\"camera\": " + repeated("{\"eye\": ", 10000) + "0" + repeated("}", 10000) + "}") ==
              "bad.json:1:516: expected at most 64 levels of arrays and objects nested in each other (a scene needs 5)");
    }

    // Within the limit, the value is read and refused for what it is.
    CHECK(errorOf(replaced(kValid, "\"center\": [0, 0, 0]", "\"center\": " + repeated("[", 60) + repeated("]", 60))) ==
          "bad.json:7: spheres[0].center: expected an array of 3 numbers, got [[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[[...");
}

TEST_CASE("SceneLoader, an entry larger than any scene needs is refused as it is read", "[scene][error]")
{
    std::string numbers = "0";
    for (int i = 1; i < 100000; ++i) numbers += ", " + std::to_string(i);
    CHECK(errorOf(replaced(kValid, "\"center\": [0, 0, 0]", "\"center\": [" + numbers + "]")) ==
          "bad.json:7: spheres[0]: expected at most 256 values in one entry, got more (a triangle, as large as a scene's entries get, has 18)");
    CHECK(errorOf(replaced(kValid, "[3, 4, 5]", "[" + numbers + "]")) ==
          "bad.json:4: light: expected at most 256 values in one entry, got more (a triangle, as large as a scene's entries get, has 18)");
    CHECK(errorOf(replaced(kValid, "    {\"center\"", "    " + numbers + ",\n    {\"center\"")) ==
          "bad.json:7: spheres[0]: expected an object, got 0");
}

TEST_CASE("SceneLoader, many spheres load in order, and a bad one is named by index and line", "[scene]")
{
    const std::string head = kValid.substr(0, kValid.find("    {\"center\""));
    const std::string tail = kValid.substr(kValid.find("\n  ],\n  \"triangles\""));
    std::string list;
    for (int i = 0; i < 1000; ++i)
        list += std::string(i ? ",\n" : "") + "    {\"center\": [" + std::to_string(i) + ", 0, 0], \"radius\": 0.5, \"color\": [1, 1, 1]}";
    const Scene s = parseScene(head + list + tail, "many.json");
    REQUIRE(s.spheres.size() == 1000);
    CHECK(s.spheres[0].shape.center.x == 0);
    CHECK(s.spheres[999].shape.center.x == 999);
    CHECK(s.triangles.size() == 1);

    const std::string bad = replaced(head + list + tail, "[700, 0, 0], \"radius\": 0.5", "[700, 0, 0], \"radius\": -0.5");
    CHECK(errorOf(bad) == "bad.json:" + std::to_string(7 + 700) + ": spheres[700].radius: expected a number > 0, got -0.5");
}

TEST_CASE("SceneLoader, not valid JSON names the line and column of the fault", "[scene][error]")
{
    CHECK(errorOf(replaced(kValid, "[0.1, 0.1, 0.15]", "[0.1, 0.1, 0.15,]")) ==
          "bad.json:5:33: not valid JSON: expected a value (an object, array, string, number, true, false or null), got ']'");
    CHECK(errorOf(replaced(kValid, "\"half_angle\": 30}", "\"half_angle\": 30,}")) ==
          "bad.json:3:87: not valid JSON: expected a field name in double quotes, got '}'");
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": 01")) ==
          "bad.json:7:38: not valid JSON: expected ',' or '}' after a member of an object, got '1'");
    CHECK(errorOf(replaced(kValid, "\"radius\": 1", "\"radius\": \"one\n\"")) ==
          "bad.json:7:41: not valid JSON: expected an escape such as \\n instead of a control character in a string, got byte 0x0a");
    CHECK(errorOf(kValid + "\n{}") == "bad.json:13:1: not valid JSON: expected the end of the file after the closing '}', got '{'");
    CHECK(errorOf("") == "bad.json:1:1: not valid JSON: expected an object {...}, got an empty file");
    // The byte-order mark some editors write is not an error.
    CHECK(parseScene("\xEF\xBB\xBF" + kValid, "bom.json").spheres.size() == 1);
}

TEST_CASE("SceneLoader, a scene file that is not a regular file is refused as what it is", "[scene][error]")
{
    TempDir dir;
    const std::string fifo = (dir.path / "s.json").string();
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    CHECK_THROWS_WITH(loadScene(fifo), fifo + ": is a FIFO, expected a scene file (.json)");
    CHECK_THROWS_WITH(loadScene("/dev/zero"), "/dev/zero: is a device, expected a scene file (.json)");
    CHECK_THROWS_WITH(loadScene(dir.path.string()), dir.path.string() + ": is a folder, expected a scene file (.json)");
}

TEST_CASE("SceneLoader, escapes in strings are decoded", "[scene]")
{
    TempDir dir;
    dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const std::string text = replaced(kValid, "\"triangles\": [",
                                      "\"meshes\": [{\"file\": \"\\u006d.\\/obj\", \"color\": [1, 1, 1]}],\n  \"triangles\": [");
    CHECK_THROWS_WITH(parseScene(text, (dir.path / "s.json").string()), Contains("cannot read mesh " + (dir.path / "m./obj").string()));
    const Scene s = parseScene(replaced(text, "\\/", ""), (dir.path / "s.json").string());
    REQUIRE(s.meshes.size() == 1);
    CHECK(s.meshes[0].file == (dir.path / "m.obj").string());
}
