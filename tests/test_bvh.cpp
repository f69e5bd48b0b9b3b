// The BVH gives exactly the hit that testing every triangle in index order gives, with the same
// routine: on the kit's mesh, on triangle soups, from inside the mesh, with a routine that
// answers negative t, and on degenerate input. Built as the kit builds it (the SIMD walks where
// SSE2 is there, AVX chosen at run time), with RT_BVH_SCALAR (the fallback walk), in double, and
// with -mavx (the AVX walk alone) where the machine runs AVX.
#include "catch_compat.hpp"

#include <cmath>
#include <random>
#include <string>

#include "rt/trace.hpp"
#include "scene_files.hpp"

using namespace rt;

namespace {

using Answer = std::optional<std::pair<std::uint32_t, real>>;
constexpr real kInf = std::numeric_limits<real>::infinity();

// The loop traceRay runs over loose triangles: the first triangle with the least t below tMax.
template <class F>
Answer bruteForce(std::size_t count, real tMax, F&& intersect)
{
    Answer best;
    real tBest = tMax;
    for (std::uint32_t i = 0; i < count; ++i)
        if (const std::optional<real> t = intersect(i); t && *t < tBest) {
            tBest = *t;
            best = std::pair{i, *t};
        }
    return best;
}

// Möller–Trumbore without its t >= 0 check: where the ray's line crosses the triangle, behind
// the origin too, as a submission that forgets the check answers.
std::optional<real> lineHit(const Ray& ray, const Triangle& tri)
{
    const vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const vec3 pv = glm::cross(ray.direction, e2);
    const real det = glm::dot(e1, pv);
    if (!(std::abs(det) > real(0))) return std::nullopt;
    const real inv = real(1) / det;
    const vec3 tv = ray.origin - tri.p[0];
    const real u = glm::dot(tv, pv) * inv;
    if (!(u >= real(0) && u <= real(1))) return std::nullopt;
    const vec3 qv = glm::cross(tv, e1);
    const real v = glm::dot(ray.direction, qv) * inv;
    if (!(v >= real(0) && u + v <= real(1))) return std::nullopt;
    return glm::dot(e2, qv) * inv;
}

std::vector<Triangle> soup(int n, std::uint32_t seed, double size)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Triangle> tris;
    for (int i = 0; i < n; ++i) {
        const vec3 c(u(rng) * 2, u(rng) * 2, u(rng) * 2);
        Triangle t;
        for (vec3& p : t.p) p = c + vec3(u(rng), u(rng), u(rng)) * real(size);
        tris.push_back(t);
    }
    return tris;
}

// Rays from outside and from inside the box [-2.5, 2.5]^3, in every direction, some axis-aligned.
std::vector<Ray> rays(int n, std::uint32_t seed)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Ray> out;
    for (int i = 0; i < n; ++i) {
        const real reach = (i % 3 == 0) ? real(2.5) : real(6);
        vec3 o(u(rng) * reach, u(rng) * reach, u(rng) * reach);
        vec3 d(u(rng), u(rng), u(rng));
        if (i % 7 == 0) d = vec3(0, 0, u(rng) < 0 ? -1 : 1);
        if (i % 3 == 1) d = -o + vec3(u(rng), u(rng), u(rng)) * real(0.8);  // towards the middle
        out.push_back(Ray{o, d});
    }
    return out;
}

// Checks the BVH against brute force over `tris` with routine hit(ray, triangle), for every ray;
// returns how many rays hit and how many hit at negative t.
template <class Hit>
std::pair<int, int> checkAgainstBruteForce(const Bvh& bvh, const std::vector<Triangle>& tris, const std::vector<Ray>& rs,
                                           Hit hit, real tMax = kInf)
{
    int hits = 0, behind = 0;
    for (std::size_t i = 0; i < rs.size(); ++i) {
        const Ray& ray = rs[i];
        auto routine = [&](std::uint32_t k) { return hit(ray, tris[k]); };
        const Answer expected = bruteForce(tris.size(), tMax, routine);
        const Answer got = bvh.closestHit(ray, tMax, routine);
        INFO("ray " << i << ": origin " << ray.origin.x << ' ' << ray.origin.y << ' ' << ray.origin.z << ", direction "
                    << ray.direction.x << ' ' << ray.direction.y << ' ' << ray.direction.z);
        REQUIRE(bool(got) == bool(expected));
        if (!got) continue;
        ++hits;
        if (got->second < 0) ++behind;
        REQUIRE(got->first == expected->first);
        REQUIRE(got->second == expected->second);
    }
    return {hits, behind};
}

