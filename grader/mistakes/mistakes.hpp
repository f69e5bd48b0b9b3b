#pragma once
// The catalogue of common wrong solutions (grader/mistakes/<id>.json), used to diagnose a
// submission: the grader renders and tests each mistake like a submission and names the one
// whose images and test results agree best with the student's.
//
// A mistake is not a copy of the solution: it is a list of exact text replacements applied to
// solution/intersect.cpp, each of whose "from" texts must occur exactly once (in the text as
// the replacements before it left it). When the solution changes under the catalogue, the
// catalogue breaks loudly instead of silently describing some other mistake.
#include <stdexcept>
#include <string>
#include <vector>

namespace rt::grading {

struct Replacement {
    std::string from, to;
};

struct Mistake {
    std::string id, title, explanation;      // id is the file name without .json
    std::vector<std::string> groups;         // the rubric groups it belongs to: "sphere", "triangle"
    std::vector<Replacement> replacements;   // applied in order to solution/intersect.cpp
    // The scenes whose image loses points: the public ones as ./rt catalogue measures them
    // (tools/catalogue.cpp), hidden ones named by hand; rt-grade must take points on each (tests/grader).
    std::vector<std::string> scenes;
};

// A catalogue or tree that cannot be read or applied; what() names the file and what was expected.
struct MistakeError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Every <id>.json in mistakesDir, sorted by id. Throws MistakeError naming the file on bad JSON,
// a missing or mistyped field, an unknown group, or an empty replacement list.
std::vector<Mistake> loadMistakes(const std::string& mistakesDir);

// The solution's intersect.cpp with the mistake's replacements applied. Throws MistakeError when
// a "from" does not occur exactly once.
std::string applyMistake(const Mistake& mistake, const std::string& mistakesDir, const std::string& solutionIntersect);

// Writes outDir/intersect.cpp (the solution's, with the mistake applied) and outDir/trace.cpp
// (the solution's), creating outDir.
void writeMistakeTree(const Mistake& mistake, const std::string& mistakesDir, const std::string& solutionDir,
                      const std::string& outDir);

// Writes a complete tree into outDir from a partial one: srcDir/intersect.cpp, and
// srcDir/trace.cpp when the partial tree has one, else the solution's. intersect.cpp is
// srcDir/intersect.cpp, or the solution's with the replacements of srcDir/patch.json (the
// format of a mistake's, other fields ignored; "trace_replacements", of the same form, change
// the solution's trace.cpp, and "replacements" may then be empty). Calibration trees and
// test fixtures are stored this way.
void writePartialTree(const std::string& srcDir, const std::string& solutionDir, const std::string& outDir);

}  // namespace rt::grading
