#include "differential.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <type_traits>
#include <random>
#include <sstream>

#include <glm/glm.hpp>

#include "rt/oracle.hpp"

namespace rt::grading {

namespace {

using LD = long double;
using Rng = std::mt19937_64;

// Every value goes through float: a float tree and a double tree then see the same numbers.
double f(double x) { return double(float(x)); }

using V3 = glm::dvec3;
using glm::cross;
using glm::length;
using glm::normalize;
using LV = glm::vec<3, LD, glm::defaultp>;
V3 rounded(V3 a) { return {f(a.x), f(a.y), f(a.z)}; }

double uniform(Rng& rng, double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
V3 inBox(Rng& rng, double h) { return {uniform(rng, -h, h), uniform(rng, -h, h), uniform(rng, -h, h)}; }
V3 onUnitSphere(Rng& rng)
{
    for (;;) {
        const V3 p = inBox(rng, 1);
        const double l = length(p);
        if (l > 0.1 && l <= 1) return (1 / l) * p;
    }
}
// Any vector perpendicular to n.
V3 perpendicular(Rng& rng, V3 n)
{
    for (;;) {
        const V3 p = cross(n, onUnitSphere(rng));
        if (length(p) > 0.1) return normalize(p);
    }
}

// A quarter of the rays have a direction of length 1, as a camera's often are; the rest from 1/20
// to 20, so that a routine that takes |v| = 1 for granted shows against the others.
double directionLength(Rng& rng)
{
    if (uniform(rng, 0, 1) < 0.25) return 1;
    return std::exp(uniform(rng, std::log(0.05), std::log(20.0)));
}

enum class Verdict { Hit, Miss, Either };

struct Truth {
    Verdict verdict;
    double t = 0;      // the exact t of a clear hit
    double scale = 1;  // how big t's rounding may be
};

bool agrees(const Truth& truth, const protocol::Answer& a)
{
    if (truth.verdict == Verdict::Either) return true;
    if (truth.verdict == Verdict::Miss) return !a.hit;
    if (!a.hit || !std::isfinite(a.t)) return false;
    return std::fabs(a.t - truth.t) <= 2e-3 * truth.scale;
}

std::string describeAnswer(const protocol::Answer& a)
{
    if (!a.hit) return "no hit";
    std::ostringstream out;
    out.precision(9);
    out << "t = " << a.t;
    return out.str();
}

std::string vecLiteral(const double* v)
{
    return "rt::vec3{rt::real(" + hexfloat(v[0]) + "), rt::real(" + hexfloat(v[1]) + "), rt::real(" + hexfloat(v[2]) + ")}";
}

std::string regression(const std::string& routine, const std::string& tag, const double* ray, const std::string& shape,
                       const std::string& what, const protocol::Answer& expected, const protocol::Answer& got)
{
    // A file of its own: saved as tests/public/<any name>.cpp, it is one more public test. The
    // query's hash in the name keeps two saved cases (the two routines, two gradings) apart in Catch2.
    unsigned long hash = 2166136261ul;  // FNV-1a, 32 bits, of the ray's and the shape's literals
    for (const char c : vecLiteral(ray) + vecLiteral(ray + 3) + shape)
        hash = ((hash ^ (unsigned char)c) * 16777619ul) & 0xfffffffful;
    std::string id(8, '0');
    for (int i = 7; i >= 0; --i, hash >>= 4) id[i] = "0123456789abcdef"[hash & 15];
    std::ostringstream out;
    out.precision(17);
    out << "// Found by the grader's differential test. Save this as a file of its own in tests/public/,\n"
        << "// e.g. tests/public/test_regression_" << tag << "_" << id << ".cpp, and ./rt test runs it.\n"
        << "#include \"catch_compat.hpp\"\n"
        << "#include \"test_support.hpp\"\n"
        << "\n"
        << "TEST_CASE(\"" << routine << ": regression found by the grader's differential test, query " << id
        << "\", \"[" << tag << "]\")\n"
        << "{\n"
        << "    // " << what << "\n"
        << "    // the solution: " << describeAnswer(expected) << "; yours: " << describeAnswer(got) << "\n"
        << "    const rt::Ray ray{" << vecLiteral(ray) << ", " << vecLiteral(ray + 3) << "};\n"
        << "    const auto t = rt::" << routine << "(ray, " << shape << ");\n";
    if (expected.hit) {
        out << "    REQUIRE(t);\n"
            << "    CHECK_THAT(double(*t), Catch::Matchers::WithinRel(" << expected.t << ", 1e-3));\n";
    } else {
        out << "    CHECK_FALSE(t);\n";
    }
    out << "}\n";
    return out.str();
}

// Whether a query is clear-cut is the grader's call, made here in long double: a ray that grazes
// a sphere or an edge, or starts on the surface, is one where rounding may decide. The answer to
// a clear-cut query, hit or miss and its t, is the oracle's (rt/oracle.hpp).

// The exact answer for a sphere, and whether it is clear-cut.
Truth sphereTruth(const SphereQuery& q)
{
    const LV s(q.ray[0], q.ray[1], q.ray[2]), v(q.ray[3], q.ray[4], q.ray[5]);
    const LV c(q.sphere[0], q.sphere[1], q.sphere[2]);
    const LD r = q.sphere[3];
    const LV d = s - c;
    const LD qq = glm::dot(d, d), qv = glm::dot(d, v), vv = glm::dot(v, v);
    const LD lenV = std::sqrt(vv), lenQ = std::sqrt(qq);
    // Distance of the line from the centre, and of the origin from the surface.
    const LD along = qv / vv;
    const LD closest = std::sqrt(std::max(LD(0), qq - along * along * vv));
    if (std::fabs(closest - r) < 2e-3L * r) return {Verdict::Either};  // grazing
    if (std::fabs(lenQ - r) < 2e-3L * r) return {Verdict::Either};     // starts on the surface
    const std::optional<LD> t = oracle::sphere(oracle::RayT<LD>{s, v}, oracle::SphereT<LD>{c, r});
    Truth truth{t ? Verdict::Hit : Verdict::Miss, t ? double(*t) : 0};
    truth.scale = double((lenQ + r) / lenV);
    return truth;
}

// The exact answer for a triangle, and whether it is clear-cut.
Truth triangleTruth(const TriangleQuery& q)
{
    const LV s(q.ray[0], q.ray[1], q.ray[2]), v(q.ray[3], q.ray[4], q.ray[5]);
    const LV p0(q.p[0], q.p[1], q.p[2]), p1(q.p[3], q.p[4], q.p[5]), p2(q.p[6], q.p[7], q.p[8]);
    const LV e1 = p1 - p0, e2 = p2 - p0;
    const LV N = glm::cross(e1, e2);
    const LD nn = glm::dot(N, N), nv = glm::dot(N, v), vv = glm::dot(v, v);
    const LV sp = s - p0;
    const LD ns = glm::dot(N, sp);
    if (nv == 0) return {Verdict::Miss};  // exactly parallel: the slides say no intersection
    const LD cosine = std::fabs(nv) / std::sqrt(nn * vv);
    if (cosine < 1e-3L) return {Verdict::Either};  // nearly parallel: rounding decides
    const LD t = -ns / nv;
    const LD distance = std::fabs(ns) / std::sqrt(nn);  // of the origin from the plane
    const LD size = std::sqrt(std::sqrt(nn));
    if (distance < 1e-3L * size) return {Verdict::Either};  // starts on the plane
    if (t < 0) return {Verdict::Miss};
    // Barycentric coordinates of ip by signed areas against N.
    const LV ip = sp + t * v;  // relative to p0
    const auto signedArea = [&](const LV& a, const LV& b) { return glm::dot(glm::cross(a, b), N) / nn; };
    const LD b2 = signedArea(e1, ip);  // weight of p2
    const LD b1 = signedArea(ip, e2);  // weight of p1
    const LD b0 = 1 - b1 - b2;
    // The slides accept areas summing to 1.001 (about 0.0005 outside an edge): a band either way.
    if (std::fabs(std::min({b0, b1, b2})) < 3e-3L) return {Verdict::Either};
    const std::optional<LD> hit = oracle::triangle(oracle::RayT<LD>{s, v}, oracle::TriangleT<LD>{{p0, p1, p2}});
    if (!hit) return {Verdict::Miss};
    Truth truth{Verdict::Hit, double(*hit)};
    truth.scale = std::max(double(*hit), double(std::sqrt(nn) / std::sqrt(vv)) * 1e-3) + double(distance / std::sqrt(vv));
    return truth;
}

// The kinds the generators draw, in the order they take turns.
constexpr RayKind kSphereKinds[] = {RayKind::FromOutside, RayKind::FromInside, RayKind::Grazing, RayKind::FromSurface,
                                    RayKind::Behind};
constexpr RayKind kTriangleKinds[] = {RayKind::ThroughInside, RayKind::Outside, RayKind::OnEdge, RayKind::AtVertex,
                                      RayKind::Behind, RayKind::Parallel};

SphereQuery sphereRay(Rng& rng, RayKind kind)
{
    const V3 c = rounded(inBox(rng, 5));
    const double r = f(uniform(rng, 0.2, 3));
    const double speed = directionLength(rng);
    V3 s, dir;
    switch (kind) {
    case RayKind::FromOutside: {  // towards a point near the sphere: hits and misses
        s = c + uniform(rng, 1.2 * r, 20 * r) * onUnitSphere(rng);
        const V3 target = c + uniform(rng, 0, 1.6 * r) * onUnitSphere(rng);
        dir = normalize(target - s);
        break;
    }
    case RayKind::FromInside:  // the far root
        s = c + uniform(rng, 0, 0.95 * r) * onUnitSphere(rng);
        dir = onUnitSphere(rng);
        break;
    case RayKind::Grazing: {  // the line passes at r times (1 +- a little)
        const V3 n = onUnitSphere(rng);
        const V3 along = perpendicular(rng, n);
        const double k = 1 + uniform(rng, -0.01, 0.01);
        const V3 touch = c + (k * r) * n;
        s = touch - uniform(rng, 1, 10) * r * along;
        dir = along;
        break;
    }
    case RayKind::FromSurface: {  // inwards or outwards
        const V3 n = onUnitSphere(rng);
        s = c + r * n;
        dir = uniform(rng, 0, 1) < 0.5 ? -1.0 * n : n;
        dir = normalize(dir + 0.5 * onUnitSphere(rng));
        break;
    }
    default: {  // RayKind::Behind: the sphere behind the origin must miss
        s = c + uniform(rng, 1.5 * r, 10 * r) * onUnitSphere(rng);
        dir = normalize(s - c + 0.3 * r * onUnitSphere(rng));
        break;
    }
    }
    s = rounded(s);
    dir = rounded(speed * dir);
    return SphereQuery{{s.x, s.y, s.z, dir.x, dir.y, dir.z}, {c.x, c.y, c.z, r}};
}

TriangleQuery triangleRay(Rng& rng, RayKind kind)
{
    V3 p0, p1, p2;
    for (;;) {
        const V3 centre = inBox(rng, 4);
        p0 = rounded(centre + uniform(rng, 0.3, 3) * onUnitSphere(rng));
        p1 = rounded(centre + uniform(rng, 0.3, 3) * onUnitSphere(rng));
        p2 = rounded(centre + uniform(rng, 0.3, 3) * onUnitSphere(rng));
        const V3 N = cross(p1 - p0, p2 - p0);
        const double longest = std::max({length(p1 - p0), length(p2 - p1), length(p0 - p2)});
        if (length(N) > 0.05 * longest * longest) break;  // no slivers: a clear inside and outside
    }
    if (kind == RayKind::Parallel) {  // exactly parallel: a triangle in the plane z = k, a ray with v.z = 0
        const double z = f(uniform(rng, -3, 3));
        p0.z = p1.z = p2.z = z;
    }
    const V3 N = normalize(cross(p1 - p0, p2 - p0));
    double b1 = 0, b2 = 0;
    switch (kind) {
    case RayKind::ThroughInside:  // well inside
        do {
            b1 = uniform(rng, 0, 1);
            b2 = uniform(rng, 0, 1);
        } while (b1 + b2 > 0.96 || b1 < 0.02 || b2 < 0.02);
        break;
    case RayKind::Outside:  // clearly outside, some just beyond an edge (a tolerance far from 1.001 shows here)
        b1 = uniform(rng, -1, 2);
        b2 = uniform(rng, -1, 2);
        if (uniform(rng, 0, 1) < 0.5) {
            b1 = uniform(rng, 0.05, 0.9);
            b2 = 1 - b1 + uniform(rng, 0.006, 0.06);
        }
        break;
    case RayKind::OnEdge:
        b1 = uniform(rng, 0, 1);
        b2 = 1 - b1 + uniform(rng, -1e-3, 1e-3);
        break;
    case RayKind::AtVertex:
        b1 = uniform(rng, -1e-3, 1e-3);
        b2 = uniform(rng, -1e-3, 1e-3);
        break;
    case RayKind::JustOutsideEdge: {  // the fixed set: 0.0032 to 0.012 of the altitude beyond it
        const double delta = uniform(rng, 0.0032, 0.012);
        const double u = uniform(rng, 0.1, 0.9);
        switch (int(uniform(rng, 0, 3))) {
        case 0:  // beyond the edge p1 p2: b0 = -delta
            b1 = u * (1 + delta);
            b2 = (1 - u) * (1 + delta);
            break;
        case 1:  // beyond p0 p2: b1 = -delta
            b1 = -delta;
            b2 = u * (1 + delta);
            break;
        default:  // beyond p0 p1: b2 = -delta
            b1 = u * (1 + delta);
            b2 = -delta;
            break;
        }
        break;
    }
    default:  // behind, parallel: anywhere near the triangle
        b1 = uniform(rng, -0.3, 1.1);
        b2 = uniform(rng, -0.3, 1.1);
        break;
    }
    const V3 target = p0 + b1 * (p1 - p0) + b2 * (p2 - p0);
    V3 s, dir;
    if (kind == RayKind::Behind) {
        s = target + uniform(rng, 0.5, 10) * ((uniform(rng, 0, 1) < 0.5 ? 1.0 : -1.0) * N + 0.4 * onUnitSphere(rng));
        dir = s - target;
    } else if (kind == RayKind::Parallel) {
        s = target + uniform(rng, 0.5, 5) * (0.3 * onUnitSphere(rng));
        s.z = p0.z + (uniform(rng, 0, 1) < 0.5 ? 0.0 : uniform(rng, -2, 2));
        dir = perpendicular(rng, V3{0, 0, 1});
        dir.z = 0;
    } else {
        s = target + uniform(rng, 0.5, 10) * normalize(N + 1.2 * onUnitSphere(rng));
        dir = target - s;
    }
    const double speed = directionLength(rng);
    s = rounded(s);
    dir = rounded(speed * normalize(dir));
    if (kind == RayKind::Parallel) dir.z = 0;
    return TriangleQuery{{s.x, s.y, s.z, dir.x, dir.y, dir.z}, {p0.x, p0.y, p0.z, p1.x, p1.y, p1.z, p2.x, p2.y, p2.z}};
}

// What went wrong on one ray, in words: "expected t = 0.41, got no hit".
RayTally::Outcome outcomeOf(const Truth& truth, const protocol::Answer& got)
{
    if (truth.verdict == Verdict::Hit && !got.hit) return RayTally::Outcome::MissedHit;
    if (truth.verdict == Verdict::Miss) return RayTally::Outcome::FalseHit;
    return RayTally::Outcome::WrongT;
}

// The largest magnitude of a query's numbers: the failing ray with the smallest is the one a
// student reads most easily.
template <typename Query>
double magnitude(const Query& q)
{
    double m = 0;
    for (double x : q.ray) m = std::max(m, std::fabs(x));
    if constexpr (std::is_same_v<Query, SphereQuery>) {
        for (double x : q.sphere) m = std::max(m, std::fabs(x));
    } else {
        for (double x : q.p) m = std::max(m, std::fabs(x));
    }
    return m;
}

// A direction whose length is 1 within rounding.
bool unitDirection(const double* ray)
{
    const double l = std::sqrt(ray[3] * ray[3] + ray[4] * ray[4] + ray[5] * ray[5]);
    return std::fabs(l - 1) < 1e-3;
}

template <typename Query, typename Make, typename TruthOf, typename Ask, typename Describe, typename Traits>
DifferentialResult differential(Routine routine, RemoteTree& submission,
                                RemoteTree& solution, std::uint64_t seed, int count, const std::vector<RayKind>& kinds,
                                int edgeCount, RayKind edgeKind, Make make, TruthOf truthOf, Ask ask, Describe describe,
                                Traits traitsOf)
{
    DifferentialResult result;
    result.routine = routine;
    result.tallies.routine = routine;
    Rng rng(seed);
    std::vector<Query> queries;
    std::vector<RayKind> kindOf;
    // The fixed rays first: a seed of their own, so that every run asks the same.
    Rng fixed(0x0ed9e5);
    for (int i = 0; i < edgeCount; ++i) {
        queries.push_back(make(fixed, edgeKind));
        kindOf.push_back(edgeKind);
    }
    for (int i = 0; i < count; ++i) {
        const RayKind kind = kinds[std::size_t(i) % kinds.size()];
        queries.push_back(make(rng, kind));
        kindOf.push_back(kind);
    }
    result.rays = long(queries.size());
    result.edgeRays = edgeCount;
    std::vector<protocol::Answer> expected, got;
    try {
        solution.restart();
        expected = ask(solution, queries);
        solution.stop();
    } catch (const TreeFailure& e) {
        result.failure = std::string("the solution failed (the grader's own error): ") + e.what();
        return result;
    }
    try {
        submission.restart();
        got = ask(submission, queries);
        submission.stop();
    } catch (const TreeFailure& e) {
        result.failure = e.what();
        return result;
    }
    auto tallyOf = [](std::vector<RayTally>& tallies, RayKind kind) -> RayTally& {
        for (RayTally& t : tallies)
            if (t.kind == kind) return t;
        tallies.emplace_back();
        tallies.back().kind = kind;
        return tallies.back();
    };
    double smallestOverall = std::numeric_limits<double>::infinity();
    std::size_t smallestIndex = 0;
    for (std::size_t i = 0; i < queries.size(); ++i) {
        const Truth truth = truthOf(queries[i]);
        if (truth.verdict == Verdict::Either) continue;
        if (!agrees(truth, expected[i])) {
            ++result.solutionOff;
            continue;
        }
        ++result.counted;
        const bool right = agrees(truth, got[i]);
        std::vector<RayTally*> tallies = {&tallyOf(result.tallies.kinds, kindOf[i])};
        for (const auto& [trait, has] : traitsOf(queries[i]))
            tallies.push_back(&tallyOf(has ? result.tallies.withTrait : result.tallies.withoutTrait, trait));
        const double size = magnitude(queries[i]);
        for (RayTally* t : tallies) {
            ++t->counted;
            if (right) continue;
            ++t->wrong;
            ++t->outcomes[std::size_t(outcomeOf(truth, got[i]))];
            if (size < t->smallestMagnitude) {
                t->smallestMagnitude = size;
                const auto [shape, what] = describe(queries[i]);
                t->smallest = "the ray " + describeRay(queries[i].ray) + " and " + what + ": the solution gives " +
                              describeAnswer(expected[i]) + ", yours " + describeAnswer(got[i]);
            }
        }
        if (right) continue;
        if (long(i) < result.edgeRays) ++result.edgeDisagreements;
        ++result.disagreements;
        if (size < smallestOverall) {
            smallestOverall = size;
            smallestIndex = i;
        }
    }
    if (result.disagreements > 0) {
        // The test case to paste is the failing ray with the smallest numbers: the easiest to follow by hand.
        const std::size_t i = smallestIndex;
        const auto [shape, what] = describe(queries[i]);
        result.smallestDisagreement = "on the ray " + describeRay(queries[i].ray) + " and " + what + ", the solution gives " +
                                   describeAnswer(expected[i]) + " and yours gives " + describeAnswer(got[i]);
        result.regressionTest = regression(toText(routine), shapeOf(routine), queries[i].ray, shape, what, expected[i], got[i]);
    }
    return result;
}

}  // namespace

DifferentialResult differentialSpheres(RemoteTree& submission, RemoteTree& solution, std::uint64_t seed,
                                       const Rubric& rubric)
{
    return differential<SphereQuery>(
        Routine::Sphere, submission, solution, seed, rubric.differentialRays,
        std::vector<RayKind>(std::begin(kSphereKinds), std::end(kSphereKinds)), 0, RayKind::FromOutside, sphereRay,
        sphereTruth,
        [](RemoteTree& t, const std::vector<SphereQuery>& q) { return t.spheres(q); },
        [](const SphereQuery& q) {
            std::ostringstream what;
            what.precision(9);
            what << "the sphere c = (" << q.sphere[0] << ", " << q.sphere[1] << ", " << q.sphere[2] << "), r = " << q.sphere[3];
            return std::pair<std::string, std::string>(
                "rt::Sphere{" + vecLiteral(q.sphere) + ", rt::real(" + hexfloat(q.sphere[3]) + ")}", what.str());
        },
        [](const SphereQuery& q) { return std::vector<std::pair<RayKind, bool>>{{RayKind::Unnormalised, !unitDirection(q.ray)}}; });
}

DifferentialResult differentialTriangles(RemoteTree& submission, RemoteTree& solution, std::uint64_t seed,
                                         const Rubric& rubric)
{
    return differential<TriangleQuery>(
        Routine::Triangle, submission, solution, seed, rubric.differentialRays,
        std::vector<RayKind>(std::begin(kTriangleKinds), std::end(kTriangleKinds)), rubric.edgeRays,
        RayKind::JustOutsideEdge, triangleRay, triangleTruth,
        [](RemoteTree& t, const std::vector<TriangleQuery>& q) { return t.triangles(q); },
        [](const TriangleQuery& q) {
            std::ostringstream what;
            what.precision(9);
            what << "the triangle p0 = (" << q.p[0] << ", " << q.p[1] << ", " << q.p[2] << "), p1 = (" << q.p[3] << ", "
                 << q.p[4] << ", " << q.p[5] << "), p2 = (" << q.p[6] << ", " << q.p[7] << ", " << q.p[8] << ")";
            return std::pair<std::string, std::string>("rt::Triangle{{" + vecLiteral(q.p) + ", " + vecLiteral(q.p + 3) +
                                                           ", " + vecLiteral(q.p + 6) + "}}",
                                                       what.str());
        },
        [](const TriangleQuery& q) {
            // The back side: N . v > 0, with N = (p1 - p0) x (p2 - p0) as the vertices' order makes it.
            const V3 p0(q.p[0], q.p[1], q.p[2]), p1(q.p[3], q.p[4], q.p[5]), p2(q.p[6], q.p[7], q.p[8]);
            const V3 v(q.ray[3], q.ray[4], q.ray[5]);
            const bool back = glm::dot(cross(p1 - p0, p2 - p0), v) > 0;
            return std::vector<std::pair<RayKind, bool>>{{RayKind::Unnormalised, !unitDirection(q.ray)},
                                                         {RayKind::BackSide, back}};
        });
}

TestEntry differentialEntry(const DifferentialResult& d, const Rubric& rubric)
{
    TestEntry e;
    e.group = groupOf(d.routine);
    e.name = toText(e.group) + ": " + toText(d.routine) + ": differential test against the solution on " +
             std::to_string(d.rays) + " rays";
    e.maxScore = rubric.differentialPoints.count(e.group) ? rubric.differentialPoints.at(e.group) : 0;
    e.score = d.failure.empty() && d.counted > 0 ? rubric.differential.score(d.share(), e.maxScore) : 0;
    e.passed = e.score >= e.maxScore - 1e-9;
    e.routine = d.routine;
    if (!d.failure.empty()) {
        e.output = d.failure;
        e.reduction = "it did not run to its end: " + d.failure;
        return e;
    }
    char share[64];
    std::snprintf(share, sizeof share, "%.2f%%", 100 * d.share());
    char band[160];
    std::snprintf(band, sizeof band, "up to %.2g%% earns every point, %.2g%% or more none, linear between",
                  100 * rubric.differential.fullAt, 100 * rubric.differential.zeroFrom);
    e.output = std::to_string(d.counted) + " of the rays are clear-cut (grazing, edge and vertex rays where rounding "
               "decides are left out); " + std::to_string(d.disagreements) + " disagree with the solution (" + share +
               "; " + band + ").";
    if (d.edgeRays > 0)
        e.output += " Of the " + std::to_string(d.edgeRays) + " rays that pass just outside an edge (0.3% to 1.2% of "
                    "the altitude beyond it, where the slides' 1.001 says miss), " + std::to_string(d.edgeDisagreements) +
                    " hit.";
    if (!e.passed)
        e.reduction = std::to_string(d.disagreements) + " of the " + std::to_string(d.counted) +
                      " clear-cut rays disagree with the solution (" + share + "; " + band + ")";
    if (d.disagreements > 0)
        e.output += "\nThe wrong ray with the smallest numbers: " + d.smallestDisagreement +
                    "\nAs a test case to paste into a test file:\n" + d.regressionTest;
    return e;
}

}  // namespace rt::grading
