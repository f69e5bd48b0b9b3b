#include "grade_rule.hpp"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt/compare.hpp"
#include "rt/files.hpp"  // format
#if RT_PREVIEW_HAVE_GRADER
#include "rubric.hpp"
#include "scoring.hpp"
#endif

namespace rt::preview {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

#if !RT_PREVIEW_HAVE_GRADER
// grading.json, the handout's public part of the rubric: every field required, none unknown.
struct PublicRule {
    float pixelThreshold = 0;
    grading::Band image;
    double scenePoints = 0, precisionScenePoints = 0;
    std::map<std::string, double> scenes;
    std::vector<std::string> precisionScenes;
};

PublicRule readPublicRule(const fs::path& path)
{
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path.string() + ": cannot be read");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::parse_error& e) {
        throw std::runtime_error(path.string() + ": not valid JSON: " + e.what());
    }
    if (!j.is_object()) throw std::runtime_error(path.string() + ": expected an object");
    const std::set<std::string> known = {"about", "pixel_threshold", "full_marks_at_most", "zero_marks_from", "scene_points",
                                         "scenes", "precision_scenes", "precision_scene_points"};
    for (auto it = j.begin(); it != j.end(); ++it)
        if (!known.count(it.key())) throw std::runtime_error(path.string() + ": " + it.key() + ": unknown field");
    auto field = [&](const char* key) -> const json& {
        if (!j.contains(key)) throw std::runtime_error(path.string() + ": " + key + ": missing");
        return j.at(key);
    };
    auto number = [&](const json& v, const std::string& key, double lo, double hi) {
        if (!v.is_number() || !(v.get<double>() >= lo && v.get<double>() <= hi))
            throw std::runtime_error(path.string() + ": " + key + ": expected a number in [" + std::to_string(lo) + ", " +
                                     std::to_string(hi) + "], got " + v.dump());
        return v.get<double>();
    };
    PublicRule r;
    field("about");
    r.pixelThreshold = float(number(field("pixel_threshold"), "pixel_threshold", 0, 1));
    r.image.fullAt = number(field("full_marks_at_most"), "full_marks_at_most", 0, 1);
    r.image.zeroFrom = number(field("zero_marks_from"), "zero_marks_from", 0, 1);
    if (r.image.zeroFrom <= r.image.fullAt)
        throw std::runtime_error(path.string() + ": zero_marks_from: must be above full_marks_at_most");
    r.scenePoints = number(field("scene_points"), "scene_points", 0, 1000);
    r.precisionScenePoints = number(field("precision_scene_points"), "precision_scene_points", 0, 1000);
    const json& scenes = field("scenes");
    if (!scenes.is_object()) throw std::runtime_error(path.string() + ": scenes: expected an object of scene names and points");
    for (auto it = scenes.begin(); it != scenes.end(); ++it)
        r.scenes[it.key()] = number(it.value(), "scenes." + it.key(), 0, 1000);
    const json& precision = field("precision_scenes");
    if (!precision.is_array()) throw std::runtime_error(path.string() + ": precision_scenes: expected a list of scene names");
    for (const json& name : precision) {
        if (!name.is_string()) throw std::runtime_error(path.string() + ": precision_scenes: expected scene names, got " + name.dump());
        r.precisionScenes.push_back(name.get<std::string>());
    }
    return r;
}
#endif

const char* const kPrecisionNote =
    "a precision scene: the grader scores it against the solution in double, by its outline and its shading beyond "
    "float's own error (docs/grading.md, \"Precision scenes\"); the reference image is the solution in float, so this "
    "count is against float and is not that grade";

}  // namespace

std::string gradingLine(const std::string& scene, const Grading& g)
{
    const long objects = std::max<long>(g.foreground, g.total / 100);
    const std::string counts = format("%ld pixels differ, %.3f%% of the %ld object pixels", g.differing, 100 * g.share, objects);
    std::string grade;
    if (!g.graded)
        grade = counts + "; no grade";
    else if (g.full())
        grade = format("within tolerance, full marks: %.2f of %g (", g.score, g.points) + counts + ")";
    else
        grade = counts + format(": grade %.2f of %g", g.score, g.points);
    std::string line = scene + " against " + g.truth + ", as the grader counts: " + grade;
    if (g.precision)
        line += format(" (precision scene: outline %.3f%%, float's own %.3f%%; bonus %.2f)", 100 * g.outline,
                       100 * g.floatOutline, g.bonus);
    if (!g.note.empty()) line += " [" + g.note + "]";
    return line;
}

