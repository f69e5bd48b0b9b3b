#include "vocabulary.hpp"

namespace rt::grading {

std::string toText(Group group)
{
    switch (group) {
    case Group::Sphere: return "sphere";
    case Group::Triangle: return "triangle";
    case Group::Robustness: return "robustness";
    case Group::Scenes: return "scenes";
    case Group::Stability: return "stability";
    case Group::Speed: return "speed";
    }
    return "?";
}

std::optional<Group> groupFromText(const std::string& text)
{
    for (Group g : kGroups)
        if (toText(g) == text) return g;
    return std::nullopt;
}

std::string toText(Routine routine) { return routine == Routine::Sphere ? "intersectSphere" : "intersectTriangle"; }

std::optional<Routine> routineFromText(const std::string& text)
{
    for (Routine r : kRoutines)
        if (toText(r) == text) return r;
    return std::nullopt;
}

std::string shapeOf(Routine routine) { return routine == Routine::Sphere ? "sphere" : "triangle"; }
std::string shapesOf(Routine routine) { return shapeOf(routine) + "s"; }

std::optional<Routine> routineOfShape(const std::string& shape)
{
    for (Routine r : kRoutines)
        if (shapeOf(r) == shape) return r;
    return std::nullopt;
}

Group groupOf(Routine routine) { return routine == Routine::Sphere ? Group::Sphere : Group::Triangle; }

std::optional<Routine> routineOf(Group group)
{
    if (group == Group::Sphere) return Routine::Sphere;
    if (group == Group::Triangle) return Routine::Triangle;
    return std::nullopt;
}

std::string toText(Precision precision) { return precision == Precision::Float ? "float" : "double"; }

std::optional<Precision> precisionFromText(const std::string& text)
{
    if (text == "float") return Precision::Float;
    if (text == "double") return Precision::Double;
    return std::nullopt;
}

}  // namespace rt::grading
