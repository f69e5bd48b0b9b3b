// 5. The framework's BVH against Embree by mesh size (the torus knot, and generated meshes of 1k
//    to 1M triangles): the build times and the speed ratios, on one thread and all.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <stdexcept>

#include "experiment.hpp"
#include "rt/bvh.hpp"
#include "rt/progress.hpp"
#include "table.hpp"
#include "trace_passes.hpp"

namespace rt::lab {

namespace fs = std::filesystem;

namespace {

// pairedSecondsPerUnit by the wall clock and by the CPU time of the process: on a machine shared
// with other work, CPU time leaves out the time the passes waited for a core.
struct PairedTimes {
    double wallA = 1e300, wallB = 1e300, cpuA = 1e300, cpuB = 1e300;
};
PairedTimes pairedTimes(const std::function<void()>& a, const std::function<void()>& b, double work, double seconds)
{
    a();
    b();
    PairedTimes best;
    const auto t0 = Clock::now();
    int rounds = 0;
    auto time = [&](const std::function<void()>& pass, double& wall, double& cpu) {
        const auto t = Clock::now();
        const double c = cpuSeconds();
        pass();
        cpu = std::min(cpu, (cpuSeconds() - c) / work);
        wall = std::min(wall, secondsSince(t) / work);
    };
    do {
        time(a, best.wallA, best.cpuA);
        time(b, best.wallB, best.cpuB);
        ++rounds;
    } while (rounds < 5 || secondsSince(t0) < seconds);
    return best;
}

// The generated knot of about n triangles (scenes/meshes/make_mesh.py), written into the mesh
// folder the first time, and a scene that frames it.
Scene generatedMesh(const Options& opt, long n)
{
    const fs::path dir = opt.meshes;
    fs::create_directories(dir);
    const fs::path obj = dir / ("knot_" + std::to_string(n) + ".obj");
    if (!fs::exists(obj)) {
        const fs::path tmp = obj.string() + ".tmp";
        const std::string python = fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
        const std::string cmd = python + " '" + std::string(RT_LAB_SCENES_DIR) + "/meshes/make_mesh.py' " +
                                std::to_string(n) + " > '" + tmp.string() + "'";
        if (std::system(cmd.c_str()) != 0) {
            fs::remove(tmp);
            throw std::runtime_error("could not generate " + obj.string() + ": " + cmd + " failed");
        }
        fs::rename(tmp, obj);
    }
    const int side = opt.sceneSide > 0 ? opt.sceneSide : 512;
    const std::string text =
        "{\"image\": {\"width\": " + std::to_string(side) + ", \"height\": " + std::to_string(side) +
        "}, \"camera\": {\"eye\": [0, 0.6, 4.5], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"half_angle\": 25},"
        " \"light\": {\"position\": [3, 4, 6]}, \"background\": [0.1, 0.1, 0.15],"
        " \"meshes\": [{\"file\": \"" + obj.filename().string() + "\", \"color\": [0.8, 0.7, 0.4]}]}";
    Scene scene = parseScene(text, (dir / ("knot_" + std::to_string(n) + ".json")).string());
    scene.name = "knot_" + std::to_string(n);
    return scene;
}

// Seconds of the fastest of three builds, by the wall clock and in CPU time of all threads.
std::pair<double, double> buildSeconds(const std::function<void()>& build)
{
    double best = 1e300, cpu = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
        const auto t0 = Clock::now();
        const double c = cpuSeconds();
        build();
        cpu = std::min(cpu, cpuSeconds() - c);
        best = std::min(best, secondsSince(t0));
    }
    return {best, cpu};
}

}  // namespace

