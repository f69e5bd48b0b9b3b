// The real window, driven as a student drives it: keys and clicks sent with xdotool to the
// preview under Xvfb (or the display this test runs on). A tree that hangs or crashes costs
// its render server, never the window: the window reports it, keeps answering keys, and quits
// on Q. A compile error after R shows in the window, and a click shows the inspector.
//
// The window's interface screenshots are compared with the same screenshots drawn through
// OSMesa (--headless): the image area byte for byte, the panel within a few pixels where the
// frame's time is printed (it differs from run to run).
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "catch_compat.hpp"
#include <nlohmann/json.hpp>

#include "preview_test_support.hpp"
#include "rt/image_io.hpp"

namespace fs = std::filesystem;
using namespace rt::preview::test;

namespace {

constexpr int kPanelWidth = 380;  // Interface::kPanelWidth

// Removes the build folder of a tree folder (named by cmake/tree/folder.cmake), so that the
// preview builds it afresh and renders nothing before the build is done.
void forgetBuild(const fs::path& tree)
{
    const Run folder = run("cmake -DRT_FRAMEWORK_BUILD=" + quote(fs::path(RT_PREVIEW).parent_path()) + " -DRT_TREE_DIR=" +
                           quote(fs::absolute(tree)) + " -P " + quote(fs::path(RT_SOURCE_DIR) / "cmake/tree/folder.cmake"));
    std::string dir = folder.output;
    while (!dir.empty() && dir.back() == '\n') dir.pop_back();
    REQUIRE(dir.find("/trees/") != std::string::npos);
    fs::remove_all(dir);
}

// A tree made from the solution with a fixture's patch (tests/fixtures/NAME/patch.json), as
// the grader's tests make their mistakes.
fs::path fixtureTree(const fs::path& dir, const std::string& fixture)
{
    const fs::path tree = dir / fixture;
    fs::create_directories(tree);
    std::string source = readFile(fs::path(RT_SOURCE_DIR) / "solution" / "intersect.cpp");
    std::ifstream in(fs::path(RT_SOURCE_DIR) / "tests" / "fixtures" / fixture / "patch.json");
    const nlohmann::json patch = nlohmann::json::parse(in);
    for (const auto& r : patch.at("replacements")) {
        const std::string from = r.at("from"), to = r.at("to");
        const std::size_t at = source.find(from);
        REQUIRE(at != std::string::npos);
        source.replace(at, from.size(), to);
    }
    writeFile(tree / "intersect.cpp", source);
    fs::copy_file(fs::path(RT_SOURCE_DIR) / "solution" / "trace.cpp", tree / "trace.cpp");
    forgetBuild(tree);
    return tree;
}

// The script's common part: start the preview, find its window, send keys to it. setup runs
// before the preview starts.
std::string prelude(const fs::path& dir, const std::string& previewArgs, const std::string& setup = "")
{
    return "set -u\ncd " + quote(dir) + "\n" + setup + "\n" +
           R"(wait_for() { for i in $(seq 1 $(( $3 * 10 ))); do grep -q -- "$1" "$2" 2>/dev/null && return 0; sleep 0.1; done; echo "timed out waiting for '$1' in $2" >> result.txt; return 1; }
now() { date +%s.%N; }
)" + std::string(RT_PREVIEW) + " " + previewArgs + R"( > out.txt 2> err.txt &
PID=$!
echo "pid $PID" >> result.txt
WID=$(timeout 60 xdotool search --sync --onlyvisible --name '^rt-preview' | head -1)
[ -n "$WID" ] || { echo "no window" >> result.txt; kill -9 $PID; exit 1; }
xdotool mousemove 1270 1015  # off the window: no hover in the screenshots
key() { xdotool windowfocus --sync "$WID" 2>/dev/null; xdotool key "$1"; }
# must TEXT FILE SECONDS: wait for it, or give up on the whole script
must() { wait_for "$@" || { kill -9 $PID; exit 1; }; }
# shot NAME: S, and wait for the window's screenshot NAME-window.png
shot() { key s; wait_for "saved $1-window.png" err.txt 30; }
quit() {
  SERVERS=$(pgrep -P $PID -d ' ' rt-preview-serv || true)
  T=$(now); key q
  for i in $(seq 1 50); do kill -0 $PID 2>/dev/null || break; sleep 0.1; done
  if kill -0 $PID 2>/dev/null; then echo "still running after Q" >> result.txt; kill -9 $PID; else echo "quit in $(awk "BEGIN{print $(now) - $T}") s" >> result.txt; fi
  for s in $SERVERS; do kill -0 $s 2>/dev/null && echo "server $s left behind" >> result.txt; done
  wait $PID; echo "exit $?" >> result.txt
}
)";
}

