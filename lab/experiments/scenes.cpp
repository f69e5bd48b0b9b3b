// 4. The fixed scenes: mismatched pixels against the oracle's render, Mrays/s with the framework's
//    BVH and brute force, one thread and all, and Embree on the same rays, in the same run.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <stdexcept>

#include "experiment.hpp"
#include "rt/image_io.hpp"
#include "rt/progress.hpp"
#include "table.hpp"
#include "trace_passes.hpp"

namespace rt::lab {

namespace fs = std::filesystem;

namespace {

struct Renderer {
    std::string precision;
    SphereVariant sphere;
    TriangleVariant triangle;
    std::string label() const { return precision + " " + name(sphere) + " + " + name(triangle); }
};

std::vector<Renderer> renderers()
{
    std::vector<Renderer> out;
    for (const char* p : {"float", "double"}) {
        out.push_back({p, SphereVariant::Slides, TriangleVariant::AreaSum});
        out.push_back({p, SphereVariant::Stable, TriangleVariant::Edge});
        out.push_back({p, SphereVariant::Stable, TriangleVariant::Moller});
        out.push_back({p, SphereVariant::Stable, TriangleVariant::Watertight});
    }
    return out;
}

struct Frame {
    std::vector<int> objects;  // per pixel, -1 for background
    std::vector<float> t;
    std::vector<Color> colors;
};

template <class T, class SphereFn, class TriangleFn>
Frame renderFrame(const FlatScene& f, const SceneT<T>& s, SphereFn sf, TriangleFn tf, int threads)
{
    Frame frame;
    const std::size_t n = f.rays.size();
    frame.objects.resize(n);
    frame.t.resize(n);
    frame.colors.resize(n);
    forEachRay(n, threads, [&](std::size_t i) {
        const SceneHit<T> hit = closestHit(f, s, i, true, sf, tf);
        frame.objects[i] = hit.object;
        frame.t[i] = float(hit.t);
        frame.colors[i] = shade(f, s, i, hit);
    });
    return frame;
}

template <class T, class SphereFn, class TriangleFn>
double mraysPerSecond(const FlatScene& f, const SceneT<T>& s, SphereFn sf, TriangleFn tf, bool useBvh, int threads,
                      const Options& opt)
{
    std::size_t stride = 1;
    if (!useBvh) {
        const long perRay = long(s.triangles.size() + s.spheres.size());
        while (long(f.rays.size() / stride) * perRay > opt.bruteForceBudget && stride < f.rays.size()) stride *= 2;
    }
    const std::size_t count = (f.rays.size() + stride - 1) / stride;
    std::vector<int> sink(std::size_t(std::max(1, threads)) * 64);
    const double s1 = bestSecondsPerUnit(
        [&] {
            forEachRay(count, threads, [&](std::size_t i) {
                const SceneHit<T> hit = closestHit(f, s, i * stride, useBvh, sf, tf);
                if (hit.object == -2) sink[0]++;  // never true: keeps the query from being dropped
            });
        },
        double(count), opt.timingSeconds);
    return 1e-6 / s1;
}

// The render as a PNG, for looking at what the mismatched pixels are.
void writeFrame(const FlatScene& f, const Frame& frame, const fs::path& path)
{
    Image image(f.scene->width, f.scene->height);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) image.setPixel(x, y, frame.colors[std::size_t(y) * image.width() + x]);
    fs::create_directories(path.parent_path());
    writeImage(path.string(), image);
}

std::string slug(const Renderer& r) { return r.precision + "-" + name(r.sphere) + "+" + name(r.triangle); }

template <class T>
SceneRow runRenderer(const std::string& sceneName, const FlatScene& f, const Renderer& r, const Frame& oracle,
                     const std::optional<std::vector<std::optional<EmbreeHit>>>& embreeHits,
                     const EmbreeScene* embree, const Options& opt, int threads)
{
    const SceneT<T> s(f);
    return withSphereFn<T>(r.sphere, [&](auto sf) {
        return withTriangleFn<T>(r.triangle, [&](auto tf) {
            SceneRow row{sceneName, r.label()};
            const Frame frame = renderFrame(f, s, sf, tf, threads);
            row.pixels = long(frame.colors.size());
            for (std::size_t i = 0; i < frame.colors.size(); ++i) {
                const Color d = glm::abs(frame.colors[i] - oracle.colors[i]);
                if (std::max({d.x, d.y, d.z}) > 2.0f / 255.0f) ++row.mismatched;
                if (frame.objects[i] != oracle.objects[i]) ++row.differentObject;
            }
            if (row.mismatched > 0) writeFrame(f, frame, fs::path(opt.out) / "renders" / (sceneName + "." + slug(r) + ".png"));
            if (embreeHits) {
                // Agreement on hits: the same hit/miss and the same triangle, or a t within 1e-4
                // (a ray through a shared edge may fairly take either triangle).
                row.embreeDisagree = 0;
                const int first = f.spheres();
                for (std::size_t i = 0; i < frame.objects.size(); ++i) {
                    const auto& e = (*embreeHits)[i];
                    const bool hit = frame.objects[i] >= 0;
                    if (hit != e.has_value()) { ++row.embreeDisagree; continue; }
                    if (!hit) continue;
                    const bool same = std::uint32_t(frame.objects[i] - first) == e->primitive
                                      || std::abs(frame.t[i] - e->t) <= 1e-4f * e->t;
                    if (!same) ++row.embreeDisagree;
                }
            }
            if (embree) {
                std::vector<int> sink(1);
                const double n = double(f.rays.size());
                auto [b1, e1] = pairedSecondsPerUnit(tracePass(f, s, sf, tf, 1, sink), embreePass(f, *embree, 1, sink), n,
                                                     opt.timingSeconds * 2);
                auto [bAll, eAll] = pairedSecondsPerUnit(tracePass(f, s, sf, tf, threads, sink),
                                                         embreePass(f, *embree, threads, sink), n, opt.timingSeconds * 2);
                row.pairedBvh1 = 1e-6 / b1;
                row.pairedEmbree1 = 1e-6 / e1;
                row.pairedBvhAll = 1e-6 / bAll;
                row.pairedEmbreeAll = 1e-6 / eAll;
            }
            row.bvh1 = mraysPerSecond(f, s, sf, tf, true, 1, opt);
            row.bvhAll = mraysPerSecond(f, s, sf, tf, true, threads, opt);
            row.brute1 = mraysPerSecond(f, s, sf, tf, false, 1, opt);
            row.bruteAll = mraysPerSecond(f, s, sf, tf, false, threads, opt);
            return row;
        });
    });
}

}  // namespace