std::vector<SizeRow> meshSizes(const Options& opt, const std::vector<Scene>& sceneList)
{
    const int threads = opt.threads > 0 ? opt.threads : hardwareThreads();
    std::vector<long> sizes{1000, 10000, 100000, 1000000};
    if (opt.quick) sizes = {1000, 10000};
    if (!opt.meshSizes.empty()) sizes = opt.meshSizes;
    std::vector<SizeRow> rows;
    Progress progress("BVH against Embree by mesh size", long(sizes.size()) + 1);
    auto measure = [&](const Scene& scene) {
        const FlatScene f = flatten(scene);
        const double build1 = buildSeconds([&] { Bvh b(f.triangles, 1); }).first;
        const auto [buildAll, buildAllCpu] = buildSeconds([&] { Bvh b(f.triangles, threads); });
        std::unique_ptr<EmbreeScene> embree;
        const double embreeBuild = buildSeconds([&] { embree.reset(); embree = std::make_unique<EmbreeScene>(f.triangles); }).first;
        const SceneT<float> s(f);
        auto sf = [](const RayT<float>& r, const SphereT<float>& sp) { return sphereStable(r, sp); };
        for (TriangleVariant v : {TriangleVariant::Moller, TriangleVariant::AreaSum}) {
            withTriangleFn<float>(v, [&](auto tf) {
                SizeRow row{scene.name, std::string("float ") + name(v), long(f.triangles.size()), long(f.rays.size())};
                row.build1 = build1;
                row.buildAll = buildAll;
                row.buildAllCpu = buildAllCpu;
                row.embreeBuild = embreeBuild;
                for (std::size_t i = 0; i < f.rays.size(); ++i) {
                    const SceneHit<float> hit = closestHit(f, s, i, true, sf, tf);
                    const std::optional<EmbreeHit> e = embree->closestHit(f.rays[i]);
                    if (bool(hit) != e.has_value()) ++row.disagree;
                    else if (hit && std::uint32_t(hit.object) != e->primitive && std::abs(hit.t - e->t) > 1e-4f * e->t)
                        ++row.disagree;
                }
                std::vector<int> sink(1);
                const double n = double(f.rays.size());
                const PairedTimes one = pairedTimes(tracePass(f, s, sf, tf, 1, sink), embreePass(f, *embree, 1, sink), n,
                                                    opt.timingSeconds * 4);
                const PairedTimes all = pairedTimes(tracePass(f, s, sf, tf, threads, sink),
                                                    embreePass(f, *embree, threads, sink), n, opt.timingSeconds * 4);
                row.bvh1 = 1e-6 / one.wallA;
                row.embree1 = 1e-6 / one.wallB;
                row.bvhAll = 1e-6 / all.wallA;
                row.embreeAll = 1e-6 / all.wallB;
                row.cpuRatio1 = one.cpuB / one.cpuA;
                row.cpuRatioAll = all.cpuB / all.cpuA;
                rows.push_back(row);
                return 0;
            });
        }
        progress.advance();
    };
    for (const Scene& scene : sceneList)
        if (scene.name == "torus_knot_mesh") measure(scene);
    for (long n : sizes) measure(generatedMesh(opt, n));
    progress.finish();
    return rows;
}

void reportSizes(const Options& opt, const std::vector<SizeRow>& rows, const std::string& loadBefore)
{
    const int threads = allThreads(opt);
    const std::string loadAfter = loadAverage();
    std::printf("\n== The framework's BVH (8 wide, %s) against Embree %s (rtcIntersect1), by mesh size: the same "
                "rays, timed in alternation ==\n", Bvh::walkName(), embreeVersion());
    std::printf("load average before %s, after %s; %d threads = all\n", loadBefore.c_str(), loadAfter.c_str(), threads);
    std::printf("Mrays/s = ratio to Embree by the wall clock, (ratio by CPU time); build: wall seconds, (CPU "
                "seconds of all threads)\n");
    Table table({{"mesh", "mesh", "%-16s"},
                 {"triangles", "triangles", "%9s"},
                 {"rays", "rays", "%7s"},
                 {"threads", "", ""},
                 {"bvh_build_s_1thread", "build 1t", "%8s"},
                 {"bvh_build_s_all_threads", "", ""},
                 {"bvh_build_cpu_s_all_threads", "", ""},
                 {"", "build all", "%17s"},
                 {"embree_build_s", "Embree", "%8s"},
                 {"renderer", "renderer (BVH)", "%-22s", 2},
                 {"bvh_mrays_1thread", "", ""},
                 {"embree_mrays_1thread", "", ""},
                 {"ratio_1thread", "", ""},
                 {"cpu_ratio_1thread", "", ""},
                 {"", "1 thread", "%24s"},
                 {"bvh_mrays_all_threads", "", ""},
                 {"embree_mrays_all_threads", "", ""},
                 {"ratio_all_threads", "", ""},
                 {"cpu_ratio_all_threads", "", ""},
                 {"", "all threads", "%24s"},
                 {"disagree", "disagree", "%8s"},
                 {"load_before", "", ""},
                 {"load_after", "", ""}});
    auto g4 = [](double v) { return written(format("%.4g", v)); };
    for (const SizeRow& r : rows) {
        const double ratio1 = r.bvh1 / r.embree1, ratioAll = r.bvhAll / r.embreeAll;
        char buildAll[64], one[64], all[64];
        std::snprintf(buildAll, sizeof buildAll, "%7.3fs (%5.2fs)", r.buildAll, r.buildAllCpu);
        std::snprintf(one, sizeof one, "%6.2f = %5.2fx (%5.2fx)", r.bvh1, ratio1, r.cpuRatio1);
        std::snprintf(all, sizeof all, "%6.2f = %5.2fx (%5.2fx)", r.bvhAll, ratioAll, r.cpuRatioAll);
        table.add({text(r.mesh, "%-16s"), count(r.triangles, "%9ld"), count(r.rays, "%7ld"), written(std::to_string(threads)),
                   number(r.build1, "%7.3fs", "%.4g"), g4(r.buildAll), g4(r.buildAllCpu), printed(buildAll),
                   number(r.embreeBuild, "%7.3fs", "%.4g"), text(r.renderer, "%-22s"), g4(r.bvh1), g4(r.embree1),
                   g4(ratio1), g4(r.cpuRatio1), printed(one), g4(r.bvhAll), g4(r.embreeAll), g4(ratioAll),
                   g4(r.cpuRatioAll), printed(all), count(r.disagree, "%8ld"), written(loadBefore), written(loadAfter)});
    }
    table.print();
    writeFile(fs::path(opt.out) / "bvh_sizes.csv", table.csv());
}

}  // namespace rt::lab
