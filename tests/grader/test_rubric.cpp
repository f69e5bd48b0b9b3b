// grader/rubric.json is the only source of the grader's numbers: the kit's own file loads with
// the values it states, and a misspelt, missing or mistyped field is refused, naming the file and
// the field.
#include "catch_compat.hpp"
#include <cstdio>
#include <fstream>
#include <sys/stat.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <string>

#include "rubric.hpp"

using rt::grading::loadRubric;
using rt::grading::Rubric;
using rt::grading::Group;

namespace {

const std::string kKitRubric = std::string(RT_GRADE_SOURCE_DIR) + "/grader/rubric.json";

nlohmann::json kitRubric()
{
    std::ifstream in(kKitRubric);
    return nlohmann::json::parse(in);
}

// The error loadRubric gives for the kit's rubric changed by `edit`, or "" when it loads.
template <typename Edit>
std::string errorAfter(Edit edit)
{
    nlohmann::json j = kitRubric();
    edit(j);
    // A folder of this process's own: ctest runs the test cases as processes side by side.
    const std::string dir = std::string(RT_GRADE_TEST_DIR) + "/rubric-" + std::to_string(::getpid());
    ::mkdir(dir.c_str(), 0755);
    const std::string path = dir + "/rubric-under-test.json";
    std::ofstream(path) << j.dump(2);
    try {
        loadRubric(path);
    } catch (const std::exception& e) {
        std::remove(path.c_str());
        ::rmdir(dir.c_str());
        return e.what();
    }
    std::remove(path.c_str());
    ::rmdir(dir.c_str());
    return "";
}

}  // namespace

TEST_CASE("rubric: the kit's rubric.json loads with the numbers it states", "[rubric]")
{
    const nlohmann::json j = kitRubric();
    const Rubric r = loadRubric(kKitRubric);
    CHECK(r.renderFactor == j["limits"]["render_factor"].get<double>());
    CHECK(r.renderMinSeconds == j["limits"]["render_min_seconds"].get<double>());
    CHECK(r.querySeconds == j["limits"]["query_seconds"].get<double>());
    CHECK(r.compileSeconds == j["limits"]["compile_seconds"].get<double>());
    CHECK(r.memoryBytes == std::size_t(j["limits"]["memory_mib"].get<int>()) << 20);
    CHECK(r.differentialRays == j["differential"]["rays"].get<int>());
    CHECK(r.edgeRays == j["differential"]["edge_rays"].get<int>());
    CHECK(r.speedScene == j["speed"]["scene"].get<std::string>());
    CHECK(r.testPoints.at(Group::Robustness) == j["groups"]["robustness"]["test"].get<double>());
    CHECK(r.differentialPoints.at(Group::Triangle) == j["groups"]["triangle"]["differential"].get<double>());
    CHECK(r.groupTitles.at(Group::Robustness) == j["groups"]["robustness"]["title"].get<std::string>());
}

TEST_CASE("rubric: a misspelt field is refused with the file and the field", "[rubric]")
{
    const std::string e = errorAfter([](nlohmann::json& j) {
        j["groups"]["sphere"]["hiden_test"] = j["groups"]["sphere"]["hidden_test"];
        j["groups"]["sphere"].erase("hidden_test");
    });
    INFO(e);
    // The missing hidden_test is met first; with both present the misspelt one is refused.
    CHECK(e.find("rubric-under-test.json: groups.sphere.hidden_test: missing") != std::string::npos);
    const std::string extra = errorAfter([](nlohmann::json& j) { j["limits"]["render_factr"] = 3; });
    INFO(extra);
    CHECK(extra.find("rubric-under-test.json: limits.render_factr: unknown field") != std::string::npos);
    const std::string top = errorAfter([](nlohmann::json& j) { j["renders_per_scene"] = 3; });
    CHECK(top.find("rubric-under-test.json: renders_per_scene: unknown field") != std::string::npos);
}

TEST_CASE("rubric: a missing field is refused, never given a default", "[rubric]")
{
    const std::string e = errorAfter([](nlohmann::json& j) { j["limits"].erase("query_seconds"); });
    INFO(e);
    CHECK(e.find("rubric-under-test.json: limits.query_seconds: missing (expected a number in [0.1, 600])") !=
          std::string::npos);
    const std::string group = errorAfter([](nlohmann::json& j) { j["groups"].erase("robustness"); });
    CHECK(group.find("groups.robustness: missing") != std::string::npos);
}

TEST_CASE("rubric: a wrong type or an out-of-range number is refused", "[rubric]")
{
    const std::string type = errorAfter([](nlohmann::json& j) { j["groups"]["scenes"]["variation"] = "two"; });
    INFO(type);
    CHECK(type.find("groups.scenes.variation: expected a number in [0, 1000], got \"two\"") != std::string::npos);
    const std::string range = errorAfter([](nlohmann::json& j) { j["comparison"]["pixel_threshold"] = 2; });
    CHECK(range.find("comparison.pixel_threshold: expected a number in [0, 1], got 2") != std::string::npos);
    const std::string whole = errorAfter([](nlohmann::json& j) { j["speed"]["samples"] = 2.5; });
    CHECK(whole.find("speed.samples: expected a whole number") != std::string::npos);
    const std::string band = errorAfter([](nlohmann::json& j) { j["differential"]["zero_marks_from"] = 0.001; });
    CHECK(band.find("differential.zero_marks_from: must be above full_marks_at_most") != std::string::npos);
    CHECK(errorAfter([](nlohmann::json&) {}).empty());
}
