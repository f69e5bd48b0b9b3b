// Hidden intersection tests: the handout does not carry them, so a submission cannot be fitted
// to them. Same conventions as tests/public (tags [sphere]/[triangle], [hit]/[miss]).
#include "test_support.hpp"

using namespace rt;
using rt::test::describe;
using rt::test::nearT;

TEST_CASE("intersectSphere: a diagonal ray at an off-axis sphere hits the near side", "[sphere][hit][hidden][from-outside]")
{
    // s = (-3, -3, -3), v = (1, 1, 1) / unnormalised: the centre (1, 1, 1) is at t = 4, radius sqrt(3) = 1 step.
    const Ray ray{{-3, -3, -3}, {1, 1, 1}};
    const auto t = intersectSphere(ray, Sphere{{1, 1, 1}, real(std::sqrt(3.0))});
    INFO(describe(ray) << " at c = (1, 1, 1), r = sqrt(3): the roots are t = 3 and t = 5; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(3.0));
}

TEST_CASE("intersectSphere: a large radius is squared, not doubled", "[sphere][hit][hidden][from-outside]")
{
    const Ray ray{{0, 0, 20}, {0, 0, -2}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 5});
    INFO(describe(ray) << " at a radius-5 sphere: the near side is 15 away, |v| = 2, so t = 7.5; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(7.5));
}

TEST_CASE("intersectSphere: from inside, off-centre and sideways, the one root ahead", "[sphere][hit][hidden][from-inside]")
{
    // From (1, 0, 0) along +y inside a radius-2 sphere at the origin: y^2 = 4 - 1, t = sqrt(3).
    const Ray ray{{1, 0, 0}, {0, 1, 0}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << ": t1 = -sqrt(3) is behind, so t2 = sqrt(3) = 1.7320508; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(std::sqrt(3.0)));
}

TEST_CASE("intersectSphere: a ray pointing away from a sphere ahead of its back misses", "[sphere][miss][hidden][behind]")
{
    const Ray ray{{0, 0, 5}, {0.1f, 0, 1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " moves away from the sphere: both roots are negative; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectTriangle: a triangle far from the origin in a slanted plane", "[triangle][hit][hidden][far]")
{
    // The plane x + y + z = 12 through (4, 4, 4); the ray along -z from (4, 4, 10) meets it at z = 4.
    const Triangle tri{{vec3{6, 3, 3}, vec3{3, 6, 3}, vec3{3, 3, 6}}};
    const Ray ray{{4, 4, 10}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << " at the triangle (6,3,3), (3,6,3), (3,3,6): it meets the plane at (4, 4, 4), t = 6; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(6.0));
}

TEST_CASE("intersectTriangle: clockwise vertices are hit the same", "[triangle][hit][hidden][back-side]")
{
    const Triangle tri{{vec3{0, 0, -2}, vec3{0, 1, -2}, vec3{1, 0, -2}}};
    const Ray ray{{0.25f, 0.25f, 0}, {0, 0, -0.5f}};
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << ": the plane z = -2 is 2 away and |v| = 0.5, so t = 4; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.0));
}

TEST_CASE("intersectTriangle: a point beyond the hypotenuse misses", "[triangle][miss][hidden][outside]")
{
    // (0.6, 0.6) is outside the triangle (0,0), (1,0), (0,1): the areas sum to 1.4.
    const Triangle tri{{vec3{0, 0, 0}, vec3{1, 0, 0}, vec3{0, 1, 0}}};
    const Ray ray{{0.6f, 0.6f, 3}, {0, 0, -1}};
    const auto t = intersectTriangle(ray, tri);
    INFO(describe(ray) << " meets the plane outside the triangle; got " << describe(t));
    CHECK_FALSE(t);
}
