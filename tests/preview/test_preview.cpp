// The preview shows what is graded: its screenshots, from a real window and from OSMesa, hold the
// same bytes as the PNG that ./rt render writes for the same scene; its heat map is black exactly
// where two images agree; and it says what is wrong when it cannot run.
//
// The screenshots are compared exactly, not within 1/255: the preview's shader rounds each colour
// to 8 bits as writeImage does, so the framebuffer only ever receives k / 255 and stores k.
#include <filesystem>
#include <string>

#include "catch_compat.hpp"

#include "preview_test_support.hpp"
#include "rt/image_io.hpp"

namespace fs = std::filesystem;
using namespace rt::preview::test;

namespace {

fs::path render(const char* renderer, const std::string& name, const fs::path& dir)
{
    const fs::path png = dir / (std::string("render-") + name + ".png");
    const Run r = run(std::string(renderer) + " " + quote(scene(name)) + " -q -o " + quote(png));
    INFO(r.output);
    REQUIRE(r.status == 0);
    return png;
}

struct Difference {
    long pixels = 0;   // pixels where any channel differs
    float largest = 0; // the largest difference of a channel
};

Difference compare(const rt::Image& a, const rt::Image& b)
{
    REQUIRE(a.width() == b.width());
    REQUIRE(a.height() == b.height());
    Difference d;
    for (std::size_t i = 0; i < a.pixels().size(); ++i) {
        const rt::Color delta = glm::abs(a.pixels()[i] - b.pixels()[i]);
        const float m = std::max(delta.r, std::max(delta.g, delta.b));
        if (m > 0) ++d.pixels;
        d.largest = std::max(d.largest, m);
    }
    return d;
}

void requireSameImage(const fs::path& shot, const fs::path& reference)
{
    const Difference d = compare(rt::readImage(shot.string()), rt::readImage(reference.string()));
    INFO(shot.string() << " vs " << reference.string() << ": " << d.pixels << " pixels differ, by up to "
                       << d.largest * 255 << "/255");
    CHECK(d.pixels == 0);
}

// The preview's bare screenshot through OSMesa (`args`: the tree, the view), which must be
// taken: the image as the window shows it.
rt::Image headlessShot(const std::string& name, const std::string& args, const fs::path& shot)
{
    const Run r = run(std::string(RT_PREVIEW) + " " + quote(scene(name)) + " " + args + " --headless --screenshot " + quote(shot));
    INFO(r.output);
    REQUIRE(r.status == 0);
    return rt::readImage(shot.string());
}

// The heat map of the scene with these options (the tree, the view) is black: the same bytes
// everywhere. why: what to suspect when it is not.
void requireBlackHeatMap(const std::string& test, const std::string& name, const std::string& args, const std::string& why)
{
    const rt::Image heat = headlessShot(name, args, outDir(test) / "heat.png");
    const long lit = compare(heat, rt::Image(heat.width(), heat.height(), rt::Color(0))).pixels;
    INFO(lit << " pixels are not black" << why);
    CHECK(lit == 0);
}

}  // namespace

TEST_CASE("preview --headless: the OSMesa screenshot holds the bytes of ./rt render's PNG", "[preview][headless]")
{
    const fs::path dir = outDir("headless");
    for (const char* name : {"one_sphere", "spheres_and_triangles", "torus_knot_mesh"}) {
        const fs::path shot = dir / (std::string(name) + ".png");
        headlessShot(name, "--tree solution", shot);
        requireSameImage(shot, render(RT_RENDER_SOLUTION, name, dir));
    }
}

TEST_CASE("preview window: under X the window's screenshot holds the bytes of ./rt render's PNG", "[preview][window]")
{
    const fs::path dir = outDir("window");
    for (const char* name : {"spheres_and_triangles", "torus_knot_mesh"}) {
        const fs::path shot = dir / (std::string(name) + ".png");
        const Run r = run(withDisplay("timeout 120 " + std::string(RT_PREVIEW) + " " + quote(scene(name)) +
                                      " --tree solution --screenshot " + quote(shot)));
        INFO(r.output);
        REQUIRE(r.status == 0);
        requireSameImage(shot, render(RT_RENDER_SOLUTION, name, dir));
    }
}

