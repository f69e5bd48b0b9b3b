// The accuracy maps of accuracy_map.hpp, with real routines in process: the solution (the slides'
// method, solution/intersect.cpp in float) and the oracle's stable forms. What they must show is
// what the lab measured of the same methods (docs/speed-vs-accuracy.md): the slides' quadratic in
// float loses a small sphere a few hundred radii away, the stable form holds it over the whole
// sweep, and its error on the random rays is far smaller.
#include "catch_compat.hpp"
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

#include "accuracy_map.hpp"
#include "rt/student.hpp"

using namespace rt::grading;

namespace {

// The solution's routines, called as the worker calls them: each query's doubles stored as real.
MapRoutines solutionInProcess()
{
    MapRoutines r;
    r.who = "the solution (the slides' method)";
    r.spheres = [](const std::vector<SphereQuery>& queries) {
        std::vector<rt::grading::protocol::Answer> out;
        for (const SphereQuery& q : queries) {
            const rt::Ray ray{{rt::real(q.ray[0]), rt::real(q.ray[1]), rt::real(q.ray[2])},
                              {rt::real(q.ray[3]), rt::real(q.ray[4]), rt::real(q.ray[5])}};
            const rt::Sphere s{{rt::real(q.sphere[0]), rt::real(q.sphere[1]), rt::real(q.sphere[2])}, rt::real(q.sphere[3])};
            const auto t = rt::intersectSphere(ray, s);
            out.push_back({t ? 1u : 0u, t ? double(*t) : 0.0});
        }
        return out;
    };
    r.triangles = [](const std::vector<TriangleQuery>& queries) {
        std::vector<rt::grading::protocol::Answer> out;
        for (const TriangleQuery& q : queries) {
            const rt::Ray ray{{rt::real(q.ray[0]), rt::real(q.ray[1]), rt::real(q.ray[2])},
                              {rt::real(q.ray[3]), rt::real(q.ray[4]), rt::real(q.ray[5])}};
            rt::Triangle tri;
            for (int v = 0; v < 3; ++v) tri.p[v] = {rt::real(q.p[3 * v]), rt::real(q.p[3 * v + 1]), rt::real(q.p[3 * v + 2])};
            const auto t = rt::intersectTriangle(ray, tri);
            out.push_back({t ? 1u : 0u, t ? double(*t) : 0.0});
        }
        return out;
    };
    r.speedRatio = 1;
    return r;
}

const MapSweep& sweep(const MapSeries& s, const std::string& id)
{
    for (const MapSweep& m : s.sweeps)
        if (m.id == id) return m;
    FAIL("no sweep " << id << " in the map of " << s.who);
    throw;
}

std::string written(const std::string& text)
{
    char name[] = "/tmp/rt-accuracy-XXXXXX";
    const int fd = mkstemp(name);
    REQUIRE(fd >= 0);
    REQUIRE(write(fd, text.data(), text.size()) == ssize_t(text.size()));
    close(fd);
    return name;
}

std::string refusal(const std::string& csv)
{
    const std::string path = written(csv);
    std::string what;
    try {
        readLabAccuracy(path);
    } catch (const std::runtime_error& e) {
        what = e.what();
    }
    std::remove(path.c_str());
    return what;
}

}  // namespace

TEST_CASE("accuracy map: the slides' quadratic in float loses the far sphere, the stable form holds it", "[accuracy]")
{
    MapOptions options;
    options.raysPerStep = 40;
    options.randomRays = 4000;
    const AccuracyMap map = mapAccuracy({solutionInProcess(), stableRoutines(false)}, options);
    REQUIRE(map.series.size() == 2);
    const MapSeries& slides = map.series[0];
    const MapSeries& stable = map.series[1];
    CHECK(slides.failure.empty());
    CHECK(slides.sweeps.size() == 9);  // the lab's four sphere sweeps and five triangle sweeps
    const MapSweep& far = sweep(slides, "sphere-distance");
    INFO("the slides' quadratic holds up to d/r = " << far.holdsUpTo << "; the lab's full run: 316");
    CHECK_FALSE(far.wholeSweep);
    CHECK(far.holdsUpTo >= 10);
    CHECK(far.holdsUpTo < 1e4);
    CHECK(sweep(stable, "sphere-distance").wholeSweep);
    // The same steps for both: every tree is asked the same rays.
    CHECK(far.steps.size() == sweep(stable, "sphere-distance").steps.size());
    CHECK(far.steps.front().rays == 40);
    // The random rays: the lab's 99th percentiles are 5.8e-6 and 2.1e-7 on 400000 of them.
    INFO("p99 of the random sphere rays: slides " << slides.p99RelError[0] << ", stable " << stable.p99RelError[0]);
    CHECK(slides.randomRays[0] == 4000);
    CHECK(slides.p99RelError[0] > 5 * stable.p99RelError[0]);
    CHECK(stable.p99RelError[0] < 1e-6);
    CHECK(slides.p99RelError[1] > 0);
}