std::optional<real> studentHit(const Ray& ray, const Triangle& tri) { return intersectTriangle(ray, tri); }

}  // namespace

TEST_CASE("Bvh walks with SIMD exactly where the build allows it", "[bvh]")
{
#if defined(RT_BVH_SCALAR) || !defined(__SSE2__) || defined(RT_REAL_DOUBLE)
    CHECK(RT_BVH_SIMD == 0);
    CHECK(RT_BVH_AVX == 0);
    CHECK(std::string(Bvh::walkName()) == "scalar");
#else
    CHECK(RT_BVH_SIMD == 1);
    // GCC and Clang compile the AVX walk into every SIMD build; closestHit takes it where the
    // processor runs AVX, and without asking in a build for AVX.
    CHECK(RT_BVH_AVX == 1);
#if defined(__AVX__)
    CHECK(RT_BVH_AVX_ONLY == 1);
    CHECK(std::string(Bvh::walkName()) == "AVX");
#else
    CHECK(RT_BVH_AVX_ONLY == 0);
    CHECK(std::string(Bvh::walkName()) == (Bvh::cpuRunsAvx() ? "AVX" : "SSE"));
#endif
#endif
}

TEST_CASE("Bvh, closest hit agrees with testing every triangle on the kit's mesh", "[bvh]")
{
    const Scene scene = loadScene(rt::test::sourcePath("scenes/torus_knot_mesh.json"));
    const Mesh& mesh = scene.meshes.at(0);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Ray> rs;
    for (int i = 0; i < 3000; ++i) rs.push_back(Ray{vec3(u(rng), u(rng), 4) * real(1.5), vec3(u(rng) * 0.6, u(rng) * 0.6, -1)});
    const auto [hits, behind] = checkAgainstBruteForce(mesh.bvh, mesh.triangles, rs, studentHit);
    CHECK(hits > 200);  // the rays are aimed so that a good share hits the knot
    CHECK(behind == 0);

    // From inside the knot's box, in every direction.
    const auto [hitsInside, behindInside] = checkAgainstBruteForce(mesh.bvh, mesh.triangles, rays(3000, 3), studentHit);
    CHECK(hitsInside > 300);
    CHECK(behindInside == 0);
}

TEST_CASE("Bvh hears a negative t as the loop over loose triangles does", "[bvh]")
{
    // A routine without the t >= 0 check finds triangles behind the origin; so must the BVH, or a
    // mesh would hide the mistake that a loose triangle shows.
    const Scene scene = loadScene(rt::test::sourcePath("scenes/torus_knot_mesh.json"));
    const Mesh& mesh = scene.meshes.at(0);
    const auto [hits, behind] = checkAgainstBruteForce(mesh.bvh, mesh.triangles, rays(3000, 5), lineHit);
    CHECK(hits > 300);
    CHECK(behind > 100);

    const std::vector<Triangle> tris = soup(3000, 11, 0.3);
    const Bvh bvh(tris);
    const auto [soupHits, soupBehind] = checkAgainstBruteForce(bvh, tris, rays(1000, 6), lineHit);
    CHECK(soupHits > 500);
    CHECK(soupBehind > 200);
    // tMax below zero: only hits farther behind the origin count.
    const auto [capped, cappedBehind] = checkAgainstBruteForce(bvh, tris, rays(1000, 6), lineHit, real(-0.5));
    CHECK(capped > 50);
    CHECK(cappedBehind == capped);
}

TEST_CASE("Bvh agrees with testing every triangle on soups, below tMax, for any thread count", "[bvh]")
{
    const std::vector<Triangle> tris = soup(5000, 1, 0.25);
    for (int threads : {1, 2, 3, 8}) {
        INFO(threads << " threads");
        const Bvh bvh(tris, threads);
        checkAgainstBruteForce(bvh, tris, rays(600, 2), studentHit);
        checkAgainstBruteForce(bvh, tris, rays(600, 2), studentHit, real(2));
    }
    // Large enough to bin on several threads at the top of the tree.
    const std::vector<Triangle> many = soup(150000, 4, 0.02);
    const Bvh bvh(many, 3);
    const auto [hits, behind] = checkAgainstBruteForce(bvh, many, rays(150, 8), lineHit);
    CHECK(hits > 50);
    CHECK(behind > 10);
}