TEST_CASE("preview heat map: the solution against itself is black", "[preview][heat]")
{
    // --tree solution loads a second, separate copy of the solution's module beside the first.
    requireBlackHeatMap("heat-self", "spheres_and_triangles", "--tree solution --view diff", "");
}

TEST_CASE("preview heat map: black exactly where the starter and the solution agree", "[preview][heat]")
{
    const fs::path dir = outDir("heat-starter");
    const rt::Image heat = headlessShot("spheres_and_triangles", "--tree starter --view diff", dir / "heat.png");
    const rt::Image starter = rt::readImage(render(RT_RENDER_STARTER, "spheres_and_triangles", dir).string());
    const rt::Image solution = rt::readImage(render(RT_RENDER_SOLUTION, "spheres_and_triangles", dir).string());
    REQUIRE(heat.width() == solution.width());
    long wrong = 0, differing = 0;
    for (std::size_t i = 0; i < heat.pixels().size(); ++i) {
        const bool same = starter.pixels()[i] == solution.pixels()[i];
        const bool black = heat.pixels()[i] == rt::Color(0);
        differing += same ? 0 : 1;
        wrong += same == black ? 0 : 1;
    }
    INFO(differing << " pixels differ between the starter and the solution; the heat map is wrong at " << wrong);
    CHECK(differing > 1000);  // the starter renders only background: the objects must show
    CHECK(wrong == 0);
}

TEST_CASE("preview heat map: the solution against its reference image is black", "[preview][heat]")
{
    // reference_images/ holds the solution's renders (./rt references): view 5 reads the PNG
    // and compares it with the float render, both rounded to 8 bits.
    requireBlackHeatMap("heat-reference", "overlapping_spheres", "--tree solution --view diff-reference",
                        ": is reference_images/overlapping_spheres.png out of date?");
}

TEST_CASE("preview --tree PATH: builds a tree folder and shows its pixels", "[preview][tree]")
{
    const fs::path dir = outDir("tree-path");
    const fs::path tree = dir / "my tree";  // a space, as a student's folder may have
    fs::create_directories(tree);
    for (const char* f : {"intersect.cpp", "trace.cpp"})
        fs::copy_file(fs::path(RT_SOURCE_DIR) / "solution" / f, tree / f);
    const fs::path shot = dir / "shot.png";
    headlessShot("one_sphere", "--tree " + quote(tree), shot);
    requireSameImage(shot, render(RT_RENDER_SOLUTION, "one_sphere", dir));
}

TEST_CASE("preview --tree PATH: a tree that does not compile is reported with the compiler's error", "[preview][tree]")
{
    const fs::path dir = outDir("tree-broken");
    const fs::path tree = dir / "broken";
    fs::create_directories(tree);
    fs::copy_file(fs::path(RT_SOURCE_DIR) / "solution" / "trace.cpp", tree / "trace.cpp");
    {
        FILE* f = std::fopen((tree / "intersect.cpp").c_str(), "w");
        REQUIRE(f);
        std::fputs("#include \"rt/student.hpp\"\nnamespace rt { this is not C++ }\n", f);
        std::fclose(f);
    }
    const Run r = run(std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")) + " --tree " + quote(tree) +
                      " --headless --screenshot " + quote(dir / "shot.png"));
    INFO(r.output);
    CHECK(r.status == 4);
    checkSays(r.output, {"does not compile", "intersect.cpp"});
    CHECK_FALSE(fs::exists(dir / "shot.png"));
}

