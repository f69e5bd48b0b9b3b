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


// A precision scene (small_sphere_far_away, far_from_origin), against the solution in double.
// Float's rounding there speckles the shading of an object wherever any float formula puts it,
// but leaves its outline in place; a mistake moves the outline (r not squared) or spoils the
// shading far beyond the speckles (the farther root). So the points are the lower of two scores:
// the outline (the share of object pixels where one image shows an object and the other the
// background, beyond twice the float solution's own share), and the shading (the share of object
// pixels that differ, beyond the rubric's allowance times the float solution's own share). The
// bonus: the share of the pixels the float solution gets wrong that this image gets right (a
// numerically stable routine earns it).
struct PrecisionScore {
    double score = 0, bonus = 0;
    double outline = 0, floatOutline = 0;  // shares of the object pixels with an object in one image only
    double shading = 0, floatShading = 0;  // shares of the object pixels whose colour differs (this, the float solution)
    double rightWhereFloatWrong = 0;       // of the object pixels float gets wrong, the share this gets right
    long floatWrong = 0;                   // how many pixels that is
};
PrecisionScore precisionScore(const Comparison& imageVsTruth, const Comparison& floatVsTruth, const Image& image,
                              const Image& floatSolution, const Image& truth, Color background, const Rubric& rubric,
                              double points);

// The timed scenes: `count` variations of the speed scene grader/speed/<name>.json drawn afresh from
// the run's seed, written into dir as speed_<name>_K.json (group "speed"). Each keeps a random
// part of the scene's spheres and triangles (about three in four: how many changes with the seed)
// and gets the view and the light of a variation, at the variations' size, so that no render can
// tell a timed scene by its shape counts, its file or its size.
std::vector<SceneJob> prepareSpeedVariations(const std::string& repoRoot, const std::string& dir, const std::string& name,
                                             std::uint64_t seed, int count, int size);

}  // namespace rt::grading