// What a script driving the window left: its own output, its result.txt, and the preview's
// stdout (reports) and stderr (progress).
struct Driven {
    std::string output, result, out, err;
    std::string log() const { return output + "\n--- result:\n" + result + "\n--- out:\n" + out + "\n--- err:\n" + err; }
};

// Runs the script with a display: this one's, or a fresh Xvfb.
Driven drive(const fs::path& dir, const std::string& script)
{
    writeFile(dir / "drive.sh", script);
    Driven d;
    d.output = run(withDisplay("bash " + quote(dir / "drive.sh"))).output;
    d.result = readFile(dir / "result.txt");
    d.out = readFile(dir / "out.txt");
    d.err = readFile(dir / "err.txt");
    return d;
}

// Holds every scene load of the preview a script starts (through RT_PREVIEW_LOAD_GATE_FD) until
// the script calls `release`: the preview's fd 3 is a pipe from a tail that follows gate.txt,
// and each load waits for a byte of it. At the end the tail writes into a closed pipe and goes.
const char* const kLoadGate = R"(: > gate.txt
export RT_PREVIEW_LOAD_GATE_FD=3
release() { echo go >> gate.txt; }
trap release EXIT
)";
const char* const kGateArgs = " 3< <(exec tail -n +1 -f gate.txt 2>/dev/null)";

// The script's quit(): Q closed the window in time, its servers went with it, and it exited 0.
void checkQuitCleanly(const std::string& result)
{
    checkSays(result, {"quit in", "exit 0"});
    checkDoesNotSay(result, {"still running", "left behind"});
}

struct Difference {
    long pixels = 0;
    long inImage = 0;  // of them, in the image area (left of the panel)
};

Difference compare(const rt::Image& a, const rt::Image& b, int imageWidth)
{
    REQUIRE(a.width() == b.width());
    REQUIRE(a.height() == b.height());
    Difference d;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            if (a.pixel(x, y) != b.pixel(x, y)) {
                ++d.pixels;
                if (x < imageWidth) ++d.inImage;
            }
    return d;
}

// Pixels of the panel (right of the image) that differ between two window screenshots.
long panelDifference(const rt::Image& a, const rt::Image& b)
{
    REQUIRE(a.width() == b.width());
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = a.width() - kPanelWidth; x < a.width(); ++x) n += a.pixel(x, y) != b.pixel(x, y) ? 1 : 0;
    return n;
}

// Pixels of the panel in the interface's red (reports and errors).
long redPanelPixels(const rt::Image& a)
{
    long n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = a.width() - kPanelWidth; x < a.width(); ++x) {
            const rt::Color c = a.pixel(x, y);
            n += c.r > 0.8f && c.g < 0.55f && c.b < 0.5f ? 1 : 0;
        }
    return n;
}

}  // namespace

TEST_CASE("preview window: a hanging tree is stopped and reported in time, the window answers keys and quits on Q",
          "[preview][window][xdotool]")
{
    const fs::path dir = outDir("window-hang");
    const fs::path tree = fixtureTree(dir, "infinite_loop");
    const double limit = 2;
    const std::string script = prelude(dir, quote(scene("one_sphere")) + " --tree " + quote(tree) + " --time-limit 2") + R"(
must "built; its render server restarts" err.txt 240
T0=$(now)
must "without finishing the frame" out.txt 30
echo "hang reported after $(awk "BEGIN{print $(now) - $T0}") s" >> result.txt
key 2
wait_for "the solution's image: a full frame" err.txt 30
shot preview-one_sphere-1
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    const std::string &result = d.result, &out = d.out;
    checkSays(out, {"ran for more than 2.0 s", "in intersectSphere", "scene one_sphere", "pixel ("});
    double after = 1e9;
    if (const std::size_t at = result.find("hang reported after "); at != std::string::npos)
        after = std::stod(result.substr(at + 20));
    CHECK(after <= limit + 3);  // the limit, plus the server's start and the scene's load
    // Still answering after the hang: key 2 showed the solution, S saved it.
    REQUIRE(fs::exists(dir / "preview-one_sphere-1.png"));
    const fs::path render = dir / "render.png";
    REQUIRE(run(std::string(RT_RENDER_SOLUTION) + " " + quote(scene("one_sphere")) + " -q -o " + quote(render)).status == 0);
    CHECK(rt::readImage((dir / "preview-one_sphere-1.png").string()).pixels() == rt::readImage(render.string()).pixels());
    checkQuitCleanly(result);
}

