#include "mistakes.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "rt/files.hpp"

namespace fs = std::filesystem;

namespace rt::grading {
namespace {

std::string stringField(const nlohmann::json& j, const char* key, const fs::path& file)
{
    if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty())
        throw MistakeError(file.string() + ": expected a non-empty string \"" + key + "\"");
    return j[key].get<std::string>();
}

std::vector<std::string> stringList(const nlohmann::json& j, const char* key, const fs::path& file, bool required)
{
    std::vector<std::string> out;
    if (!j.contains(key)) {
        if (required) throw MistakeError(file.string() + ": expected a list of strings \"" + key + "\"");
        return out;
    }
    if (!j[key].is_array()) throw MistakeError(file.string() + ": \"" + key + "\" must be a list of strings");
    for (const auto& e : j[key]) {
        if (!e.is_string()) throw MistakeError(file.string() + ": \"" + key + "\" must be a list of strings");
        out.push_back(e.get<std::string>());
    }
    return out;
}

// j[key]: a list of {"from", "to"}, non-empty unless `mayBeEmpty`.
std::vector<Replacement> parseReplacements(const nlohmann::json& j, const fs::path& file,
                                           const std::string& key = "replacements", bool mayBeEmpty = false)
{
    if (!j.is_object() || !j.contains(key) || !j[key].is_array() || (j[key].empty() && !mayBeEmpty))
        throw MistakeError(file.string() + ": expected a " + (mayBeEmpty ? "" : "non-empty ") + "list \"" + key +
                           "\" of {\"from\", \"to\"}");
    std::vector<Replacement> out;
    int index = 0;
    for (const auto& r : j[key]) {
        const std::string where = file.string() + ": " + key + "[" + std::to_string(index++) + "]";
        if (!r.is_object() || !r.contains("from") || !r["from"].is_string() || !r.contains("to") || !r["to"].is_string())
            throw MistakeError(where + ": expected {\"from\": string, \"to\": string}");
        if (r["from"].get<std::string>().empty()) throw MistakeError(where + ": \"from\" must not be empty");
        out.push_back({r["from"].get<std::string>(), r["to"].get<std::string>()});
    }
    return out;
}

Mistake parseMistake(const fs::path& file)
{
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(readFile(file));
    } catch (const nlohmann::json::parse_error& e) {
        throw MistakeError(file.string() + ": not valid JSON (" + e.what() + ")");
    }
    if (!j.is_object()) throw MistakeError(file.string() + ": expected a JSON object");

    Mistake m;
    m.id = file.stem().string();
    m.title = stringField(j, "title", file);
    m.explanation = stringField(j, "explanation", file);
    m.groups = stringList(j, "groups", file, true);
    if (m.groups.empty()) throw MistakeError(file.string() + ": \"groups\" must name at least one group");
    for (const auto& g : m.groups)
        if (g != "sphere" && g != "triangle")
            throw MistakeError(file.string() + ": group \"" + g + "\" is not one of \"sphere\", \"triangle\"");
    m.scenes = stringList(j, "scenes", file, false);

    m.replacements = parseReplacements(j, file);
    return m;
}

std::size_t countOccurrences(const std::string& text, const std::string& what)
{
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

}  // namespace

std::vector<Mistake> loadMistakes(const std::string& mistakesDir)
{
    std::error_code ec;
    if (!fs::is_directory(mistakesDir, ec))
        throw MistakeError(mistakesDir + ": not a folder (expected the mistakes catalogue, grader/mistakes/)");
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(mistakesDir))
        if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw MistakeError(mistakesDir + ": holds no <id>.json mistake");

    std::vector<Mistake> mistakes;
    for (const auto& f : files) mistakes.push_back(parseMistake(f));
    return mistakes;
}