std::string gradingRecord(const std::string& scene, const Grading& g)
{
    return format("rt-preview grade: scene=%s truth=%s differing=%ld object_pixels=%ld share=%.6f graded=%s score=%.3f points=%g",
                  scene.c_str(), g.truth == "the solution in double" ? "solution_double" : g.truth == "the solution" ? "solution" : "reference",
                  g.differing, std::max<long>(g.foreground, g.total / 100), g.share, g.graded ? "yes" : "no", g.score, g.points);
}

struct GradeRule::Rules {
#if RT_PREVIEW_HAVE_GRADER
    grading::Rubric rubric;
#else
    PublicRule rule;
#endif
};

GradeRule::GradeRule() = default;
GradeRule::~GradeRule() = default;
GradeRule::GradeRule(GradeRule&&) noexcept = default;
GradeRule& GradeRule::operator=(GradeRule&&) noexcept = default;

GradeRule GradeRule::load(const fs::path& sourceDir)
{
    GradeRule g;
    auto rules = std::make_unique<Rules>();
#if RT_PREVIEW_HAVE_GRADER
    g.source_ = (sourceDir / "grader" / "rubric.json").string();
    rules->rubric = grading::loadRubric(g.source_);
#else
    const fs::path file = sourceDir / "grading.json";
    g.source_ = file.string();
    if (!fs::exists(file)) {
        g.why_ = "no " + file.string() + " (the grader's image rule; the handout has it)";
        return g;
    }
    rules->rule = readPublicRule(file);
#endif
    g.rules_ = std::move(rules);
    return g;
}

bool GradeRule::available() const { return rules_ != nullptr; }

bool GradeRule::kit() const
{
#if RT_PREVIEW_HAVE_GRADER
    return available();
#else
    return false;
#endif
}

float GradeRule::pixelThreshold() const
{
    if (!rules_) return 0;
#if RT_PREVIEW_HAVE_GRADER
    return rules_->rubric.pixelThreshold;
#else
    return rules_->rule.pixelThreshold;
#endif
}

bool GradeRule::isStability(const std::string& scene) const
{
    if (!rules_) return false;
#if RT_PREVIEW_HAVE_GRADER
    return rules_->rubric.isStabilityScene(scene);
#else
    const auto& list = rules_->rule.precisionScenes;
    return std::find(list.begin(), list.end(), scene) != list.end();
#endif
}

double GradeRule::points(const std::string& scene) const
{
    if (!rules_) return 0;
#if RT_PREVIEW_HAVE_GRADER
    return rules_->rubric.publicScenePoints(scene);
#else
    if (isStability(scene)) return rules_->rule.precisionScenePoints;
    const auto it = rules_->rule.scenes.find(scene);
    return it != rules_->rule.scenes.end() ? it->second : rules_->rule.scenePoints;
#endif
}

Grading GradeRule::grade(const std::string& scene, const Image& image, const Image& truth, const std::string& truthName,
                         Color background, const Image* floatSolution, const Image* doubleTruth) const
{
    Grading g;
    if (!rules_ || image.width() != truth.width() || image.height() != truth.height()) return g;
    const float t = pixelThreshold();
    const grading::Comparison c = grading::compareImages(image, truth, t);
    g.valid = true;
    g.truth = truthName;
    g.differing = c.differing;
    g.total = c.total;
    g.foreground = grading::foreground(image, truth, background, t);
    g.share = grading::objectFraction(c, image, truth, background, t);
    g.points = points(scene);
    if (isStability(scene)) {
#if RT_PREVIEW_HAVE_GRADER
        const auto sized = [&](const Image* i) { return i && i->width() == image.width() && i->height() == image.height(); };
        if (sized(floatSolution) && sized(doubleTruth)) {
            const grading::Comparison mine = doubleTruth == &truth ? c : grading::compareImages(image, *doubleTruth, t);
            const grading::Comparison floats = grading::compareImages(*floatSolution, *doubleTruth, t);
            const grading::PrecisionScore p = grading::precisionScore(mine, floats, image, *floatSolution, *doubleTruth,
                                                                      background, rules_->rubric, g.points);
            g.graded = true;
            g.precision = true;
            g.score = p.score + p.bonus;
            g.bonus = p.bonus;
            g.outline = p.outline;
            g.floatOutline = p.floatOutline;
            if (doubleTruth != &truth) g.note = "graded against the solution in double, as rt-grade grades this precision scene";
            return g;
        }
#endif
        g.note = kPrecisionNote;
        return g;
    }
    g.graded = true;
#if RT_PREVIEW_HAVE_GRADER
    g.score = rules_->rubric.imageScore(g.share, g.points);
#else
    g.score = rules_->rule.image.score(g.share, g.points);
#endif
    return g;
}

}  // namespace rt::preview