TEST_CASE("preview window: a crashing tree's report names the signal, the routine and the scene, as OSMesa draws it too",
          "[preview][window][xdotool]")
{
    const fs::path dir = outDir("window-crash");
    const fs::path tree = fixtureTree(dir, "crash_in_triangle");
    // One thread: with two, which one crashes first (row 0 or row 8) is a race, and the report says which.
    const std::string script = prelude(dir, quote(scene("one_triangle")) + " --threads 1 --tree " + quote(tree)) + R"(
must "built; its render server restarts" err.txt 240
must "crashed with" out.txt 30
shot preview-one_triangle-1
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    const std::string &result = d.result, &out = d.out;
    checkSays(out, {"SIGSEGV", "in intersectTriangle", "scene one_triangle"});
    CHECK(result.find("exit 0") != std::string::npos);
    REQUIRE(fs::exists(dir / "preview-one_triangle-1-window.png"));
    const rt::Image window = rt::readImage((dir / "preview-one_triangle-1-window.png").string());
    CHECK(redPanelPixels(window) > 200);  // the report, in the panel

    // The same through OSMesa: the crash report has no timing in it, so every pixel must agree.
    const fs::path headless = dir / "headless.png";
    const Run h = run(std::string(RT_PREVIEW) + " " + quote(scene("one_triangle")) + " --threads 1 --tree " + quote(tree) +
                      " --headless --screenshot-ui " + quote(headless));
    INFO(h.output);
    REQUIRE(fs::exists(headless));
    const Difference diff = compare(window, rt::readImage(headless.string()), window.width() - kPanelWidth);
    INFO(diff.pixels << " pixels differ between the window and OSMesa, " << diff.inImage << " of them in the image");
    CHECK(diff.pixels == 0);
}

TEST_CASE("preview window: R after a compile error shows the error, with file and line, in the window", "[preview][window][xdotool]")
{
    const fs::path dir = outDir("window-compile");
    const fs::path tree = dir / "tree";
    fs::create_directories(tree);
    for (const char* f : {"intersect.cpp", "trace.cpp"}) fs::copy_file(fs::path(RT_SOURCE_DIR) / "solution" / f, tree / f);
    forgetBuild(tree);
    const std::string script = prelude(dir, quote(scene("one_sphere")) + " --tree " + quote(tree)) + R"(
must "built; its render server restarts" err.txt 240
must "the tree's image: a full frame" err.txt 60
shot preview-one_sphere-1
printf '\nnamespace rt { this is not C++ }\n' >> )" + quote(tree / "intersect.cpp") + R"(
key r
must "does not compile" out.txt 240
sleep 0.5
shot preview-one_sphere-2
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    const std::string &result = d.result, &out = d.out;
    CHECK(out.find("intersect.cpp:") != std::string::npos);
    CHECK(result.find("exit 0") != std::string::npos);
    REQUIRE(fs::exists(dir / "preview-one_sphere-1-window.png"));
    REQUIRE(fs::exists(dir / "preview-one_sphere-2-window.png"));
    const rt::Image before = rt::readImage((dir / "preview-one_sphere-1-window.png").string());
    const rt::Image after = rt::readImage((dir / "preview-one_sphere-2-window.png").string());
    CHECK(panelDifference(before, after) > 500);  // the error is in the panel now
    CHECK(redPanelPixels(after) > redPanelPixels(before) + 200);
    // The tree that was loaded stays: the image itself is the same.
    CHECK(rt::readImage((dir / "preview-one_sphere-1.png").string()).pixels() ==
          rt::readImage((dir / "preview-one_sphere-2.png").string()).pixels());
}