namespace {

// `replacements` applied in order to `text` (`target` names it, `key` the list, for messages).
std::string applied(const std::vector<Replacement>& replacements, const std::string& file, std::string text,
                    const std::string& key, const std::string& target)
{
    for (std::size_t i = 0; i < replacements.size(); ++i) {
        const Replacement& r = replacements[i];
        const std::size_t n = countOccurrences(text, r.from);
        if (n != 1)
            throw MistakeError(file + ": " + key + "[" + std::to_string(i) + "].from must occur exactly once in " + target +
                               ", but occurs " + std::to_string(n) + " times (has the solution changed?): \"" + r.from + "\"");
        text.replace(text.find(r.from), r.from.size(), r.to);
    }
    return text;
}

}  // namespace

std::string applyMistake(const Mistake& mistake, const std::string& mistakesDir, const std::string& solutionIntersect)
{
    return applied(mistake.replacements, (fs::path(mistakesDir) / (mistake.id + ".json")).string(), solutionIntersect,
                   "replacements", "solution/intersect.cpp");
}

void writeMistakeTree(const Mistake& mistake, const std::string& mistakesDir, const std::string& solutionDir,
                      const std::string& outDir)
{
    const fs::path solution(solutionDir);
    const std::string intersect = applyMistake(mistake, mistakesDir, readFile(solution / "intersect.cpp"));
    const std::string trace = readFile(solution / "trace.cpp");
    fs::create_directories(outDir);
    writeFile(fs::path(outDir) / "intersect.cpp",
              "// Catalogued mistake '" + mistake.id + "' (" + mistake.title + "), written by the grader from\n"
              "// solution/intersect.cpp and grader/mistakes/" + mistake.id + ".json.\n" + intersect);
    writeFile(fs::path(outDir) / "trace.cpp", trace);
}

void writePartialTree(const std::string& srcDir, const std::string& solutionDir, const std::string& outDir)
{
    const fs::path src(srcDir);
    const fs::path solution(solutionDir);
    std::string intersect;
    struct Patch {
        std::vector<Replacement> intersect, trace;
    };
    std::optional<Patch> patch;
    std::string patchFile;
    if (fs::is_regular_file(src / "intersect.cpp")) {
        intersect = readFile(src / "intersect.cpp");
    } else if (fs::is_regular_file(src / "patch.json")) {
        // A patch is a mistake without a story: replacements on the solution's intersect.cpp, and
        // "trace_replacements" on its trace.cpp; a patch of trace.cpp alone may leave
        // "replacements" empty.
        const fs::path file = src / "patch.json";
        nlohmann::json j;
        try {
            j = nlohmann::json::parse(readFile(file));
        } catch (const nlohmann::json::parse_error& e) {
            throw MistakeError(file.string() + ": not valid JSON (" + e.what() + ")");
        }
        const bool tracePatch = j.is_object() && j.contains("trace_replacements");
        patch = Patch{parseReplacements(j, file, "replacements", tracePatch),
                      tracePatch ? parseReplacements(j, file, "trace_replacements") : std::vector<Replacement>{}};
        intersect = applied(patch->intersect, file.string(), readFile(solution / "intersect.cpp"), "replacements",
                            "solution/intersect.cpp");
        patchFile = file.string();
    } else {
        throw MistakeError(srcDir + ": expected intersect.cpp or patch.json in it (a partial tree holds intersect.cpp, "
                           "or patch.json with replacements on the solution's, and trace.cpp when it is not the solution's)");
    }
    std::string trace = readFile(fs::is_regular_file(src / "trace.cpp") ? src / "trace.cpp" : solution / "trace.cpp");
    if (patch && !patch->trace.empty()) {
        if (fs::is_regular_file(src / "trace.cpp"))
            throw MistakeError(patchFile + ": \"trace_replacements\" change the solution's trace.cpp, but " + srcDir +
                               " has a trace.cpp of its own");
        trace = applied(patch->trace, patchFile, trace, "trace_replacements", "solution/trace.cpp");
    }
    fs::create_directories(outDir);
    writeFile(fs::path(outDir) / "intersect.cpp", intersect);
    writeFile(fs::path(outDir) / "trace.cpp", trace);
}

}  // namespace rt::grading
