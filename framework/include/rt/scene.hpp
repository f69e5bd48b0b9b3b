#pragma once
// A scene holds only what the assignment's scenes require: the image size, the camera, one point
// light, the background colour, and coloured spheres, triangles and triangle meshes.
#include <stdexcept>
#include <string>
#include <vector>

#include "rt/bvh.hpp"
#include "rt/camera.hpp"
#include "rt/geometry.hpp"

namespace rt {

struct PointLight {
    vec3 position{0};
};

struct SceneSphere {
    Sphere shape;
    vec3 color{1};
};

struct SceneTriangle {
    Triangle shape;
    vec3 color{1};
};

struct Mesh {
    std::string file;              // where it was loaded from, for messages
    std::vector<Triangle> triangles;
    vec3 color{1};
    Bvh bvh;                       // over `triangles`; built by the loader
};

struct Scene {
    std::string name;  // the scene file's stem
    int width = 512;
    int height = 512;
    Camera camera;
    PointLight light;
    vec3 background{0};
    std::vector<SceneSphere> spheres;
    std::vector<SceneTriangle> triangles;
    std::vector<Mesh> meshes;

    std::size_t triangleCount() const;
};

// A scene file that cannot be used. what() names the file, the line where there is one, and
// what was expected, e.g. "scenes/x.json:12: spheres[0].radius: expected a number > 0, got -1".
class SceneError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Loads a scene file (JSON, see docs/scene-format.md). Throws SceneError; never returns a
// partly loaded scene. Time and memory are linear in the file: deep nesting, oversized entries,
// duplicate fields and numbers that rt::real cannot hold are refused where they occur, and a path
// that is not a regular file (a folder, a device, a FIFO) is refused without being opened.
Scene loadScene(const std::string& path);

// The same, from text in memory; `path` names it in messages and anchors relative mesh paths.
Scene parseScene(const std::string& text, const std::string& path);

// Limits the loader enforces, so that a typo cannot ask for a 100000 x 100000 image, nor a
// hostile file for unbounded time or memory.
inline constexpr int kMaxImageSide = 8192;
inline constexpr std::size_t kMaxMeshTriangles = 5'000'000;
inline constexpr int kMaxNesting = 64;              // arrays and objects in each other; a scene needs 5
inline constexpr std::size_t kMaxEntryValues = 256;  // in one top-level field or one sphere, triangle or mesh

}  // namespace rt
