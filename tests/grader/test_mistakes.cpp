// The catalogue's loader and materialiser: a broken catalogue must fail loudly, naming the file
// and what was expected, and a mistake must be exactly the solution with its replacements.
#include <filesystem>
#include <cstdint>
#include <fstream>
#include <functional>
#include <string>

#include <unistd.h>

#include "catch_compat.hpp"

#include "mistakes.hpp"
#include "rt/files.hpp"

namespace fs = std::filesystem;
using namespace rt::grading;

namespace {

struct TempDir {
    fs::path path;
    TempDir()
    {
        path = fs::temp_directory_path() / ("rt-mistakes-test-" + std::to_string(::getpid()) + "-" +
                                            std::to_string(reinterpret_cast<std::uintptr_t>(this)));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    void write(const std::string& name, const std::string& text) const
    {
        fs::create_directories((path / name).parent_path());
        std::ofstream(path / name) << text;
    }
};

std::string errorOf(const std::function<void()>& f)
{
    try {
        f();
    } catch (const MistakeError& e) {
        return e.what();
    }
    return "(no error)";
}

// What loadMistakes says about a folder that holds one file, `name`, with `text` in it.
std::string loadError(const TempDir& dir, const std::string& name, const std::string& text)
{
    dir.write(name, text);
    return errorOf([&] { loadMistakes(dir.path.string()); });
}

const char* kSolution = "real B = real(2) * dot;\nreturn std::min(t1, t2);\n";

}  // namespace

TEST_CASE("loadMistakes: reads every mistake of a folder, sorted by id", "[mistakes]")
{
    TempDir dir;
    dir.write("b.json", R"({"title": "B", "explanation": "why", "groups": ["sphere"],
                           "replacements": [{"from": "min", "to": "max"}], "scenes": ["one_sphere"]})");
    dir.write("a.json", R"({"title": "A", "explanation": "why", "groups": ["triangle"],
                           "replacements": [{"from": "x", "to": "y"}]})");
    dir.write("README.txt", "not a mistake");
    const auto mistakes = loadMistakes(dir.path.string());
    REQUIRE(mistakes.size() == 2);
    CHECK(mistakes[0].id == "a");
    CHECK(mistakes[0].scenes.empty());
    CHECK(mistakes[1].id == "b");
    CHECK(mistakes[1].groups == std::vector<std::string>{"sphere"});
    CHECK(mistakes[1].scenes == std::vector<std::string>{"one_sphere"});
}

TEST_CASE("loadMistakes: a broken mistake names its file and what was expected", "[mistakes]")
{
    TempDir dir;
    SECTION("bad JSON")
    {
        CHECK_THAT(loadError(dir, "broken.json", "{\"title\": "), Catch::Contains("broken.json: not valid JSON"));
    }
    SECTION("missing title")
    {
        CHECK_THAT(loadError(dir, "untitled.json",
                             R"({"explanation": "e", "groups": ["sphere"], "replacements": [{"from": "a", "to": "b"}]})"),
                   Catch::Contains("untitled.json: expected a non-empty string \"title\""));
    }
    SECTION("unknown group")
    {
        CHECK_THAT(loadError(dir, "g.json",
                             R"({"title": "t", "explanation": "e", "groups": ["cube"], "replacements": [{"from": "a", "to": "b"}]})"),
                   Catch::Contains("g.json: group \"cube\""));
    }
    SECTION("replacement without to")
    {
        CHECK_THAT(loadError(dir, "r.json", R"({"title": "t", "explanation": "e", "groups": ["sphere"], "replacements": [{"from": "a"}]})"),
                   Catch::Contains("r.json: replacements[0]: expected {\"from\": string, \"to\": string}"));
    }
    SECTION("no folder")
    {
        CHECK_THAT(errorOf([&] { loadMistakes((dir.path / "nowhere").string()); }), Catch::Contains("nowhere: not a folder"));
    }
}

TEST_CASE("applyMistake: each from must occur exactly once in the solution", "[mistakes]")
{
    Mistake m{"twice", "t", "e", {"sphere"}, {{"real", "float"}}, {}};
    CHECK_THAT(errorOf([&] { applyMistake(m, "cat", kSolution); }),
               Catch::Contains("cat/twice.json: replacements[0].from must occur exactly once") &&
                   Catch::Contains("occurs 2 times"));
    m.replacements = {{"std::max", "std::min"}};
    CHECK_THAT(errorOf([&] { applyMistake(m, "cat", kSolution); }), Catch::Contains("occurs 0 times"));
    m.replacements = {{"std::min", "std::max"}, {"real(2) * ", ""}};
    CHECK(applyMistake(m, "cat", kSolution) == "real B = dot;\nreturn std::max(t1, t2);\n");
}

