// Robustness beyond the slides: inputs a renderer must survive although the slides never mention
// them (a NaN, an infinite origin, a zero direction, a degenerate triangle). They score in their
// own rubric group, "robustness"; docs/student-guide.md ("Beyond the slides") says what to write.
#include <cmath>
#include <limits>

#include "test_support.hpp"

using namespace rt;

namespace {

const real kNaN = std::numeric_limits<real>::quiet_NaN();
const real kInf = std::numeric_limits<real>::infinity();

const Triangle kTriangle{{vec3{-1, -1, -5}, vec3{1, -1, -5}, vec3{0, 1, -5}}};
const Sphere kSphere{{0, 0, -5}, 1};
const Ray kDown{{0, 0, 0}, {0, 0, -1}};

}  // namespace

TEST_CASE("robustness: a NaN anywhere in a sphere query is no hit", "[robustness][sphere][nan]")
{
    const Ray nanOrigin{{kNaN, 0, 0}, kDown.direction};
    const Ray nanDirection{kDown.origin, {0, kNaN, -1}};
    INFO("a NaN compares false with everything: a test written as `t >= 0` rejects it, one written as "
         "`!(t < 0)` lets it through as a hit");
    CHECK_FALSE(intersectSphere(nanOrigin, kSphere));
    CHECK_FALSE(intersectSphere(nanDirection, kSphere));
    CHECK_FALSE(intersectSphere(kDown, Sphere{{0, 0, kNaN}, 1}));
    CHECK_FALSE(intersectSphere(kDown, Sphere{kSphere.center, kNaN}));
}

TEST_CASE("robustness: a NaN anywhere in a triangle query is no hit", "[robustness][triangle][nan]")
{
    const Ray nanOrigin{{kNaN, 0, 0}, kDown.direction};
    const Ray nanDirection{kDown.origin, {kNaN, 0, -1}};
    const Triangle nanVertex{{vec3{kNaN, -1, -5}, kTriangle.p[1], kTriangle.p[2]}};
    CHECK_FALSE(intersectTriangle(nanOrigin, kTriangle));
    CHECK_FALSE(intersectTriangle(nanDirection, kTriangle));
    CHECK_FALSE(intersectTriangle(kDown, nanVertex));
}

// Each test asks one routine, so that its points follow that routine alone (the stub rule,
// docs/grading.md).
TEST_CASE("robustness: an infinite ray origin is no hit for a sphere", "[robustness][sphere][infinite]")
{
    const Ray farAway{{0, 0, kInf}, {0, 0, -1}};
    INFO("inf - inf is NaN: the computed t must not pass as a hit");
    CHECK_FALSE(intersectSphere(farAway, kSphere));
}

TEST_CASE("robustness: an infinite ray origin is no hit for a triangle", "[robustness][triangle][infinite]")
{
    const Ray farAway{{0, 0, kInf}, {0, 0, -1}};
    INFO("inf - inf is NaN: the computed t must not pass as a hit");
    CHECK_FALSE(intersectTriangle(farAway, kTriangle));
}

TEST_CASE("robustness: a zero direction is no hit for a sphere", "[robustness][sphere][zero-direction]")
{
    const Ray still{{0, 0, 0}, {0, 0, 0}};
    INFO("A = v.v = 0: the quadratic's roots are 0/0");
    CHECK_FALSE(intersectSphere(still, kSphere));
}

TEST_CASE("robustness: a zero direction is no hit for a triangle", "[robustness][triangle][zero-direction]")
{
    const Ray still{{0, 0, 0}, {0, 0, 0}};
    INFO("the plane's denominator N.v is 0");
    CHECK_FALSE(intersectTriangle(still, kTriangle));
}

TEST_CASE("robustness: degenerate triangles are no hit", "[robustness][triangle][degenerate]")
{
    const Triangle collinear{{vec3{-1, 0, -5}, vec3{0, 0, -5}, vec3{1, 0, -5}}};
    const Triangle twoEqual{{vec3{-1, -1, -5}, vec3{-1, -1, -5}, vec3{0, 1, -5}}};
    const Triangle point{{vec3{0, 0, -5}, vec3{0, 0, -5}, vec3{0, 0, -5}}};
    INFO("N = (p1 - p0) x (p2 - p0) = 0: the plane is undefined (and alpha = 1 / |N| is infinite), "
         "even for a ray straight through the points");
    CHECK_FALSE(intersectTriangle(kDown, collinear));
    CHECK_FALSE(intersectTriangle(kDown, twoEqual));
    CHECK_FALSE(intersectTriangle(kDown, point));
}