TEST_CASE("Bvh renumbered in leaf order agrees with testing every triangle in the new order", "[bvh]")
{
    const std::vector<Triangle> tris = soup(6000, 17, 0.2);
    Bvh bvh(tris, 2);
    const std::vector<std::uint32_t> before = bvh.order();
    const std::vector<std::uint32_t> order = bvh.renumberInLeafOrder();
    CHECK(order == before);
    std::vector<int> seen(tris.size(), 0);
    for (std::uint32_t old : order) ++seen[old];
    CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
    for (std::uint32_t i = 0; i < bvh.order().size(); ++i) REQUIRE(bvh.order()[i] == i);
    std::vector<Triangle> renumbered(tris.size());
    for (std::size_t i = 0; i < order.size(); ++i) renumbered[i] = tris[order[i]];
    const auto [hits, behind] = checkAgainstBruteForce(bvh, renumbered, rays(800, 18), lineHit);
    CHECK(hits > 100);
    CHECK(behind > 10);
    // Every walk asks about the same triangles of the new order.
    for (const Ray& ray : rays(300, 19)) {
        std::vector<std::uint32_t> asked, askedScalar;
        const Answer got = bvh.closestHit(ray, kInf, [&](std::uint32_t k) {
            asked.push_back(k);
            return lineHit(ray, renumbered[k]);
        });
        const Answer scalar = bvh.closestHitScalar(ray, kInf, [&](std::uint32_t k) {
            askedScalar.push_back(k);
            return lineHit(ray, renumbered[k]);
        });
        REQUIRE(asked == askedScalar);
        REQUIRE(got == scalar);
    }
}

TEST_CASE("Bvh, every triangle sits in exactly one leaf and inside its box", "[bvh]")
{
    const std::vector<Triangle> tris = soup(20000, 9, 0.1);
    for (int threads : {1, 2}) {
        const Bvh bvh(tris, threads);
        std::vector<int> seen(tris.size(), 0);
        std::vector<int> parents(bvh.nodes().size(), 0);
        for (const Bvh::Node& n : bvh.nodes())
            for (int c = 0; c < Bvh::kWidth; ++c) {
                const std::uint32_t ref = n.child[c];
                if (!Bvh::isLeaf(ref)) {
                    REQUIRE(ref < bvh.nodes().size());
                    ++parents[ref];
                    continue;
                }
                const Aabb box = n.box(c);
                for (std::uint32_t i = Bvh::leafFirst(ref); i < Bvh::leafFirst(ref) + Bvh::leafCount(ref); ++i) {
                    const std::uint32_t tri = bvh.order()[i];
                    ++seen[tri];
                    for (const vec3& p : tris[tri].p)
                        for (int a = 0; a < 3; ++a) CHECK((p[a] >= box.lo[a] && p[a] <= box.hi[a]));
                }
            }
        CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
        CHECK(parents[0] == 0);
        CHECK(std::all_of(parents.begin() + 1, parents.end(), [](int p) { return p == 1; }));
        // Wide nodes: far fewer than a binary tree's 2n / leaf size.
        CHECK(bvh.nodes().size() < tris.size() / 4);
    }
}

TEST_CASE("Bvh, an axis-aligned ray along a face of the box still finds the triangle", "[bvh]")
{
    // The triangle lies in the plane z = 0, which is both faces of its flat box; the ray runs
    // through it along z, with direction components of exactly zero (1/0 = inf in the slab test).
    const std::vector<Triangle> tris{Triangle{{vec3{0, 0, 0}, vec3{1, 0, 0}, vec3{0, 1, 0}}}};
    const Bvh bvh(tris);
    for (real z : {real(-1), real(1)}) {
        const Ray ray{{0.25, 0.25, 3 * z}, {0, 0, -z}};
        const Answer hit = bvh.closestHit(ray, kInf, [&](std::uint32_t k) { return intersectTriangle(ray, tris[k]); });
        REQUIRE(hit);
        CHECK(hit->second == Approx(3));
    }
    // Along the triangle's edge x = 0, in its plane: the box is entered (0 * inf is NaN there).
    const Ray along{{0, 0.5, 0}, {0, -1, 0}};
    int asked = 0;
    bvh.closestHit(along, kInf, [&](std::uint32_t) { ++asked; return std::optional<real>{}; });
    CHECK(asked == 1);
}