TEST_CASE("writeMistakeTree: the solution's files with the mistake applied", "[mistakes]")
{
    TempDir dir;
    dir.write("solution/intersect.cpp", kSolution);
    dir.write("solution/trace.cpp", "// trace\n");
    const Mistake m{"farther", "the farther root", "e", {"sphere"}, {{"std::min", "std::max"}}, {}};
    writeMistakeTree(m, (dir.path / "cat").string(), (dir.path / "solution").string(), (dir.path / "out").string());
    const std::string intersect = rt::readFile(dir.path / "out/intersect.cpp");
    CHECK_THAT(intersect, Catch::Contains("return std::max(t1, t2);") && !Catch::Contains("std::min"));
    CHECK(rt::readFile(dir.path / "out/trace.cpp") == "// trace\n");
    CHECK_FALSE(fs::exists(dir.path / "out/intersect.cpp.tmp"));
}

TEST_CASE("writePartialTree: trace.cpp comes from the solution unless the tree has its own", "[mistakes]")
{
    TempDir dir;
    dir.write("solution/trace.cpp", "// solution trace\n");
    dir.write("partial/intersect.cpp", "// mine\n");
    writePartialTree((dir.path / "partial").string(), (dir.path / "solution").string(), (dir.path / "a").string());
    CHECK(rt::readFile(dir.path / "a/intersect.cpp") == "// mine\n");
    CHECK(rt::readFile(dir.path / "a/trace.cpp") == "// solution trace\n");
    dir.write("partial/trace.cpp", "// my trace\n");
    writePartialTree((dir.path / "partial").string(), (dir.path / "solution").string(), (dir.path / "b").string());
    CHECK(rt::readFile(dir.path / "b/trace.cpp") == "// my trace\n");
    CHECK_THAT(errorOf([&] { writePartialTree((dir.path / "solution").string(), "x", (dir.path / "c").string()); }),
               Catch::Contains("expected intersect.cpp or patch.json in it"));
}

TEST_CASE("writePartialTree: a patch changes the solution's intersect.cpp, its trace.cpp, or trace.cpp alone", "[mistakes]")
{
    TempDir dir;
    dir.write("solution/intersect.cpp", "return std::min(t1, t2);\n");
    dir.write("solution/trace.cpp", "N = glm::normalize(N);\n");
    auto tree = [&](const std::string& name, const std::string& patch) {
        dir.write(name + "/patch.json", patch);
        return errorOf([&] {
            writePartialTree((dir.path / name).string(), (dir.path / "solution").string(), (dir.path / (name + "-out")).string());
        });
    };
    CHECK(tree("both", R"({"replacements": [{"from": "min", "to": "max"}],
                          "trace_replacements": [{"from": "glm::", "to": ""}, {"from": "N = normalize(N);", "to": ""}]})") ==
          "(no error)");
    CHECK(rt::readFile(dir.path / "both-out/intersect.cpp") == "return std::max(t1, t2);\n");
    CHECK(rt::readFile(dir.path / "both-out/trace.cpp") == "\n");
    CHECK(tree("trace_only", R"({"replacements": [], "trace_replacements": [{"from": "N = ", "to": "M = "}]})") == "(no error)");
    CHECK(rt::readFile(dir.path / "trace_only-out/intersect.cpp") == "return std::min(t1, t2);\n");
    CHECK(rt::readFile(dir.path / "trace_only-out/trace.cpp") == "M = glm::normalize(N);\n");
    // Each error names the list, the entry and the file it was applied to; no tree is written.
    CHECK_THAT(tree("missing", R"({"replacements": [], "trace_replacements": [{"from": "NOT THERE", "to": "x"}]})"),
               Catch::Contains("trace_replacements[0].from must occur exactly once in solution/trace.cpp, but occurs 0 times"));
    CHECK_THAT(tree("not_a_list", R"({"replacements": [], "trace_replacements": "nope"})"),
               Catch::Contains("expected a non-empty list \"trace_replacements\""));
    CHECK_THAT(tree("empty", R"({"replacements": []})"), Catch::Contains("expected a non-empty list \"replacements\""));
    dir.write("own_trace/trace.cpp", "// mine\n");
    CHECK_THAT(tree("own_trace", R"({"replacements": [], "trace_replacements": [{"from": "N", "to": "M"}]})"),
               Catch::Contains("has a trace.cpp of its own"));
    for (const char* name : {"missing", "not_a_list", "empty", "own_trace"}) CHECK_FALSE(fs::exists(dir.path / (std::string(name) + "-out")));
}
