// What the lecture should teach about the variants, asserted on the lab's own sweeps (the same
// code the bench runs, at a few fixed magnitudes).
#include "catch_compat.hpp"

#include <cmath>
#include <string>
#include <type_traits>

#include "stability.hpp"

using namespace rt::lab;

namespace {

constexpr int kRays = 400;
constexpr std::uint64_t kSeed = 3;

template <class T, class Variant>
StepResult sphereStep(Variant v, const char* sweep, double m)
{
    return evaluate<T>(v, sphereCases(sweep, m, kRays, kSeed));
}

template <class T, class Variant>
StepResult triangleStep(Variant v, const char* sweep, double m)
{
    return evaluate<T>(v, triangleCases(sweep, m, kRays, kSeed));
}

std::string show(const StepResult& r)
{
    return std::to_string(r.wrong) + " wrong of " + std::to_string(r.rays) + ", max rel. error " +
           std::to_string(r.maxRelError);
}

}  // namespace

TEST_CASE("Sphere: the stable quadratic holds at distance 1e4 radii in float, where the slides' breaks", "[lab][sphere]")
{
    // B^2 and 4AC agree in their first eight digits at d/r = 1e4: in float their difference, the
    // discriminant, is rounding noise, and rays aimed at the middle of the sphere miss it.
    const StepResult slides = sphereStep<float>(SphereVariant::Slides, "sphere-distance", 1e4);
    const StepResult stable = sphereStep<float>(SphereVariant::Stable, "sphere-distance", 1e4);
    INFO("slides: " << show(slides) << "; stable: " << show(stable));
    CHECK(slides.wrong > 0);
    CHECK(stable.pass());
    // And far beyond: the perpendicular distance subtracts numbers of the size of r, not of d.
    CHECK(sphereStep<float>(SphereVariant::Stable, "sphere-distance", 1e6).pass());
}

TEST_CASE("Sphere: double gives the slides' quadratic the whole range of the sweep", "[lab][sphere]")
{
    CHECK(sphereStep<double>(SphereVariant::Slides, "sphere-distance", 1e6).pass());
    CHECK(sphereStep<double>(SphereVariant::Slides, "sphere-offset", 1e7).pass());
}

TEST_CASE("Sphere: far from the origin, no formula rescues float", "[lab][sphere]")
{
    // A unit sphere 4 from the eye, both 1e5 from the origin: float stores coordinates to 1/128
    // there, so the inputs themselves are off by more than the tolerance.
    for (SphereVariant v : kSphereVariants) {
        INFO(name(v));
        CHECK_FALSE(sphereStep<float>(v, "sphere-offset", 1e5).pass());
        CHECK(sphereStep<double>(v, "sphere-offset", 1e5).pass());
    }
}

TEST_CASE("Triangle: watertight has no cracks at shared edges where the area sum has some", "[lab][triangle][cracks]")
{
    // At 1e4 from the origin float resolves about 1e-3, and the area sum's ip = s + t v lands
    // off the edge by more than its 1.001 forgives: rays through an edge hit neither triangle.
    for (double offset : {1e4, 1e5}) {
        const std::vector<EdgeCase> cases = edgeCases(offset, 2000, kSeed);
        const EdgeResult areaSum = evaluateEdges<float>(TriangleVariant::AreaSum, cases);
        const EdgeResult watertight = evaluateEdges<float>(TriangleVariant::Watertight, cases);
        INFO("offset " << offset << ": area sum " << areaSum.cracks << " cracks, watertight " << watertight.cracks);
        CHECK(areaSum.cracks > 0);
        CHECK(watertight.cracks == 0);
    }
}

TEST_CASE("Triangle: the area sum's cracks start at an offset in proportion to the triangles' size", "[lab][triangle][cracks]")
{
    // Float rounds a vertex to a fraction of its offset; the 1.001 forgives a fraction of the
    // triangle. At 1e4 the quad 1 across cracks and the quad 25 across does not; at 25 times the
    // offset the larger one cracks about as often as the smaller did.
    const auto cracks = [](double offset, double size) {
        const EdgeResult r = evaluateEdges<float>(TriangleVariant::AreaSum, edgeCases(offset, 2000, kSeed, size));
        return double(r.cracks) / double(r.rays);
    };
    const double small = cracks(1e4, 1), large = cracks(1e4, 25), largeFar = cracks(2.5e5, 25);
    INFO("quad 1 across at 1e4: " << small << "; 25 across at 1e4: " << large << ", at 2.5e5: " << largeFar);
    CHECK(small > 0.01);
    CHECK(large == 0);
    CHECK(largeFar > small / 3);
    CHECK(largeFar < small * 3);
}

TEST_CASE("Triangle: watertight has no cracks from the origin to 1e5 away, in float and double", "[lab][triangle][cracks]")
{
    for (double offset : {1.0, 100.0, 1e5}) {
        const std::vector<EdgeCase> cases = edgeCases(offset, 1000, kSeed + 1);
        INFO("offset " << offset);
        CHECK(evaluateEdges<float>(TriangleVariant::Watertight, cases).cracks == 0);
        CHECK(evaluateEdges<double>(TriangleVariant::Watertight, cases).cracks == 0);
    }
}

