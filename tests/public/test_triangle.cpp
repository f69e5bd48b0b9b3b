// intersectTriangle, case by case as the slides "Triangle" to "Code" list them.
#include "test_support.hpp"

using namespace rt;
using rt::test::describe;
using rt::test::nearT;

namespace {

// A right triangle in the plane z = z0, legs of length 2 along x and y.
Triangle rightTriangle(real z0 = 0) { return Triangle{{vec3{0, 0, z0}, vec3{2, 0, z0}, vec3{0, 2, z0}}}; }

}  // namespace

TEST_CASE("intersectTriangle: a ray through the inside hits the plane", "[triangle][hit][through-inside]")
{
    const Ray ray{{0.5, 0.5, 4}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " at the triangle (0,0,0), (2,0,0), (0,2,0): t = 4; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.0));
}

TEST_CASE("intersectTriangle: a plane away from the origin needs D = -(N . p)", "[triangle][hit][through-inside]")
{
    const Ray ray{{0.5, 0.5, 2}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, rightTriangle(-3));
    INFO(describe(ray) << " at the triangle in the plane z = -3: t = 5 (a wrong sign of D gives t = -1); got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(5.0));
}

TEST_CASE("intersectTriangle: a tilted triangle hit at an angle", "[triangle][hit][through-inside]")
{
    // The plane x + y + z = 3 through the three axis points; the ray meets it at (1, 1, 1).
    const Triangle tri{{vec3{3, 0, 0}, vec3{0, 3, 0}, vec3{0, 0, 3}}};
    const Ray ray{{-1, -1, -1}, {1, 1, 1}};
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << " at the triangle (3,0,0), (0,3,0), (0,0,3): ip = (1,1,1) at t = 2; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(2.0));
}

TEST_CASE("intersectTriangle: the back side is hit too", "[triangle][hit][back-side]")
{
    const Ray ray{{0.5, 0.5, -4}, {0, 0, 1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " from behind (N . v > 0): the test is two-sided, t = 4; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.0));
}

TEST_CASE("intersectTriangle: an unnormalised direction scales t", "[triangle][hit][unnormalised]")
{
    const Ray ray{{0.5, 0.5, 4}, {0, 0, -8}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << ": |v| = 8, so the plane at distance 4 is t = 0.5; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(0.5));
}

TEST_CASE("intersectTriangle: a point on an edge is inside (the 1.001 tolerance)", "[triangle][hit][on-edge]")
{
    // The midpoint of the hypotenuse from (2,0) to (0,2): one small triangle has no area, and
    // the other two sum to the whole. Here every step is exact and the sum is exactly 1; the
    // edge and the vertex below are points where rounding puts it above 1.
    const Ray ray{{1, 1, 4}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " through the midpoint of an edge: the areas sum to 1, which the slides accept; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.0));
}

TEST_CASE("intersectTriangle: a vertex is inside", "[triangle][hit][at-vertex]")
{
    const Ray ray{{2, 0, 4}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " through the vertex (2, 0, 0); got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.0));
}

TEST_CASE("intersectTriangle: a point on an edge whose rounded area sum exceeds 1 is inside (the 1.001 tolerance)", "[triangle][hit][on-edge]")
{
    // The point 1/8 of the way from (1, 2, -1) to (2, 2, -5) lies exactly on that edge, and every
    // input is exact in float. The areas sum to exactly the whole, but the slides' three lengths
    // |q_i| and alpha = 1 / |N| are rounded: their sum comes out one unit in the last place above 1,
    // in float and in double. A test of "<= 1" misses this point; 1.001 is there for it.
    const Triangle tri{{vec3{-1, 0, -2}, vec3{1, 2, -1}, vec3{2, 2, -5}}};
    const Ray ray{{0, 0, 0}, {real(1.125), 2, real(-1.5)}};
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << " at the triangle (-1,0,-2), (1,2,-1), (2,2,-5) meets the edge from (1,2,-1) to (2,2,-5) at t = 1;"
                          " rounded, the areas sum to a little over 1, which 1.001 accepts; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(1.0));
}

TEST_CASE("intersectTriangle: a vertex whose rounded area sum exceeds 1 is inside (the 1.001 tolerance)", "[triangle][hit][at-vertex]")
{
    // The ray from the origin through the vertex (1, 1, -1). At a vertex one small triangle is the
    // whole and the other two have no area; rounded (t, ip = s + t v, the lengths, alpha), the
    // slides' sum comes out a few units in the last place above 1, in float and in double.
    const Triangle tri{{vec3{real(1.8), real(-0.1), real(-1.7)}, vec3{1, 1, -1}, vec3{2, real(1.3), real(-1.4)}}};
    const Ray ray{{0, 0, 0}, {1, 1, -1}};
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << " at the triangle (1.8,-0.1,-1.7), (1,1,-1), (2,1.3,-1.4) meets its vertex (1, 1, -1) at t = 1;"
                          " rounded, the areas sum to a little over 1, which 1.001 accepts; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(1.0));
}

TEST_CASE("intersectTriangle: a point just outside an edge misses", "[triangle][miss][just-outside-edge]")
{
    // 0.02 beyond the edge y = 0: the areas sum to 1 + 2 * 0.02 / 2 = 1.02 of the triangle's.
    const Ray ray{{1, -0.02, 4}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " meets the plane 0.02 outside the edge y = 0: area sum 1.02 > 1.001; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectTriangle: a point in the plane far outside misses", "[triangle][miss][outside]")
{
    const Ray ray{{3, 3, 4}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " meets the plane at (3, 3, 0), outside the triangle; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectTriangle: a ray parallel to the plane misses", "[triangle][miss][parallel]")
{
    const Ray ray{{-1, 0.5, 0.5}, {1, 0, 0}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " runs parallel to the plane z = 0: N . v = 0, no intersection; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectTriangle: a ray lying in the plane misses", "[triangle][miss][parallel]")
{
    // N . v = 0 and N . s + D = 0: the slides' formula is 0 / 0 here, and a parallel ray is a miss.
    const Ray ray{{-1, 0.5, 0}, {1, 0, 0}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " lies in the triangle's plane: the denominator is zero, no hit; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectTriangle: a plane behind the origin is not hit", "[triangle][miss][behind]")
{
    const Ray ray{{0.5, 0.5, 4}, {0, 0, 1}};
    const auto t = intersectTriangle(ray, rightTriangle());
    INFO(describe(ray) << " points away from the plane: t = -4 < 0; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectTriangle: a degenerate triangle is never hit", "[triangle][miss][degenerate]")
{
    const Triangle line{{vec3{0, 0, 0}, vec3{1, 1, 0}, vec3{2, 2, 0}}};
    const Ray ray{{1, 1, 4}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, line);
    INFO(describe(ray) << " at three collinear points: N = 0, so N . v = 0 and there is no plane; got " << describe(t));
    CHECK_FALSE(t);
}
