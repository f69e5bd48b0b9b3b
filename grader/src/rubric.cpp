#include "rubric.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rt::grading {

using nlohmann::json;

double Rubric::imageScore(double fraction, double points) const
{
    if (fraction <= fullMarksAtMost) return points;
    if (fraction >= zeroMarksFrom) return 0;
    return points * (zeroMarksFrom - fraction) / (zeroMarksFrom - fullMarksAtMost);
}

double Rubric::isStabilityScene(const std::string& name) const
{
    return std::find(stabilityScenes.begin(), stabilityScenes.end(), name) != stabilityScenes.end();
}

namespace {

struct Reader {
    const std::string& path;
    double number(const json& j, const std::string& where, const char* key, double fallback, double lo, double hi)
    {
        if (!j.contains(key)) return fallback;
        const json& v = j.at(key);
        if (!v.is_number()) throw std::runtime_error(path + ": " + where + key + ": expected a number");
        const double x = v.get<double>();
        if (!(x >= lo && x <= hi))
            throw std::runtime_error(path + ": " + where + key + ": expected a number in [" + std::to_string(lo) + ", " +
                                     std::to_string(hi) + "], got " + v.dump());
        return x;
    }
    const json& object(const json& j, const char* key, const std::string& where)
    {
        static const json empty = json::object();
        if (!j.contains(key)) return empty;
        if (!j.at(key).is_object()) throw std::runtime_error(path + ": " + where + key + ": expected an object");
        return j.at(key);
    }
};

}  // namespace

Rubric loadRubric(const std::string& path)
{
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read the rubric");
    json j;
    try {
        j = json::parse(in);
    } catch (const json::parse_error& e) {
        throw std::runtime_error(path + ": not valid JSON: " + e.what());
    }
    Reader r{path};
    Rubric rubric;
    const json& cmp = r.object(j, "comparison", "");
    rubric.pixelThreshold = float(r.number(cmp, "comparison.", "pixel_threshold", rubric.pixelThreshold, 0, 1));
    rubric.fullMarksAtMost = r.number(cmp, "comparison.", "full_marks_at_most", rubric.fullMarksAtMost, 0, 1);
    rubric.zeroMarksFrom = r.number(cmp, "comparison.", "zero_marks_from", rubric.zeroMarksFrom, 0, 1);
    rubric.referenceThreshold = float(r.number(cmp, "comparison.", "reference_threshold", rubric.referenceThreshold, 0, 1));
    rubric.stabilityAllowance = r.number(cmp, "comparison.", "stability_allowance", rubric.stabilityAllowance, 1, 100);
    if (rubric.zeroMarksFrom <= rubric.fullMarksAtMost)
        throw std::runtime_error(path + ": comparison.zero_marks_from must be above full_marks_at_most");

    const json& groups = r.object(j, "groups", "");
    const char* names[3] = {"sphere", "triangle", "stability"};
    for (int i = 0; i < 3; ++i) {
        const json& g = r.object(groups, names[i], "groups.");
        const std::string where = std::string("groups.") + names[i] + ".";
        rubric.testPoints[i] = r.number(g, where, "test", rubric.testPoints[i], 0, 1000);
        rubric.hiddenTestPoints[i] = r.number(g, where, "hidden_test", rubric.testPoints[i], 0, 1000);
        if (i < 2) rubric.differentialPoints[i] = r.number(g, where, "differential", rubric.differentialPoints[i], 0, 1000);
        if (g.contains("title")) rubric.groupTitles[names[i]] = g.at("title").get<std::string>();
    }
    const json& scenes = r.object(groups, "scenes", "groups.");
    rubric.scenePoints = r.number(scenes, "groups.scenes.", "scene", rubric.scenePoints, 0, 1000);
    rubric.hiddenScenePoints = r.number(scenes, "groups.scenes.", "hidden_scene", rubric.hiddenScenePoints, 0, 1000);
    rubric.variationPoints = r.number(scenes, "groups.scenes.", "variation", rubric.variationPoints, 0, 1000);
    if (scenes.contains("title")) rubric.groupTitles["scenes"] = scenes.at("title").get<std::string>();
    const json& stability = r.object(groups, "stability", "groups.");
    rubric.stabilityScenePoints = r.number(stability, "groups.stability.", "scene", rubric.stabilityScenePoints, 0, 1000);
    if (stability.contains("scenes")) {
        for (const json& s : stability.at("scenes")) {
            if (!s.is_string()) throw std::runtime_error(path + ": groups.stability.scenes: expected scene names");
            rubric.stabilityScenes.push_back(s.get<std::string>());
        }
    }
    for (const auto& [key, table] : {std::pair{"tests", &rubric.testOverrides}, std::pair{"scenes", &rubric.sceneOverrides}}) {
        const json& o = r.object(j, key, "");
        for (auto it = o.begin(); it != o.end(); ++it) (*table)[it.key()] = r.number(o, std::string(key) + ".", it.key().c_str(), 0, 0, 1000);
    }
    rubric.variationSize = int(r.number(j, "", "variation_size", rubric.variationSize, 16, 4096));
    rubric.differentialRays = int(r.number(j, "", "differential_rays", rubric.differentialRays, 10, 1e6));
    rubric.rendersPerScene = int(r.number(j, "", "renders_per_scene", rubric.rendersPerScene, 1, 15));
    const json& speed = r.object(j, "speed", "");
    rubric.speedPoints = r.number(speed, "speed.", "points", rubric.speedPoints, 0, 1000);
    rubric.speedMaxRatio = r.number(speed, "speed.", "max_ratio", rubric.speedMaxRatio, 0.01, 1000);
    if (speed.contains("title")) rubric.groupTitles["speed"] = speed.at("title").get<std::string>();
    rubric.minAgreement = r.number(r.object(j, "diagnosis", ""), "diagnosis.", "min_agreement", rubric.minAgreement, 0, 1);
    const json& limits = r.object(j, "limits", "");
    rubric.compileSeconds = r.number(limits, "limits.", "compile_seconds", rubric.compileSeconds, 1, 3600);
    rubric.renderFactor = r.number(limits, "limits.", "render_factor", rubric.renderFactor, 1, 1000);
    rubric.renderMinSeconds = r.number(limits, "limits.", "render_min_seconds", rubric.renderMinSeconds, 0.1, 3600);
    rubric.querySeconds = r.number(limits, "limits.", "query_seconds", rubric.querySeconds, 0.1, 600);
    rubric.memoryBytes = std::size_t(r.number(limits, "limits.", "memory_mib", 2048, 64, 1 << 20)) << 20;
    return rubric;
}

}  // namespace rt::grading