TEST_CASE("Triangle: Moller-Trumbore and exact edge functions crack even at the origin", "[lab][triangle][cracks]")
{
    // Each triangle computes its own edge values (or its own ip), so the two sides of a shared
    // edge round independently: some rays through the edge are outside both. Double does not help.
    const std::vector<EdgeCase> cases = edgeCases(1, 2000, kSeed);
    CHECK(evaluateEdges<float>(TriangleVariant::Moller, cases).cracks > 0);
    CHECK(evaluateEdges<double>(TriangleVariant::Moller, cases).cracks > 0);
    CHECK(evaluateEdges<double>(TriangleVariant::Edge, cases).cracks > 0);
    // The area sum's 1.001 overlaps the two triangles instead: no cracks near the origin, but
    // double hits.
    const EdgeResult areaSum = evaluateEdges<float>(TriangleVariant::AreaSum, cases);
    CHECK(areaSum.cracks == 0);
    CHECK(areaSum.doubleHits > 0);
}

TEST_CASE("Triangle: the area sum's 1.001 accepts points just outside the triangle", "[lab][triangle]")
{
    // Barycentrics (1.0003, 0, -0.0003): the areas sum to 1.0006 of the whole.
    const TriangleT<double> tri{{Vec3<double>{0, 0, -5}, Vec3<double>{1, 0, -5}, Vec3<double>{0, 1, -5}}};
    const RayT<double> ray{{-0.0003, 0.5, 0}, {0, 0, -1}};
    CHECK(triangleAreaSum(ray, tri));
    CHECK_FALSE(triangleEdge(ray, tri));
    CHECK_FALSE(triangleMoller(ray, tri));
    CHECK_FALSE(triangleWatertight(ray, tri));
}

TEST_CASE("Every variant agrees with the oracle on well-conditioned rays", "[lab]")
{
    for (SphereVariant v : kSphereVariants) {
        INFO(name(v));
        CHECK(sphereStep<float>(v, "sphere-offset", 10).pass());
        CHECK(sphereStep<double>(v, "sphere-offset", 10).pass());
        CHECK(sphereStep<float>(v, "sphere-dir-scale", 1e6).pass());
    }
    for (TriangleVariant v : kTriangleVariants) {
        INFO(name(v));
        CHECK(triangleStep<float>(v, "triangle-offset", 10).pass());
        CHECK(triangleStep<double>(v, "triangle-offset", 10).pass());
        CHECK(triangleStep<double>(v, "triangle-sliver", 1e4).pass());
        CHECK(triangleStep<float>(v, "triangle-dir-scale", 1e6).pass());
        CHECK(triangleStep<double>(v, "triangle-grazing", 5730).pass());  // 89.99 degrees
    }
}

TEST_CASE("No variant reports a hit for NaN input, a zero direction, a parallel ray or a degenerate triangle", "[lab]")
{
    for (const SpecialCase& c : specialCases()) {
        const std::string n = c.name;
        if (n.rfind("inf", 0) == 0) continue;  // infinity: see the next test
        INFO(n);
        if (c.shape == SweepShape::Sphere) {
            for (SphereVariant v : kSphereVariants) {
                INFO(name(v));
                CHECK(passesSpecial<float>(v, c));
                CHECK(passesSpecial<double>(v, c));
            }
        } else {
            for (TriangleVariant v : kTriangleVariants) {
                INFO(name(v));
                CHECK(passesSpecial<float>(v, c));
                CHECK(passesSpecial<double>(v, c));
            }
        }
    }
}

TEST_CASE("Infinity: the watertight test's shear turns an infinite direction into a hit at t = 0", "[lab][triangle]")
{
    // Sx = Sy = 0 and Sz = 1/inf = 0: the ray becomes a point at the origin of the shear, inside the
    // triangle's projection, with t = 0. The plane-based variants get inf/inf = NaN and miss.
    const RayT<float> ray{{0, 0, 0}, {0, 0, -std::numeric_limits<float>::infinity()}};
    const TriangleT<float> tri{{Vec3<float>{-1, -1, -5}, Vec3<float>{1, -1, -5}, Vec3<float>{0, 1, -5}}};
    const auto t = triangleWatertight(ray, tri);
    REQUIRE(t);
    CHECK(*t == 0.0f);
    CHECK_FALSE(triangleAreaSum(ray, tri));
    CHECK_FALSE(triangleMoller(ray, tri));
}

TEST_CASE("The oracle computes in long double: it resolves what double rounds away", "[lab][oracle]")
{
    // GLM's vectors keep their scalar: the oracle's dot products are long double ones.
    static_assert(std::is_same_v<decltype(glm::dot(rt::oracle::ldvec3{}, rt::oracle::ldvec3{})), long double>);
    // A sphere of radius 1 whose centre sits 1 + 2^-60 from a ray along x: double cannot tell the
    // distance from 1 (2^-60 is below its half ulp), so at double's precision the ray grazes;
    // in long double (64-bit significand) it misses, and the oracle must say so.
    const long double eps = std::ldexp(1.0L, -60);
    const RayT<long double> ray{{-10, 0, 0}, {1, 0, 0}};
    const SphereT<long double> sphere{{0, 1 + eps, 0}, 1};
    REQUIRE(double(1 + eps) == 1.0);
    CHECK_FALSE(rt::oracle::sphere(ray, sphere));
    CHECK(rt::oracle::sphere(to<double>(ray), to<double>(sphere)));
}
