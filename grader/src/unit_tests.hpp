#pragma once
// The intersection tests (tests/public and grader/hidden/tests, compiled into rt-grade), run by
// Catch2 inside the grader against one tree's worker; a process that crashes or hangs is replaced
// before the next test case.
#include <optional>
#include <string>
#include <vector>

#include "ray_kinds.hpp"
#include "remote.hpp"
#include "vocabulary.hpp"

namespace rt::grading {

struct TestCaseResult {
    std::string name;    // the Catch2 test case name, "intersectSphere: ..."
    Group group = Group::Sphere;  // sphere, triangle, robustness or stability (from the tags)
    bool hidden = false; // from grader/hidden/tests
    std::optional<Routine> routine;  // the routine it asks (its name or tags)
    bool hit = false;    // tagged [hit]: a stub fails it
    bool miss = false;   // tagged [miss]: a stub passes it
    std::vector<RayKind> kinds;  // the kinds of rays it asks about (its tags: [from-inside], ...)
    bool passed = false;
    int assertions = 0, assertionsPassed = 0;  // as Catch2 counted them (a REQUIRE that fails ends the count)
    std::string output;  // the failed assertions with their messages
    bool processFailed = false;  // the tree's process crashed, hung or exited during the test
    ChildResult process;         // ... and how it ended
};

// Runs every test case (or those matching `filter`, a Catch2 test spec) against `tree`.
std::vector<TestCaseResult> runUnitTests(RemoteTree& tree, const std::string& filter = "");

// The test cases compiled in, without running them.
std::vector<TestCaseResult> listUnitTests();

}  // namespace rt::grading