TEST_CASE("preview window: a click shows the inspector panel and a marker on the pixel", "[preview][window][xdotool]")
{
    const fs::path dir = outDir("window-click");
    const std::string script = prelude(dir, quote(scene("spheres_and_triangles")) + " --tree solution") + R"(
must "the tree's image: a full frame" err.txt 60
shot preview-spheres_and_triangles-1
xdotool mousemove --window "$WID" 256 300 click 1
wait_for "pixel (256, 300) of spheres_and_triangles" out.txt 30
sleep 0.3
xdotool mousemove --window "$WID" 600 630
shot preview-spheres_and_triangles-2
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    const std::string &result = d.result, &out = d.out;
    checkSays(out, {"pixel (256, 300) of spheres_and_triangles", "hit             triangle 1"});
    // The reference image's pixel beside the tree's and the solution's: its bytes, and how far the tree's are.
    const rt::Image reference = rt::readImage((fs::path(RT_SOURCE_DIR) / "reference_images" / "spheres_and_triangles.png").string());
    const rt::Color rc = reference.pixel(256, 300);
    const auto level = [](float v) { return int(std::lround(v * 255.0f)); };
    const std::string bytes = "= " + std::to_string(level(rc.r)) + " " + std::to_string(level(rc.g)) + " " + std::to_string(level(rc.b));
    checkSays(out, {"reference image", bytes.c_str(), "the tree's colour is 0 levels from the reference image's"});
    const std::size_t colourRow = out.find("  colour ");
    REQUIRE(colourRow != std::string::npos);
    const std::string row = out.substr(colourRow, out.find('\n', colourRow) - colourRow);
    INFO(row);
    CHECK(std::count(row.begin(), row.end(), '=') == 3);  // tree, solution, reference image
    CHECK(result.find("exit 0") != std::string::npos);
    REQUIRE(fs::exists(dir / "preview-spheres_and_triangles-2-window.png"));
    const rt::Image before = rt::readImage((dir / "preview-spheres_and_triangles-1-window.png").string());
    const rt::Image after = rt::readImage((dir / "preview-spheres_and_triangles-2-window.png").string());
    CHECK(panelDifference(before, after) > 1000);  // the inspector's table
    // The marker: cyan around the pixel, in the window only (the bare image is unmarked).
    long cyan = 0;
    for (int y = 300 - 13; y <= 300 + 13; ++y)
        for (int x = 256 - 13; x <= 256 + 13; ++x) {
            const rt::Color c = after.pixel(x, y);
            cyan += c.r < 0.3f && c.g > 0.75f && c.b > 0.75f ? 1 : 0;
        }
    CHECK(cyan > 20);
    CHECK(rt::readImage((dir / "preview-spheres_and_triangles-1.png").string()).pixels() ==
          rt::readImage((dir / "preview-spheres_and_triangles-2.png").string()).pixels());
}

TEST_CASE("preview --screenshot-ui: the window and OSMesa draw the same interface", "[preview][window][headless]")
{
    const fs::path dir = outDir("window-ui");
    const fs::path window = dir / "window.png", headless = dir / "headless.png";
    const std::string args = quote(scene("spheres_and_triangles")) + " --tree starter --view diff --screenshot-ui ";
    const Run w = run(withDisplay("timeout 120 " + std::string(RT_PREVIEW) + " " + args + quote(window)));
    INFO(w.output);
    REQUIRE(w.status == 0);
    const Run h = run(std::string("timeout 120 ") + RT_PREVIEW + " " + args + quote(headless) + " --headless");
    INFO(h.output);
    REQUIRE(h.status == 0);
    const rt::Image a = rt::readImage(window.string()), b = rt::readImage(headless.string());
    const Difference d = compare(a, b, a.width() - kPanelWidth);
    // Only the frame's time differs: two short lines of text in the panel.
    INFO(d.pixels << " of " << a.width() * a.height() << " pixels differ, " << d.inImage << " in the image");
    CHECK(d.inImage == 0);
    CHECK(d.pixels < 1500);
}