TEST_CASE("preview without a display: names the missing DISPLAY and --headless, not a bare GLFW error", "[preview][display]")
{
    const Run r = run("env -u DISPLAY " + std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")));
    INFO(r.output);
    CHECK(r.status == 5);
    checkSays(r.output, {"DISPLAY", "--headless"});
    CHECK(r.output.find("GLFW error") == std::string::npos);
}

TEST_CASE("preview with a bad command line: exits 1 naming what is wrong", "[preview][options]")
{
    // Refused by CLI11's checks, and by the preview's own.
    Run r = run(std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")) + " --size 1 --headless --screenshot x.png");
    INFO(r.output);
    CHECK(r.status == 1);
    checkSays(r.output, {"--size"});
    r = run(std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")) + " --view heat --headless --screenshot x.png");
    INFO(r.output);
    CHECK(r.status == 1);
    checkSays(r.output, {"--view heat: expected tree, solution, reference, diff or diff-reference"});
    r = run(std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")) + " --headless");
    CHECK(r.status == 1);
    checkSays(r.output, {"--headless has no window to show"});
    CHECK(run(std::string(RT_PREVIEW) + " --help").status == 0);
}

TEST_CASE("preview with a bad scene: exits 2 naming the file", "[preview][scene]")
{
    const fs::path dir = outDir("bad-scene");
    const fs::path bad = dir / "bad.json";
    {
        FILE* f = std::fopen(bad.c_str(), "w");
        REQUIRE(f);
        std::fputs("{\"image\": {\"width\": 512, \"height\": 512},\n \"spheres\": [{\"center\": [0, 0, 0], \"radius\": -1}]}\n", f);
        std::fclose(f);
    }
    const Run r = run(std::string(RT_PREVIEW) + " " + quote(bad) + " --headless --screenshot " + quote(dir / "shot.png"));
    INFO(r.output);
    CHECK(r.status == 2);
    CHECK(r.output.find("bad.json") != std::string::npos);
    CHECK_FALSE(fs::exists(dir / "shot.png"));
}

TEST_CASE("preview --grade: view 5 counts the tree against the reference image as the grader counts, and grades it", "[preview][heat]")
{
    // The solution is within tolerance of its reference images; on the precision scene the grade is
    // the grader's precision score against the solution in double, the count against the reference.
    Run r = run(std::string(RT_PREVIEW) + " " + quote(scene("spheres_and_triangles")) + " " + quote(scene("small_sphere_far_away")) +
                " --tree solution --grade --view diff-reference");
    INFO(r.output);
    REQUIRE(r.status == 0);
    checkSays(r.output, {"rt-preview grade: scene=spheres_and_triangles truth=reference differing=0 ", "graded=yes score=4.000 points=4",
                         "rt-preview grade: scene=small_sphere_far_away truth=reference differing=0 ", "graded=yes score=3.000 points=3",
                         "graded against the solution in double"});
    // The starter: every object pixel differs from the reference image, no points.
    r = run(std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")) + " --tree starter --grade --view diff-reference");
    INFO(r.output);
    REQUIRE(r.status == 0);
    checkSays(r.output, {"scene=one_sphere truth=reference", "share=1.000000 graded=yes score=0.000 points=3"});
    // A view without a heat map has no grade to print.
    r = run(std::string(RT_PREVIEW) + " " + quote(scene("one_sphere")) + " --tree starter --grade --view solution");
    CHECK(r.status == 1);
    checkSays(r.output, {"expected diff or diff-reference"});
}

TEST_CASE("preview heat map: counts differing pixels as the grader does, against double on the precision scenes", "[preview][heat]")
{
    const fs::path dir = outDir("heat-grading");
    // The solution against itself: nothing differs, full marks.
    Run r = run(std::string(RT_PREVIEW) + " " + quote(scene("spheres_and_triangles")) +
                " --tree solution --view diff --headless --screenshot " + quote(dir / "a.png"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    // rubric.json: spheres_and_triangles is worth 4
    checkSays(r.output, {"against the solution, as the grader counts: within tolerance, full marks: 4.00 of 4 (0 pixels differ"});
    // The starter renders background only: every object pixel differs, no points.
    r = run(std::string(RT_PREVIEW) + " " + quote(scene("spheres_and_triangles")) + " --tree starter --view diff --headless --screenshot " +
            quote(dir / "b.png"));
    INFO(r.output);
    checkSays(r.output, {"pixels differ, 100.000% of the", "object pixels: grade 0.00 of 4"});
    // A precision scene: the truth is the solution in double, and the float solution keeps its
    // points by the grader's precision score (outline and shading beyond float's own).
    r = run(std::string(RT_PREVIEW) + " " + quote(scene("small_sphere_far_away")) + " --tree solution --view diff --headless --screenshot " +
            quote(dir / "c.png"));
    INFO(r.output);
    REQUIRE(r.status == 0);
    checkSays(r.output, {"against the solution in double", "full marks: 3.00 of 3", "precision scene: outline"});
}
