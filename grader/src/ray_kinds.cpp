#include "ray_kinds.hpp"

#include <array>
#include <utility>

namespace rt::grading {

namespace {

struct Named {
    RayKind kind;
    const char* text;
    const char* words;
    const char* slide;  // the lecture's slide on it, "" for what the slides do not cover
};

constexpr std::array<Named, 19> kNames{{
    {RayKind::FromOutside, "from-outside", "from outside the sphere", "\"FOIL\" (A, B and C) and \"Note...\" (the nearer root ahead)"},
    {RayKind::FromInside, "from-inside", "from inside the sphere (the far root)", "\"Note...\" (one root behind the ray's start, the other ahead)"},
    {RayKind::Grazing, "grazing", "that graze the shape (tangent, or at a steep angle)", "\"Note...\" (a discriminant of 0: one root)"},
    {RayKind::FromSurface, "from-surface", "that start on the sphere's surface", "\"Note...\" (a root of 0 is ahead: t >= 0)"},
    {RayKind::Behind, "behind", "whose shape lies behind their origin (t < 0)", "\"Note...\" and \"Intersection\" (only t >= 0 is a hit)"},
    {RayKind::ThroughInside, "through-inside", "through the inside of the triangle", "\"Plane\" (N and D), \"Intersection\" (t) and \"Code\" (the areas)"},
    {RayKind::Outside, "outside", "that pass outside the triangle", "\"Area\" and \"Code\" (the three areas sum to more than the whole)"},
    {RayKind::OnEdge, "on-edge", "through a point on an edge (the 1.001 tolerance)", "\"Code\" (the sum of the areas up to 1.001)"},
    {RayKind::AtVertex, "at-vertex", "through a vertex", "\"Code\" (the sum of the areas up to 1.001)"},
    {RayKind::Parallel, "parallel", "parallel to the triangle's plane", "\"Intersection\" (a denominator N . v of zero: no intersection)"},
    {RayKind::JustOutsideEdge, "just-outside-edge", "that pass just outside an edge (beyond 1.001)", "\"Code\" (1.001, not more)"},
    {RayKind::Sliver, "sliver", "at a sliver triangle", "\"Code\" (alpha = 1 / |N| and the 1.001 tolerance)"},
    {RayKind::Unnormalised, "unnormalised", "whose direction is not of length 1", "\"FOIL\" (A = v . v) and \"Intersection\" (t scales with 1 / |v|)"},
    {RayKind::BackSide, "back-side", "that meet the triangle's back side (N . v > 0, N by the vertices' order)", "\"Intersection\" (t = -(D + N . s) / (N . v), whatever its sign)"},
    {RayKind::Far, "far", "far from the origin or far from the shape", ""},
    {RayKind::NaN, "nan", "with a NaN in the ray or the shape", ""},
    {RayKind::Infinite, "infinite", "with an infinite coordinate", ""},
    {RayKind::ZeroDirection, "zero-direction", "with a zero direction", ""},
    {RayKind::Degenerate, "degenerate", "at a degenerate triangle (collinear or equal points)", ""},
}};

const Named& named(RayKind kind)
{
    for (const Named& n : kNames)
        if (n.kind == kind) return n;
    return kNames[0];
}

}  // namespace

std::string toText(RayKind kind) { return named(kind).text; }

std::optional<RayKind> rayKindFromText(const std::string& text)
{
    for (const Named& n : kNames)
        if (text == n.text) return n.kind;
    return std::nullopt;
}

std::string describe(RayKind kind) { return named(kind).words; }

std::string slideOf(RayKind kind) { return named(kind).slide; }

}  // namespace rt::grading