TEST_CASE("Bvh on degenerate input", "[bvh]")
{
    auto always = [](real t) { return [t](std::uint32_t) { return std::optional<real>(t); }; };

    SECTION("no triangles: empty, and the routine is never asked")
    {
        const Bvh bvh{std::vector<Triangle>{}};
        CHECK(bvh.empty());
        int asked = 0;
        CHECK_FALSE(bvh.closestHit(Ray{{0, 0, 0}, {0, 0, -1}}, kInf, [&](std::uint32_t) { ++asked; return std::optional<real>(1); }));
        CHECK(asked == 0);
    }
    SECTION("one triangle")
    {
        const std::vector<Triangle> tris{Triangle{{vec3{-1, -1, 0}, vec3{1, -1, 0}, vec3{0, 1, 0}}}};
        const Bvh bvh(tris);
        REQUIRE(bvh.nodes().size() == 1);
        const Ray ray{{0, 0, 2}, {0, 0, -1}};
        const Answer hit = bvh.closestHit(ray, kInf, [&](std::uint32_t k) { return intersectTriangle(ray, tris[k]); });
        REQUIRE(hit);
        CHECK(hit->first == 0);
        CHECK(hit->second == Approx(2));
        CHECK_FALSE(bvh.closestHit(ray, real(1.5), [&](std::uint32_t k) { return intersectTriangle(ray, tris[k]); }));
        CHECK_FALSE(bvh.closestHit(Ray{{5, 5, 2}, {0, 0, -1}}, kInf, always(1)));
    }
    SECTION("all triangles identical: the lowest index wins, as in the loop")
    {
        const std::vector<Triangle> tris(5000, Triangle{{vec3{-1, -1, 0}, vec3{1, -1, 0}, vec3{0, 1, 0}}});
        const Bvh bvh(tris);
        const Ray ray{{0.1, 0, 2}, {0, 0, -1}};
        const Answer hit = bvh.closestHit(ray, kInf, [&](std::uint32_t k) { return intersectTriangle(ray, tris[k]); });
        REQUIRE(hit);
        CHECK(hit->first == 0);
        checkAgainstBruteForce(bvh, tris, rays(200, 12), lineHit);
    }
    SECTION("NaN, infinite and zero rays: no hit from the kit's routine, and the walk ends")
    {
        const std::vector<Triangle> tris = soup(2000, 13, 0.3);
        const Bvh bvh(tris);
        const real nan = std::numeric_limits<real>::quiet_NaN();
        const std::vector<Ray> bad{Ray{{nan, 0, 0}, {0, 0, -1}}, Ray{{0, 0, 5}, {0, nan, -1}},
                                   Ray{{nan, nan, nan}, {0, 0, -1}}, Ray{{0, 0, 5}, {nan, nan, nan}},
                                   Ray{{0, 0, 5}, {0, 0, 0}}, Ray{{kInf, 0, 0}, {-1, 0, 0}}};
        for (const Ray& ray : bad) {
            CHECK_FALSE(bvh.closestHit(ray, kInf, [&](std::uint32_t k) { return intersectTriangle(ray, tris[k]); }));
            // A NaN t is never closer than anything.
            CHECK_FALSE(bvh.closestHit(ray, kInf, always(nan)));
        }
        // NaN slab distances never reject a box: a ray all of NaN enters every one, and a routine
        // that answers for every triangle gets the loop's answer.
        for (std::size_t i : {2, 3}) {
            const Answer got = bvh.closestHit(bad[i], kInf, always(1));
            REQUIRE(got);
            CHECK(got->first == 0);
        }
        const Ray ok{{0, 0, 5}, {0, 0, -1}};
        CHECK_FALSE(bvh.closestHit(ok, nan, always(1)));
    }
}

#if RT_BVH_SIMD
TEST_CASE("Bvh, the SIMD walks and the scalar walk ask about the same triangles and agree", "[bvh]")
{
    const Scene scene = loadScene(rt::test::sourcePath("scenes/torus_knot_mesh.json"));
    const Mesh& mesh = scene.meshes.at(0);
    const bool avx = RT_BVH_AVX && Bvh::cpuRunsAvx();
    if (!avx) WARN("this processor does not run AVX: the AVX walk is left out");
    for (const Ray& ray : rays(3000, 21)) {
        std::vector<std::uint32_t> askedSse, askedAvx, askedScalar;
        const Answer sse = mesh.bvh.closestHitSimd(ray, kInf, [&](std::uint32_t k) {
            askedSse.push_back(k);
            return lineHit(ray, mesh.triangles[k]);
        });
        const Answer scalar = mesh.bvh.closestHitScalar(ray, kInf, [&](std::uint32_t k) {
            askedScalar.push_back(k);
            return lineHit(ray, mesh.triangles[k]);
        });
        REQUIRE(askedSse == askedScalar);
        REQUIRE(sse == scalar);
#if RT_BVH_AVX
        if (!avx) continue;
        const Answer withAvx = mesh.bvh.closestHitAvx(ray, kInf, [&](std::uint32_t k) {
            askedAvx.push_back(k);
            return lineHit(ray, mesh.triangles[k]);
        });
        REQUIRE(askedAvx == askedScalar);
        REQUIRE(withAvx == scalar);
#endif
    }
}
#endif
