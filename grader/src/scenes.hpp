#pragma once
// The scenes a grading run renders: the fixed public scenes, the hidden ones under
// grader/hidden/scenes, and a variation of each public scene drawn afresh from the run's seed
// (camera turned about its target, light moved), all copied into the run's own folder.
#include <cstdint>
#include <string>
#include <vector>

#include "compare.hpp"
#include "rt/image.hpp"
#include "rubric.hpp"
#include "scoring.hpp"

namespace rt::grading {

enum class SceneKind { Public, Hidden, Variation };
// "scene", "hidden scene", "variation"
std::string toString(SceneKind kind);

struct SceneJob {
    std::string name;       // the scene's stem ("one_sphere")
    SceneKind kind = SceneKind::Public;
    Group group = Group::Scenes;  // Scenes or Stability (a precision scene); Speed for the timed ones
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

// The timed scenes: `count` variations of the speed scene grader/speed/<name>.json drawn afresh from
// the run's seed, written into dir as speed_<name>_K.json (group "speed"). Each keeps a random
// part of the scene's spheres and triangles (about three in four: how many changes with the seed)
// and gets the view and the light of a variation, at the variations' size, so that no render can
// tell a timed scene by its shape counts, its file or its size.
std::vector<SceneJob> prepareSpeedVariations(const std::string& repoRoot, const std::string& dir, const std::string& name,
                                             std::uint64_t seed, int count, int size);

}  // namespace rt::grading