std::vector<Scene> loadScenes(const Options& opt)
{
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(opt.scenes))
        if (e.path().extension() == ".json") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw std::runtime_error(opt.scenes + ": no scene files (*.json) in this folder");
    std::vector<Scene> out;
    for (const fs::path& file : files) {
        out.push_back(loadScene(file.string()));
        if (opt.sceneSide > 0) out.back().width = out.back().height = opt.sceneSide;
    }
    return out;
}

void scenes(const Options& opt, std::vector<Scene>& sceneList, std::vector<SceneRow>& rows,
            std::vector<EmbreeRow>& embreeRows)
{
    const int threads = opt.threads > 0 ? opt.threads : hardwareThreads();
    const std::vector<Renderer> all = renderers();

    Progress progress("scenes", long(sceneList.size() * (all.size() + 1)));
    for (Scene& scene : sceneList) {
        const FlatScene f = flatten(scene);

        // The oracle: the stable quadratic and the watertight test in long double.
        const SceneT<long double> sLD(f);
        const Frame oracle = renderFrame(
            f, sLD, [](const RayT<LD>& r, const SphereT<LD>& s) { return sphereStable(r, s); },
            [](const RayT<LD>& r, const TriangleT<LD>& t) { return triangleWatertight(r, t); }, threads);
        writeFrame(f, oracle, fs::path(opt.out) / "renders" / (scene.name + ".oracle.png"));
        progress.advance();

        // Embree, where the scene is triangles only (Embree would need user geometry for spheres).
        std::optional<std::vector<std::optional<EmbreeHit>>> embreeHits;
        std::unique_ptr<EmbreeScene> embreeScene;
        if (scene.spheres.empty() && !f.triangles.empty()) {
            embreeScene = std::make_unique<EmbreeScene>(f.triangles);
            const EmbreeScene& embree = *embreeScene;
            std::vector<std::optional<EmbreeHit>> hits(f.rays.size());
            forEachRay(f.rays.size(), threads, [&](std::size_t i) { hits[i] = embree.closestHit(f.rays[i]); });
            EmbreeRow er{scene.name, long(f.triangles.size())};
            for (std::size_t i = 0; i < hits.size(); ++i) {
                const bool hit = oracle.objects[i] >= 0;
                if (hit != hits[i].has_value()) ++er.oracleDisagree;
                else if (hit && std::uint32_t(oracle.objects[i]) != hits[i]->primitive
                         && std::abs(oracle.t[i] - hits[i]->t) > 1e-4f * hits[i]->t)
                    ++er.oracleDisagree;
            }
            std::vector<int> sink(1);
            auto timing = [&](int th) {
                return 1e-6 / bestSecondsPerUnit(
                                  [&] {
                                      forEachRay(f.rays.size(), th, [&](std::size_t i) {
                                          if (embree.closestHit(f.rays[i]).has_value() && i == std::size_t(-1)) sink[0]++;
                                      });
                                  },
                                  double(f.rays.size()), opt.timingSeconds);
            };
            er.mrays1 = timing(1);
            er.mraysAll = timing(threads);
            embreeRows.push_back(er);
            embreeHits = std::move(hits);
        }

        for (const Renderer& r : all) {
            if (r.precision == "float") rows.push_back(runRenderer<float>(scene.name, f, r, oracle, embreeHits, embreeScene.get(), opt, threads));
            else rows.push_back(runRenderer<double>(scene.name, f, r, oracle, embreeHits, embreeScene.get(), opt, threads));
            progress.advance();
        }
    }
    progress.finish();
}

