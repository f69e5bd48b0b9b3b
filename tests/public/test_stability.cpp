// Stability at the extremes: inputs a real renderer meets (a far sphere, a thin triangle, a grazing
// ray, a camera inside a sphere, a ray parallel to the plane). The inputs the slides do not cover
// (NaN, infinity, a zero direction, degenerate triangles) are in test_robustness.cpp. Every threshold here is one that the slides' formulas meet
// in float; where the slides' formulas stop meeting them is measured by ./rt bench (the lab).
#include <cmath>
#include <limits>

#include "test_support.hpp"

using namespace rt;
using rt::test::describe;

namespace {

// The lab's stated tolerance: a tenth of a pixel at 512 pixels for the kit's fields of view.
Catch::Matchers::Floating::WithinRelMatcher within1e4(long double expected)
{
    return Catch::Matchers::WithinRel(double(expected), 1e-4);
}

// The exact roots for the inputs as stored in real, in long double, for the expected values.
struct Roots { long double near, far; bool real; };
Roots sphereRoots(const Ray& ray, const Sphere& s)
{
    long double q[3], v[3];
    for (int a = 0; a < 3; ++a) {
        q[a] = (long double)ray.origin[a] - (long double)s.center[a];
        v[a] = ray.direction[a];
    }
    const long double A = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const long double b = q[0] * v[0] + q[1] * v[1] + q[2] * v[2];
    const long double C = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] - (long double)s.radius * s.radius;
    const long double D = b * b - A * C;
    if (D < 0) return {0, 0, false};
    return {(-b - std::sqrt(D)) / A, (-b + std::sqrt(D)) / A, true};
}

const Triangle kTriangle{{vec3{-1, -1, -5}, vec3{1, -1, -5}, vec3{0, 1, -5}}};
const Sphere kSphere{{0, 0, -5}, 1};
const Ray kDown{{0, 0, 0}, {0, 0, -1}};

}  // namespace

// ---------------------------------------------------------------------------------------------
// The slides' "If denominator is zero: no intersection", at the extremes

TEST_CASE("stability: a ray parallel to the triangle's plane is no hit", "[stability][triangle][parallel]")
{
    const Ray above{{-3, 0, real(-4.5)}, {1, 0, 0}};
    INFO(describe(above) << " runs 0.5 above the plane z = -5: N.v = 0, slide \"Plane\": no intersection");
    CHECK_FALSE(intersectTriangle(above, kTriangle));
    const Ray inPlane{{-3, 0, -5}, {1, 0, 0}};
    INFO(describe(inPlane) << " lies in the plane: N.v = 0 again, and no single t exists");
    CHECK_FALSE(intersectTriangle(inPlane, kTriangle));
}

// ---------------------------------------------------------------------------------------------
// Extremes a renderer meets, at magnitudes the slides' formulas handle in float

TEST_CASE("stability: the origin inside a sphere away from the origin gives the far root", "[stability][sphere][from-inside][far]")
{
    // A radius-10 sphere around (100, -50, 30), the ray starting 3 from its centre.
    const Sphere s{{100, -50, 30}, 10};
    const Ray ray{{103, -50, 30}, {real(0.6), 0, real(0.8)}};
    const Roots roots = sphereRoots(ray, s);
    INFO(describe(ray) << ": t1 = " << double(roots.near) << " < 0 is behind, so the answer is t2 = "
                       << double(roots.far) << "; got " << describe(intersectSphere(ray, s)));
    const auto t = intersectSphere(ray, s);
    REQUIRE(t);
    CHECK_THAT(double(*t), within1e4(roots.far));
}

TEST_CASE("stability: a small sphere 100 radii away is found, and missed, correctly", "[stability][sphere][far]")
{
    // |c| = 100, r = 1; the rays pass the centre at 0.5 r (a hit) and at 1.5 r (a miss).
    const Sphere s{{60, -48, 64}, 1};
    const vec3 perpendicular{0, real(0.8), real(0.6)};  // c . perpendicular = 0
    for (const real b : {real(0.5), real(-0.5), real(1.5), real(-1.5)}) {
        const vec3 target = s.center + b * perpendicular;
        const Ray ray{{0, 0, 0}, target / glm::length(target)};
        const Roots roots = sphereRoots(ray, s);
        const auto t = intersectSphere(ray, s);
        INFO(describe(ray) << " passes the centre at " << double(b) << " r; got " << describe(t));
        if (std::abs(b) < 1) {
            REQUIRE(t);
            CHECK_THAT(double(*t), within1e4(roots.near));
        } else {
            CHECK_FALSE(t);
        }
    }
}

