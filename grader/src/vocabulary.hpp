#pragma once
// The grading's vocabulary: the rubric's groups, the two routines, the precisions a tree is built
// in. Each is an enum inside the grader; its text (rubric.json's keys, results.json's tags, the
// command line, the tests' tags) is made and read here alone. The group of each routine, and the
// routine of each group, are said here once.
#include <optional>
#include <string>

namespace rt::grading {

// The rubric's groups, in the order the reports list them.
enum class Group { Sphere, Triangle, Robustness, Scenes, Stability, Speed };
inline constexpr Group kGroups[] = {Group::Sphere,    Group::Triangle,  Group::Robustness,
                                    Group::Scenes,    Group::Stability, Group::Speed};
std::string toText(Group group);  // "sphere", "triangle", "robustness", "scenes", "stability", "speed"
std::optional<Group> groupFromText(const std::string& text);

// The routines a student writes.
enum class Routine { Sphere, Triangle };
inline constexpr Routine kRoutines[] = {Routine::Sphere, Routine::Triangle};
std::string toText(Routine routine);  // "intersectSphere", "intersectTriangle"
std::optional<Routine> routineFromText(const std::string& text);
std::string shapeOf(Routine routine);   // "sphere", "triangle"
std::optional<Routine> routineOfShape(const std::string& shape);  // "sphere" -> Routine::Sphere
std::string shapesOf(Routine routine);  // "spheres", "triangles"
// A routine's own group (its unit and differential tests), and the routine a group belongs to.
Group groupOf(Routine routine);
std::optional<Routine> routineOf(Group group);

// What rt::real is in a build of a tree.
enum class Precision { Float, Double };
std::string toText(Precision precision);  // "float", "double"
std::optional<Precision> precisionFromText(const std::string& text);

}  // namespace rt::grading