void reportScenes(const Options& opt, const std::vector<SceneRow>& rows, const std::vector<EmbreeRow>& embreeRows)
{
    const int threads = allThreads(opt);
    std::printf("\n== Scenes: pixels off by > 2/255 from the oracle's render, and Mrays/s of the closest-hit query "
                "(%d threads = all) ==\n", threads);
    Table table({{"scene", "scene", "%-24s"},
                 {"renderer", "renderer", "%-52s"},
                 {"pixels", "", ""},
                 {"mismatched_pixels", "mismatch", "%9s"},
                 {"different_object", "diff.obj", "%8s"},
                 {"mrays_bvh_1thread", "bvh 1t", "%8s"},
                 {"mrays_bvh_all_threads", "bvh all", "%8s"},
                 {"mrays_brute_1thread", "brute 1t", "%8s"},
                 {"mrays_brute_all_threads", "brute all", "%8s"},
                 {"embree_disagree", "", ""}});
    for (const SceneRow& r : rows)
        table.add({text(r.scene, "%-24s"), text(r.renderer, "%-52s"), written(std::to_string(r.pixels)),
                   count(r.mismatched, "%9ld"), count(r.differentObject, "%8ld"), number(r.bvh1, "%8.2f", "%.4g"),
                   number(r.bvhAll, "%8.2f", "%.4g"), number(r.brute1, "%8.3f", "%.4g"),
                   number(r.bruteAll, "%8.3f", "%.4g"), written(std::to_string(r.embreeDisagree))});
    table.print();
    writeFile(fs::path(opt.out) / "scenes.csv", table.csv());

    // Written a row per scene and renderer; printed a block per scene.
    Table csv({{"scene"}, {"triangles"}, {"embree_mrays_1thread"}, {"embree_mrays_all_threads"}, {"oracle_disagree"},
               {"renderer"}, {"bvh_mrays_1thread"}, {"bvh_mrays_all_threads"}, {"ratio_bvh_1thread"},
               {"ratio_bvh_all_threads"}, {"renderer_disagree"}});
    std::printf("\n== Embree %s (rtcIntersect1) against the framework's BVH with each variant: the same rays and "
                "threads, timed in alternation ==\n", embreeVersion());
    for (const EmbreeRow& e : embreeRows) {
        std::printf("%s: %ld triangles, Embree %.2f Mrays/s on 1 thread, %.2f on %d (timed alone); the oracle "
                    "disagrees with Embree on %ld pixels\n",
                    e.scene.c_str(), e.triangles, e.mrays1, e.mraysAll, threads, e.oracleDisagree);
        Table block({{"", "renderer (BVH)", "   %-52s", 0}, {"", "1 thread: Mrays/s", "%17s"},
                     {"", "all: Mrays/s", "%17s"}, {"", "disagree", "%9s"}});
        for (const SceneRow& r : rows) {
            if (r.scene != e.scene) continue;
            const double ratio1 = r.pairedBvh1 / r.pairedEmbree1, ratioAll = r.pairedBvhAll / r.pairedEmbreeAll;
            char one[64], all[64];
            std::snprintf(one, sizeof one, "%6.2f = %5.2fx", r.pairedBvh1, ratio1);
            std::snprintf(all, sizeof all, "%6.2f = %5.2fx", r.pairedBvhAll, ratioAll);
            block.add({printed(text(r.renderer, "   %-52s").text), printed(one), printed(all),
                       printed(text(std::to_string(r.embreeDisagree), "%9s").text)});
            csv.add({written(e.scene), written(std::to_string(e.triangles)), written(format("%.4g", r.pairedEmbree1)),
                     written(format("%.4g", r.pairedEmbreeAll)), written(std::to_string(e.oracleDisagree)),
                     written(r.renderer), written(format("%.4g", r.pairedBvh1)), written(format("%.4g", r.pairedBvhAll)),
                     written(format("%.4g", ratio1)), written(format("%.4g", ratioAll)), written(std::to_string(r.embreeDisagree))});
        }
        block.print();
    }
    writeFile(fs::path(opt.out) / "embree.csv", csv.csv());
}

}  // namespace rt::lab