TEST_CASE("accuracy map: a tree whose process fails keeps what it answered and says why", "[accuracy]")
{
    MapRoutines broken = solutionInProcess();
    broken.who = "yours";
    broken.triangles = [](const std::vector<TriangleQuery>&) -> std::vector<rt::grading::protocol::Answer> {
        throw TreeFailure("crashed (segmentation fault) in intersectTriangle");
    };
    MapOptions options;
    options.raysPerStep = 4;
    options.randomRays = 10;
    const AccuracyMap map = mapAccuracy({broken}, options);
    CHECK(map.series[0].failure == "crashed (segmentation fault) in intersectTriangle");
    CHECK(map.series[0].sweeps.size() == 4);  // the sphere sweeps, before the first triangle sweep
    CHECK_THAT(accuracyMapHtml(map), Catch::Matchers::Contains("yours: not mapped past its failure: crashed"));
    options.raysPerStep = 1;
    CHECK_THROWS_WITH(mapAccuracy({broken}, options), Catch::Matchers::Contains("raysPerStep must be at least 2"));
}

TEST_CASE("accuracy map: the report's fragment has a row per tree and a cell per sweep", "[accuracy]")
{
    MapOptions options;
    options.raysPerStep = 4;
    options.randomRays = 100;
    MapRoutines yours = solutionInProcess();
    yours.who = "yours";
    yours.speedRatio = 0;
    yours.speedNote = "not timed: not every image is within tolerance";
    AccuracyMap map = mapAccuracy({yours, solutionInProcess(), stableRoutines(false)}, options);
    const std::string html = accuracyMapHtml(map);
    CHECK(html.find("<svg") != std::string::npos);
    std::size_t cells = 0;
    for (std::size_t at = html.find("<rect x="); at != std::string::npos; at = html.find("<rect x=", at + 1)) ++cells;
    CHECK(cells >= 3 * 9);  // three rows of nine sweeps (and the plots' frames)
    CHECK_THAT(html, Catch::Matchers::Contains("yours: not timed"));
    CHECK_THAT(html, Catch::Matchers::Contains("the stable forms (float)"));
    // The solution is timed by definition (1): a point of the plot, not a line.
    CHECK_THAT(html, Catch::Matchers::Contains("font-weight=\"bold\">the solution (the slides' method)</text>"));
}

// Run by its own ctest after the lab's ./rt bench --quick (RT_LAB_ACCURACY_CSV: its accuracy.csv):
// what the lab writes is what the report's plot reads.
TEST_CASE("readLabAccuracy: the accuracy.csv that rt-bench --quick wrote", "[accuracy][.lab-output]")
{
    const char* csv = std::getenv("RT_LAB_ACCURACY_CSV");
    REQUIRE(csv != nullptr);
    const std::vector<LabPoint> points = readLabAccuracy(csv);
    CHECK(points.size() == 12);  // 2 sphere and 4 triangle variants, in float and double
    for (const LabPoint& p : points) {
        INFO(rt::grading::shapeOf(p.shape) << " " << p.variant << " " << rt::grading::toText(p.precision));
        CHECK(p.relativeTime > 0);
        CHECK(p.p99RelError >= 0);
        if (p.precision == rt::grading::Precision::Float && (p.variant == "slides-quadratic" || p.variant == "slides-area-sum"))
            CHECK(p.relativeTime == Approx(1.0));
    }
}

TEST_CASE("readLabAccuracy: the lab's accuracy.csv, and a file that is not it refused with the cause", "[accuracy]")
{
    const std::string head = "shape,variant,precision,rays,wrong,wrong_fraction,median_rel_error,p99_rel_error,max_rel_error,ns_per_test\n";
    const std::string good = head + "sphere,slides-quadratic,float,400000,3,7.5e-06,4.8e-07,5.8e-06,0.0001,4.1\n"
                                    "sphere,stable-quadratic,float,400000,0,0,5.2e-08,2.1e-07,1e-06,8.2\n"
                                    "triangle,slides-area-sum,float,400000,301,0.00075,6e-08,1.7e-06,1e-05,21.8\n"
                                    "triangle,moller-trumbore,double,400000,0,0,1.2e-16,3.8e-15,1e-14,6.54\n";
    const std::string path = written(good);
    const std::vector<LabPoint> points = readLabAccuracy(path);
    std::remove(path.c_str());
    REQUIRE(points.size() == 4);
    CHECK(points[1].relativeTime == Approx(2.0));
    CHECK(points[3].relativeTime == Approx(0.3));
    CHECK(points[3].p99RelError == Approx(3.8e-15));

    CHECK_THAT(refusal("shape,variant\n"), Catch::Matchers::Contains("no column 'precision'"));
    CHECK_THAT(refusal(head + "sphere,slides-quadratic,float,1,0,0,0,x,0,4\n"), Catch::Matchers::Contains(":2: p99_rel_error or ns_per_test is not a number"));
    CHECK_THAT(refusal(head + "sphere,stable-quadratic,float,1,0,0,0,1e-7,0,4\n"),
               Catch::Matchers::Contains("no row for slides-quadratic in float"));
    CHECK_THAT(refusal(head + "sphere,slides-quadratic,float\n"), Catch::Matchers::Contains(":2: 3 fields, the header has 10"));
    CHECK_THAT(refusal(""), Catch::Matchers::Contains("empty, not the lab's accuracy.csv"));
}
