#pragma once
// The kinds of rays the grader asks the routines about, in one vocabulary: the differential
// test's generators draw rays of a kind, the unit tests carry a kind as a tag ([from-inside]), and
// the diagnosis tells a student which kinds their routine gets wrong. Traits (a direction of length
// other than 1, a triangle's back side) cut across the kinds; special inputs are the robustness
// tests' (NaN, infinity, a zero direction, a degenerate triangle).
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "vocabulary.hpp"

namespace rt::grading {

enum class RayKind {
    // spheres
    FromOutside, FromInside, Grazing, FromSurface, Behind,
    // triangles
    ThroughInside, Outside, OnEdge, AtVertex, Parallel, JustOutsideEdge, Sliver,
    // traits of a ray, for either shape
    Unnormalised, BackSide, Far,
    // special inputs
    NaN, Infinite, ZeroDirection, Degenerate,
};

// The tag's text, "from-inside": the test cases' tags and results.json use it.
std::string toText(RayKind kind);
std::optional<RayKind> rayKindFromText(const std::string& text);
// In words, for a sentence "wrong on rays ...": "from inside the sphere".
std::string describe(RayKind kind);
// Where the lecture covers such rays, for the student to read again: "the slide \"Note...\" (the
// table of signs: one root behind, one ahead)"; "" for the inputs the slides do not cover.
std::string slideOf(RayKind kind);

// The rays of one kind (or with or without one trait) that were counted, and how many of them the
// submission got wrong, by how.
struct RayTally {
    RayKind kind = RayKind::FromOutside;
    long counted = 0, wrong = 0;
    enum class Outcome { MissedHit, FalseHit, WrongT };
    long outcomes[3] = {0, 0, 0};  // by Outcome: a hit expected and none given, a hit given where none is, t off
    std::string smallest;          // the wrong ray with the smallest numbers, in words
    double smallestMagnitude = std::numeric_limits<double>::infinity();
    double share() const { return counted > 0 ? double(wrong) / double(counted) : 0.0; }
};

// A routine's differential test, by the kind of ray the generator drew and by trait (a direction
// not of length 1, a triangle's back side): what the diagnosis reads.
struct RoutineRays {
    Routine routine = Routine::Sphere;
    std::vector<RayTally> kinds;
    std::vector<RayTally> withTrait, withoutTrait;
};

}  // namespace rt::grading
