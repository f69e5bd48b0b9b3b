#include "rubric.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

namespace rt::grading {

using nlohmann::json;

bool Rubric::isStabilityScene(const std::string& scene) const
{
    return std::find(stabilityScenes.begin(), stabilityScenes.end(), scene) != stabilityScenes.end();
}

double Rubric::publicScenePoints(const std::string& scene) const
{
    if (isStabilityScene(scene)) return stabilityScenePoints;
    if (const auto it = sceneOverrides.find(scene); it != sceneOverrides.end()) return it->second;
    return scenePoints;
}

double Rubric::testCasePoints(const std::string& name, Group group, bool hidden) const
{
    if (const auto it = testOverrides.find(name); it != testOverrides.end()) return it->second;
    const auto& table = hidden ? hiddenTestPoints : testPoints;
    const auto it = table.find(group);
    return it != table.end() ? it->second : 0;
}

const std::vector<Group>& testGroups()
{
    static const std::vector<Group> groups = {Group::Sphere, Group::Triangle, Group::Robustness, Group::Stability};
    return groups;
}

namespace {

std::string number(double x)
{
    std::string s = std::to_string(x);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
}

// One JSON object of the rubric: every field read is required, and finish() refuses the fields
// that were not read.
class Object {
public:
    Object(const std::string& file, const std::string& where, const json& j) : file_(file), where_(where), j_(j)
    {
        if (!j_.is_object()) fail("", "expected an object");
    }

    [[noreturn]] void fail(const std::string& key, const std::string& what) const
    {
        std::string field = where_;
        if (!key.empty()) field += (field.empty() ? "" : ".") + key;
        throw std::runtime_error(file_ + ": " + (field.empty() ? "" : field + ": ") + what);
    }

    const json& field(const std::string& key, const std::string& expected)
    {
        read_.insert(key);
        if (!j_.contains(key)) fail(key, "missing (expected " + expected + ")");
        return j_.at(key);
    }

    double number(const std::string& key, double lo, double hi)
    {
        const std::string expected = "a number in [" + grading::number(lo) + ", " + grading::number(hi) + "]";
        const json& v = field(key, expected);
        if (!v.is_number()) fail(key, "expected " + expected + ", got " + v.dump());
        const double x = v.get<double>();
        if (!(x >= lo && x <= hi)) fail(key, "expected " + expected + ", got " + v.dump());
        return x;
    }

    int integer(const std::string& key, int lo, int hi)
    {
        const double x = number(key, lo, hi);
        if (x != double(int(x))) fail(key, "expected a whole number, got " + grading::number(x));
        return int(x);
    }

    std::string text(const std::string& key)
    {
        const json& v = field(key, "a string");
        if (!v.is_string() || v.get<std::string>().empty()) fail(key, "expected a non-empty string, got " + v.dump());
        return v.get<std::string>();
    }

    std::vector<std::string> texts(const std::string& key)
    {
        const json& v = field(key, "a list of strings");
        if (!v.is_array()) fail(key, "expected a list of strings, got " + v.dump());
        std::vector<std::string> out;
        for (const json& s : v) {
            if (!s.is_string()) fail(key, "expected a list of strings, got " + s.dump() + " in it");
            out.push_back(s.get<std::string>());
        }
        return out;
    }

    Object object(const std::string& key)
    {
        const json& v = field(key, "an object");
        if (!v.is_object()) fail(key, "expected an object, got " + v.dump());
        return Object(file_, where_.empty() ? key : where_ + "." + key, v);
    }

    // A table name -> points (test or scene names): every entry is a number.
    std::map<std::string, double> table(const std::string& key)
    {
        Object o = object(key);
        std::map<std::string, double> out;
        for (auto it = o.j_.begin(); it != o.j_.end(); ++it) out[it.key()] = o.number(it.key(), 0, 1000);
        o.finish();
        return out;
    }

