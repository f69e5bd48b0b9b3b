// intersectSphere, case by case as the slides "Spheres" to "Note..." list them.
#include "test_support.hpp"

using namespace rt;
using rt::test::describe;
using rt::test::nearT;

TEST_CASE("intersectSphere: a ray through the centre hits the near side", "[sphere][hit][from-outside]")
{
    const Ray ray{{0, 0, 5}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " at a radius-2 sphere around the origin: both roots ahead, t1 = 3 and t2 = 7; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(3.0));
}

TEST_CASE("intersectSphere: an off-centre ray returns the nearer of two positive roots", "[sphere][hit][from-outside]")
{
    // x = 1.2 on a radius-2 sphere: the chord's half-length is sqrt(4 - 1.44) = 1.6.
    const Ray ray{{1.2, 0, 6}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << ": roots 6 - 1.6 = 4.4 and 6 + 1.6 = 7.6, the smaller is the hit; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.4));
}

TEST_CASE("intersectSphere: a sphere away from the origin uses q = s - c", "[sphere][hit][from-outside]")
{
    const Ray ray{{3, -2, 1}, {1, 0, 0}};
    const auto t = intersectSphere(ray, Sphere{{10, -2, 1}, 3});
    INFO(describe(ray) << " at the sphere c = (10, -2, 1), r = 3: t = 10 - 3 - 3 = 4; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(4.0));
}

TEST_CASE("intersectSphere: an unnormalised direction scales t", "[sphere][hit][unnormalised]")
{
    // render() does not normalise its rays: t is in units of |v|.
    const Ray ray{{0, 0, 5}, {0, 0, -4}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << ": |v| = 4, so the hit at distance 3 is t = 0.75 (A = v.v is not 1); got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(0.75));
}

TEST_CASE("intersectSphere: the camera inside the sphere returns the far root", "[sphere][hit][from-inside]")
{
    const Ray ray{{0, 0, 0.5}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " from inside a radius-2 sphere: t1 = -1.5 < 0, so the answer is t2 = 2.5; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(2.5));
}

TEST_CASE("intersectSphere: a tangent ray touches at the single root", "[sphere][hit][grazing]")
{
    // The discriminant is exactly zero: B^2 = 100 = 4AC.
    const Ray ray{{2, 0, 5}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " grazes the radius-2 sphere at (2, 0, 0): discriminant 0, t = 5; got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(5.0));
}

TEST_CASE("intersectSphere: a ray starting on the surface going in hits at t = 0", "[sphere][hit][from-surface]")
{
    const Ray ray{{0, 0, 2}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " starts on the surface: t1 = 0 and t2 = 4, both >= 0, so min(t1, t2) = 0; got " << describe(t));
    REQUIRE(t);
    CHECK(std::abs(double(*t)) <= 1e-5);
}

TEST_CASE("intersectSphere: a ray that passes beside the sphere misses", "[sphere][miss][from-outside]")
{
    const Ray ray{{2.5, 0, 5}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " passes 2.5 from the centre of a radius-2 sphere: negative discriminant; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectSphere: a sphere behind the origin of the ray is not hit", "[sphere][miss][behind]")
{
    const Ray ray{{0, 0, 5}, {0, 0, 1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 2});
    INFO(describe(ray) << " points away from the sphere: t1 = -7 and t2 = -3 are both behind; got " << describe(t));
    CHECK_FALSE(t);
}

TEST_CASE("intersectSphere: the radius enters squared, C = q.q - r^2", "[sphere][hit][from-outside]")
{
    // 2.4 from the centre of a radius-3 sphere: the chord's half-length is sqrt(9 - 5.76) = 1.8.
    const Ray ray{{2.4, 0, 8}, {0, 0, -1}};
    const auto t = intersectSphere(ray, Sphere{{0, 0, 0}, 3});
    INFO(describe(ray) << " at a radius-3 sphere: t = 8 - 1.8 = 6.2 (with r instead of r^2 it would miss); got " << describe(t));
    REQUIRE(t);
    CHECK_THAT(double(*t), nearT(6.2));
}