TEST_CASE("stability: a triangle 1000 sizes away is found with the right t", "[stability][triangle][far]")
{
    const vec3 c{600, -480, -640};  // |c| = 1000
    const Triangle tri{{c + vec3{-1, -1, 0}, c + vec3{1, -1, 0}, c + vec3{0, 1, 0}}};
    const Ray ray{{0, 0, 0}, glm::normalize(c)};
    // The plane is z = -640: t = -640 / v_z for the direction as stored.
    const long double expected = -640.0L / (long double)ray.direction.z;
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << " at a triangle in the plane z = -640, 1000 away; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), within1e4(expected));
}

TEST_CASE("stability: a triangle and camera 100 from the origin behave as at the origin", "[stability][triangle][far]")
{
    const vec3 o{100, 100, 100};
    const Triangle tri{{o + kTriangle.p[0], o + kTriangle.p[1], o + kTriangle.p[2]}};
    const Ray hit{o + vec3{real(0.2), real(0.1), 0}, {0, 0, -1}};
    const Ray miss{o + vec3{real(0.9), real(0.5), 0}, {0, 0, -1}};
    const auto t = intersectTriangle(hit, tri);
    INFO(describe(hit) << ": 5 above the plane, inside the triangle; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), within1e4(5.0L));
    INFO(describe(miss) << ": well beyond the edge from (1, -1) to (0, 1), which passes x = 0.25 at this height");
    CHECK_FALSE(intersectTriangle(miss, tri));
}

TEST_CASE("stability: a ray grazing a triangle at 85 degrees gets the right t", "[stability][triangle][grazing]")
{
    // The plane z = -5 and a ray 85 degrees from its normal, aimed at the centroid (0, -1/3, -5)
    // from 2 away along the ray.
    const long double a = 85.0L * 3.14159265358979323846L / 180;
    const vec3 dir{0, real(std::sin(a)), real(-std::cos(a))};
    const vec3 target{0, real(-1.0 / 3), -5};
    const Ray ray{target - real(2) * dir, dir};
    // The exact t for the stored (rounded) origin and direction: (z0 - (-5)) / -dz.
    const long double expected = ((long double)ray.origin.z + 5) / -(long double)ray.direction.z;
    const auto t = intersectTriangle(ray, kTriangle);
    INFO(describe(ray) << " meets the plane at " << double(expected) << "; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), within1e4(expected));
}

TEST_CASE("stability: a sliver triangle, altitude 1/100 of its edge, is hit and missed correctly", "[stability][triangle][sliver]")
{
    const Triangle sliver{{vec3{-1, 0, -5}, vec3{1, 0, -5}, vec3{real(0.3), real(0.02), -5}}};
    const Ray inside{{real(0.3), real(0.01), 0}, {0, 0, -1}};   // halfway up the altitude
    const Ray outside{{real(0.3), real(0.024), 0}, {0, 0, -1}}; // 20% of the altitude above the apex
    const Ray below{{real(0.3), real(-0.004), 0}, {0, 0, -1}};  // 20% below the long edge
    const auto t = intersectTriangle(inside, sliver);
    INFO("a triangle 2 wide and 0.02 high: " << describe(inside) << " got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), within1e4(5.0L));
    INFO(describe(outside) << " and " << describe(below) << " are outside by a fifth of the altitude");
    CHECK_FALSE(intersectTriangle(outside, sliver));
    CHECK_FALSE(intersectTriangle(below, sliver));
}

TEST_CASE("stability: a point 5% of the altitude outside an edge misses, 1.001 notwithstanding", "[stability][triangle][just-outside-edge]")
{
    // The edge from (-1, -1) to (1, -1) has altitude 2 from the apex (0, 1): y = -1.1 is 5% beyond.
    const Ray ray{{0, real(-1.1), 0}, {0, 0, -1}};
    INFO(describe(ray) << ": the three areas sum to 1.1 times the whole, well over 1.001");
    CHECK_FALSE(intersectTriangle(ray, kTriangle));
}

TEST_CASE("stability: direction lengths from 1/1000 to 1000 scale a sphere's t and nothing else", "[stability][sphere][unnormalised]")
{
    for (const real k : {real(1e-3), real(1), real(1e3)}) {
        const Ray ray{{0, 0, 0}, {0, 0, -k}};
        const auto t = intersectSphere(ray, kSphere);
        INFO("|v| = " << double(k) << ": the sphere's near side is 4 away, so t = 4/|v|; got " << describe(t));
        REQUIRE(t);
        CHECK_THAT(double(*t), within1e4(4.0L / k));
    }
}

TEST_CASE("stability: direction lengths from 1/1000 to 1000 scale a triangle's t and nothing else", "[stability][triangle][unnormalised]")
{
    for (const real k : {real(1e-3), real(1), real(1e3)}) {
        const Ray ray{{0, 0, 0}, {0, 0, -k}};
        const auto t = intersectTriangle(ray, kTriangle);
        INFO("|v| = " << double(k) << ": the plane is 5 away, so t = 5/|v|; got " << describe(t));
        REQUIRE(t);
        CHECK_THAT(double(*t), within1e4(5.0L / k));
    }
}