TEST_CASE("preview window: while a scene loads the window keeps drawing its progress and takes keys, then shows the first image",
          "[preview][window][xdotool][loading]")
{
    const fs::path dir = outDir("window-loading");
    // The load is held at its start until the script releases it: it is still loading, however
    // fast the machine, when the keys below arrive.
    const std::string script = prelude(dir, quote(scene("torus_knot_mesh")) + " --tree solution" + kGateArgs, kLoadGate) + R"(
must "loading" err.txt 30
shot preview-torus_knot_mesh-1
sleep 0.5  # the panel's load timer moves on
shot preview-torus_knot_mesh-2
grep -q "torus_knot_mesh loaded" err.txt && echo "loaded while held" >> result.txt
release
must "the tree's image: a full frame" err.txt 120
key s
wait_for "saved preview-torus_knot_mesh-3.png" err.txt 30
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    CHECK(d.result.find("loaded while held") == std::string::npos);
    CHECK(d.result.find("exit 0") != std::string::npos);
    // Two screenshots while loading: the window kept drawing (its timer moved), and no image yet.
    REQUIRE(fs::exists(dir / "preview-torus_knot_mesh-1-window.png"));
    REQUIRE(fs::exists(dir / "preview-torus_knot_mesh-2-window.png"));
    CHECK_FALSE(fs::exists(dir / "preview-torus_knot_mesh-1.png"));
    const rt::Image first = rt::readImage((dir / "preview-torus_knot_mesh-1-window.png").string());
    const rt::Image second = rt::readImage((dir / "preview-torus_knot_mesh-2-window.png").string());
    CHECK(compare(first, second, first.width() - kPanelWidth).pixels > 0);
    // Then the scene's first image, the bytes of ./rt render.
    REQUIRE(fs::exists(dir / "preview-torus_knot_mesh-3.png"));
    const fs::path render = dir / "render.png";
    REQUIRE(run(std::string(RT_RENDER_SOLUTION) + " " + quote(scene("torus_knot_mesh")) + " -q -o " + quote(render)).status == 0);
    CHECK(rt::readImage((dir / "preview-torus_knot_mesh-3.png").string()).pixels() == rt::readImage(render.string()).pixels());
}

TEST_CASE("preview window: Q quits at once while the scene is still loading, leaving no server behind", "[preview][window][xdotool][loading]")
{
    const fs::path dir = outDir("window-loading-quit");
    const std::string script = prelude(dir, quote(scene("torus_knot_mesh")) + " --tree solution" + kGateArgs, kLoadGate) + R"(
must "loading" err.txt 30
key 2
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    CHECK(d.err.find("loaded") == std::string::npos);  // held to the end
    checkQuitCleanly(d.result);
}

TEST_CASE("preview window: a scene that does not load shows its error, with file and line, and loads once the file is fixed",
          "[preview][window][xdotool][loading]")
{
    const fs::path dir = outDir("window-bad-scene");
    const fs::path scenes = dir / "scenes";
    fs::create_directories(scenes);
    const fs::path bad = scenes / "broken.json";
    writeFile(bad, "{\"image\": {\"width\": 512, \"height\": 512},\n \"spheres\": [{\"center\": [0, 0, 0], \"radius\": -1}]}\n");
    const std::string script = prelude(dir, quote(bad) + " --tree solution") + R"(
must "broken.json:2:" err.txt 30
shot preview-broken-1
cp )" + quote(scene("one_sphere")) + " " + quote(scenes / "fixed.tmp") + " && mv " + quote(scenes / "fixed.tmp") + " " + quote(bad) + R"(
must "broken loaded" err.txt 30
must "the tree's image: a full frame" err.txt 60
shot preview-broken-2
quit
)";
    const Driven d = drive(dir, script);
    INFO(d.log());
    CHECK(d.err.find("broken.json:2: spheres[0].radius") != std::string::npos);
    CHECK(d.result.find("exit 0") != std::string::npos);
    REQUIRE(fs::exists(dir / "preview-broken-1-window.png"));
    CHECK_FALSE(fs::exists(dir / "preview-broken-1.png"));  // no image to save
    const rt::Image broken = rt::readImage((dir / "preview-broken-1-window.png").string());
    CHECK(redPanelPixels(broken) > 200);  // the loader's message, in the panel
    // Fixed: the scene loads by itself, and its image is the bytes of ./rt render.
    REQUIRE(fs::exists(dir / "preview-broken-2.png"));
    const fs::path render = dir / "render.png";
    REQUIRE(run(std::string(RT_RENDER_SOLUTION) + " " + quote(scene("one_sphere")) + " -q -o " + quote(render)).status == 0);
    CHECK(rt::readImage((dir / "preview-broken-2.png").string()).pixels() == rt::readImage(render.string()).pixels());
    CHECK(redPanelPixels(rt::readImage((dir / "preview-broken-2-window.png").string())) < redPanelPixels(broken));
}
