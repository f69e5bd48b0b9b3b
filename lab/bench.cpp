// rt-bench: speed versus accuracy of the intersection variants (./rt bench [--quick] [--out DIR]).
// This is its driver: the options, then the five experiments of lab/experiments/ in turn, each
// run and then reported (experiment.hpp declares them):
//
// 1. Random rays: wrong hit/miss decisions and the error in t against the long-double oracle,
//    and nanoseconds per test, for every variant in float and double.
// 2. The stability map: the largest magnitude of each sweep at which a variant still meets the
//    tolerance of stability.hpp, and the special inputs that must never hit.
// 3. Cracks and double hits at shared edges, by offset from the origin, and by triangle size.
// 4. The fixed scenes: mismatched pixels against the oracle's render, Mrays/s with the framework's
//    BVH and brute force, one thread and all, and Embree on the same rays, in the same run.
// 5. The framework's BVH against Embree by mesh size (the torus knot, and generated meshes of 1k
//    to 1M triangles): the build times and the speed ratios, on one thread and all.
// Tables go to stdout, progress to stderr, CSV files and PNG plots to the output folder. Each table
// is one Table (experiments/table.hpp): its rows are defined once, for the print and the CSV.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "experiments/experiment.hpp"

namespace fs = std::filesystem;
using namespace rt;
using namespace rt::lab;

namespace {

// The plots of whatever CSV files the run wrote (python3-matplotlib).
void drawPlots(const Options& opt)
{
    const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string cmd = python + " '" + std::string(RT_LAB_SOURCE_DIR) + "/plot.py' '" + opt.out + "'";
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "rt-bench: the plots were not drawn (needs python3-matplotlib: ./rt setup installs it)\n");
}

}  // namespace

int main(int argc, char** argv)
{
    Options opt;
    CLI::App app{"rt-bench: speed versus accuracy of the intersection variants"};
    app.add_flag("--quick", opt.quick, "small sizes, for CI (under a minute)");
    app.add_option("--out", opt.out, "output folder for the CSV files and plots (default: bench/ beside this program)");
    app.add_option("--scenes", opt.scenes, "folder of scene files")->check(CLI::ExistingDirectory);
    app.add_option("--meshes", opt.meshes, "folder for the generated meshes (default: meshes/ beside this program)");
    app.add_flag("--speed-only", opt.speedOnly, "only the BVH against Embree by mesh size (section 5)");
    app.add_option("--mesh-sizes", opt.meshSizes, "triangles of the generated meshes (default: 1000 10000 100000 1000000)")
        ->check(CLI::Range(18L, long(kMaxMeshTriangles)));
    app.add_option("--threads", opt.threads, "threads for 'all threads' (default: every hardware thread)")
        ->check(CLI::Range(0, 1024));
    CLI11_PARSE(app, argc, argv);

    if (opt.out.empty()) opt.out = (fs::absolute(fs::path(argv[0])).parent_path() / "bench").string();
    if (opt.meshes.empty()) opt.meshes = (fs::absolute(fs::path(argv[0])).parent_path() / "meshes").string();
    if (opt.scenes.empty()) opt.scenes = RT_LAB_SCENES_DIR;
    if (opt.quick) {
        opt.randomRays = 20000;
        opt.sweepRays = 200;
        opt.edgeRays = 2000;
        opt.timingSeconds = 0.012;
        opt.sceneSide = 96;
        opt.bruteForceBudget = 2'000'000;
    }
    try {
        fs::create_directories(opt.out);
        const auto t0 = Clock::now();
        std::vector<Scene> sceneList = loadScenes(opt);
        if (opt.speedOnly) {
            const std::string load = loadAverage();
            reportSizes(opt, meshSizes(opt, sceneList), load);
            drawPlots(opt);
            std::printf("\nrt-bench: wrote %s in %.1f s\n", fs::path(opt.out).lexically_normal().c_str(), secondsSince(t0));
            return 0;
        }
        const std::vector<SweepSpec> specs = sweepSpecs();
        const std::vector<AccuracyRow> acc = randomRays(opt);
        const std::vector<StabilityRow> stab = stabilityMap(opt, specs);
        const std::vector<SpecialRow> special = specialInputs();
        const std::vector<CrackRow> crackRows = cracks(opt);
        const std::vector<CrackSizeRow> crackSizeRows = crackSizes(opt.edgeRays);
        std::vector<SceneRow> sceneRows;
        std::vector<EmbreeRow> embreeRows;
        scenes(opt, sceneList, sceneRows, embreeRows);
        reportRandomRays(opt, acc);
        reportStability(opt, specs, stab, special);
        reportCracks(opt, crackRows);
        reportScenes(opt, sceneRows, embreeRows);
        reportSummary(opt, acc, specs, stab, special, crackRows);
        reportCrackSizes(opt, crackSizeRows);
        const std::string load = loadAverage();
        reportSizes(opt, meshSizes(opt, sceneList), load);
        drawPlots(opt);
        std::printf("\nrt-bench: wrote %s (CSV and PNG) in %.1f s\n", fs::path(opt.out).lexically_normal().c_str(), secondsSince(t0));
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