    void finish() const
    {
        std::vector<std::string> known(read_.begin(), read_.end());
        for (auto it = j_.begin(); it != j_.end(); ++it) {
            if (read_.count(it.key())) continue;
            std::string list;
            for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
            fail(it.key(), "unknown field (the fields here are: " + list + ")");
        }
    }

private:
    std::string file_, where_;
    const json& j_;
    std::set<std::string> read_;
};

Band band(Object& o, const std::string& what)
{
    Band b;
    b.fullAt = o.number("full_marks_at_most", 0, 1);
    b.zeroFrom = o.number("zero_marks_from", 0, 1);
    if (b.zeroFrom <= b.fullAt)
        o.fail("zero_marks_from", "must be above full_marks_at_most (" + what + ")");
    return b;
}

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
    Rubric rubric;
    rubric.path = path;
    Object top(path, "", j);
    top.text("about");

    Object cmp = top.object("comparison");
    rubric.pixelThreshold = float(cmp.number("pixel_threshold", 0, 1));
    rubric.image = band(cmp, "the share of an image's differing pixels");
    rubric.referenceThreshold = float(cmp.number("reference_threshold", 0, 1));
    rubric.stabilityAllowance = cmp.number("stability_allowance", 1, 100);
    cmp.finish();

    Object groups = top.object("groups");
    for (const Group group : testGroups()) {
        Object g = groups.object(toText(group));
        rubric.groupTitles[group] = g.text("title");
        rubric.testPoints[group] = g.number("test", 0, 1000);
        rubric.hiddenTestPoints[group] = g.number("hidden_test", 0, 1000);
        if (routineOf(group)) rubric.differentialPoints[group] = g.number("differential", 0, 1000);
        if (group == Group::Stability) {
            rubric.stabilityScenePoints = g.number("scene", 0, 1000);
            rubric.stabilityVariationPoints = g.number("variation", 0, 1000);
            rubric.stabilityBonus = g.number("bonus", 0, 1000);
            rubric.stabilityScenes = g.texts("scenes");
        }
        g.finish();
    }
    Object scenes = groups.object(toText(Group::Scenes));
    rubric.groupTitles[Group::Scenes] = scenes.text("title");
    rubric.scenePoints = scenes.number("scene", 0, 1000);
    rubric.hiddenScenePoints = scenes.number("hidden_scene", 0, 1000);
    rubric.variationPoints = scenes.number("variation", 0, 1000);
    scenes.finish();
    groups.finish();

    rubric.testOverrides = top.table("tests");
    rubric.sceneOverrides = top.table("scenes");
    rubric.variationSize = top.integer("variation_size", 16, 4096);

    Object diff = top.object("differential");
    rubric.differentialRays = diff.integer("rays", 10, 1000000);
    rubric.edgeRays = diff.integer("edge_rays", 0, 100000);
    rubric.differential = band(diff, "the share of disagreeing rays");
    diff.finish();

    Object speed = top.object(toText(Group::Speed));
    rubric.groupTitles[Group::Speed] = speed.text("title");
    rubric.speedPoints = speed.number("points", 0, 1000);
    rubric.speedMaxRatio = speed.number("max_ratio", 0.01, 1000);
    rubric.speedScene = speed.text("scene");
    rubric.speedSamples = speed.integer("samples", 1, 50);
    speed.finish();

    Object diagnosis = top.object("diagnosis");
    rubric.minAgreement = diagnosis.number("min_agreement", 0, 1);
    diagnosis.finish();

    Object limits = top.object("limits");
    rubric.compileSeconds = limits.number("compile_seconds", 1, 3600);
    rubric.renderFactor = limits.number("render_factor", 1, 1000);
    rubric.renderMinSeconds = limits.number("render_min_seconds", 0.1, 3600);
    rubric.querySeconds = limits.number("query_seconds", 0.1, 600);
    rubric.memoryBytes = std::size_t(limits.integer("memory_mib", 64, 1 << 20)) << 20;
    limits.finish();
    top.finish();
    return rubric;
}

}  // namespace rt::grading
