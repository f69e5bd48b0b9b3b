#pragma once
// The scenes a grading run renders: the fixed public scenes, the hidden ones under
// grader/hidden/scenes, and a variation of each public scene drawn afresh from the run's seed
// (camera turned about its target, light moved), all copied into the run's own folder.
#include <cstdint>
#include <string>
#include <vector>

namespace rt::grading {

enum class SceneKind { Public, Hidden, Variation };
// "scene", "hidden scene", "variation"
std::string toString(SceneKind kind);

struct SceneJob {
    std::string name;       // the scene's stem ("one_sphere")
    SceneKind kind = SceneKind::Public;
    std::string group;      // "scenes" or "stability"
    std::string path;       // the copy the children read
    std::string reference;  // reference_images/<name>.png for a public scene, "" otherwise
    std::string description;
    int width = 0, height = 0;
    bool hasSpheres = false, hasTriangles = false;
    std::string contentHash;  // of the file as written (for caches of mistakes' renders)
};

// Writes the scenes into dir (with a meshes/ folder) and lists them. Throws std::runtime_error
// naming the scene file when one cannot be used.
std::vector<SceneJob> prepareScenes(const std::string& repoRoot, const std::string& dir, std::uint64_t seed,
                                    int variationSize, const std::vector<std::string>& stabilityScenes);

}  // namespace rt::grading
