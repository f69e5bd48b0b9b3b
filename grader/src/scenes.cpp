#include "scenes.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <cstdlib>
#include <stdexcept>

#include <glm/glm.hpp>

#include "build.hpp"
#include "rt/scene.hpp"

namespace rt::grading {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<fs::path> sceneFiles(const fs::path& dir)
{
    std::vector<fs::path> files;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& entry : fs::directory_iterator(dir))
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    return files;
}

// Copies the meshes a scene names into dir/meshes and points the scene at the copies.
void relocateMeshes(json& scene, const fs::path& from, const fs::path& dir)
{
    if (!scene.contains("meshes")) return;
    fs::create_directories(dir / "meshes");
    for (json& mesh : scene["meshes"]) {
        if (!mesh.contains("file") || !mesh["file"].is_string()) continue;
        const fs::path source = from.parent_path() / mesh["file"].get<std::string>();
        const std::string copy = "meshes/" + source.filename().string();
        if (!fs::exists(dir / copy)) fs::copy_file(source, dir / copy, fs::copy_options::overwrite_existing);
        mesh["file"] = copy;
    }
}

using Vec = glm::dvec3;

Vec vec(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

// Rodrigues: p turned by angle about the unit axis k.
Vec rotate(Vec p, Vec k, double angle)
{
    const double c = std::cos(angle), s = std::sin(angle);
    return p * c + glm::cross(k, p) * s + k * glm::dot(k, p) * (1 - c);
}

Vec normalized(Vec v) { return v / glm::length(v); }

// A view no submission has seen: the eye turned about the target by 6 to 18 degrees (around the
// up hint, then a little up or down) and the light moved by up to a fifth of its distance.
json varied(json scene, std::mt19937_64& rng, int size)
{
    std::uniform_real_distribution<double> unit(0, 1);
    auto sign = [&] { return unit(rng) < 0.5 ? -1.0 : 1.0; };
    json& cam = scene["camera"];
    if (cam.contains("target") && cam.contains("eye")) {
        const Vec eye = vec(cam["eye"]), target = vec(cam["target"]);
        const Vec up = cam.contains("up") ? normalized(vec(cam["up"])) : Vec{0, 1, 0};
        Vec offset = eye - target;
        offset = rotate(offset, up, sign() * (6 + 12 * unit(rng)) * M_PI / 180);
        const Vec side = normalized(glm::cross(up, offset));
        offset = rotate(offset, side, sign() * (2 + 6 * unit(rng)) * M_PI / 180);
        const Vec moved = target + offset;
        cam["eye"] = {moved.x, moved.y, moved.z};
    }
    if (scene.contains("light") && scene["light"].contains("position")) {
        Vec light = vec(scene["light"]["position"]);
        const double reach = glm::length(light);
        for (int i = 0; i < 3; ++i) light[i] += 0.2 * reach * (2 * unit(rng) - 1) / std::sqrt(3.0);
        scene["light"]["position"] = {light.x, light.y, light.z};
    }
    scene["image"] = {{"width", size}, {"height", size}};
    scene["description"] = "A variation drawn for this grading run: " + scene.value("description", std::string());
    return scene;
}

SceneJob writeJob(const json& scene, const std::string& name, SceneKind kind, const fs::path& dir,
                  const std::string& fileName)
{
    const std::string path = (dir / fileName).string();
    const std::string text = scene.dump(2);
    writeFile(path, text);
    const Scene loaded = loadScene(path);  // the loader's own checks, with the file's name
    SceneJob job;
    job.name = name;
    job.kind = kind;
    job.path = path;
    job.description = scene.value("description", std::string());
    job.width = loaded.width;
    job.height = loaded.height;
    job.hasSpheres = !loaded.spheres.empty();
    job.hasTriangles = !loaded.triangles.empty() || !loaded.meshes.empty();
    job.contentHash = hashText(text);
    for (const Mesh& m : loaded.meshes) job.contentHash = hashText(job.contentHash + readFile(m.file));
    return job;
}

json readScene(const fs::path& file)
{
    try {
        return json::parse(readFile(file.string()));
    } catch (const json::parse_error& e) {
        throw std::runtime_error(file.string() + ": not valid JSON: " + e.what());
    }
}

}  // namespace

std::string toString(SceneKind kind)
{
    return kind == SceneKind::Hidden ? "hidden scene" : kind == SceneKind::Variation ? "variation" : "scene";
}

std::vector<SceneJob> prepareScenes(const std::string& repoRoot, const std::string& dir, std::uint64_t seed,
                                    int variationSize, const std::vector<std::string>& stabilityScenes)
{
    fs::create_directories(dir);
    std::vector<SceneJob> jobs;
    std::mt19937_64 rng(seed ^ 0x5ce7e5ull);
    auto isStability = [&](const std::string& name) {
        return std::find(stabilityScenes.begin(), stabilityScenes.end(), name) != stabilityScenes.end();
    };
    std::vector<SceneJob> variations;
    for (const fs::path& file : sceneFiles(fs::path(repoRoot) / "scenes")) {
        json scene = readScene(file);
        relocateMeshes(scene, file, dir);
        const std::string name = file.stem().string();
        SceneJob job = writeJob(scene, name, SceneKind::Public, dir, name + ".json");
        job.group = isStability(name) ? Group::Stability : Group::Scenes;
        const fs::path reference = fs::path(repoRoot) / "reference_images" / (name + ".png");
        if (fs::exists(reference)) job.reference = reference.string();
        jobs.push_back(job);
        // Every public scene has a variation of its own, the precision scenes too: the eye turned
        // about the target keeps its distance, so a far sphere stays as far and as small. A
        // precision scene's variation keeps its size: at half the size float's own rings cover
        // nearly all of small_sphere_far_away, and an empty image would be forgiven as rounding.
        const int size = job.group == Group::Stability ? std::max(job.width, job.height) : variationSize;
        SceneJob v = writeJob(varied(scene, rng, size), name, SceneKind::Variation, dir, "variation_" + name + ".json");
        v.group = job.group;
        variations.push_back(v);
    }
    for (const fs::path& file : sceneFiles(fs::path(repoRoot) / "grader" / "hidden" / "scenes")) {
        json scene = readScene(file);
        relocateMeshes(scene, file, dir);
        const std::string name = file.stem().string();
        SceneJob job = writeJob(scene, name, SceneKind::Hidden, dir, "hidden_" + name + ".json");
        job.group = isStability(name) ? Group::Stability : Group::Scenes;
        jobs.push_back(job);
    }
    jobs.insert(jobs.end(), variations.begin(), variations.end());
    return jobs;
}

std::vector<SceneJob> prepareSpeedVariations(const std::string& repoRoot, const std::string& dir, const std::string& name,
                                             std::uint64_t seed, int count, int size)
{
    const fs::path file = fs::path(repoRoot) / "grader" / "speed" / (name + ".json");
    if (!fs::exists(file))
        throw std::runtime_error(file.string() + ": the speed scene named by the rubric's speed.scene does not exist");
    const json base = readScene(file);
    std::mt19937_64 rng(seed ^ 0x5beedull);
    std::uniform_real_distribution<double> unit(0, 1);
    fs::create_directories(dir);
    std::vector<SceneJob> jobs;
    for (int k = 0; k < count; ++k) {
        json scene = base;
        relocateMeshes(scene, file, dir);
        for (const char* list : {"spheres", "triangles"}) {
            if (!scene.contains(list)) continue;
            json kept = json::array();
            for (const json& item : scene[list])
                if (unit(rng) < 0.75) kept.push_back(item);
            if (kept.empty() && !scene[list].empty()) kept.push_back(scene[list][0]);
            scene[list] = kept;
        }
        scene = varied(scene, rng, size);
        SceneJob job = writeJob(scene, name, SceneKind::Variation, dir, "speed_" + name + "_" + std::to_string(k) + ".json");
        job.group = Group::Speed;
        jobs.push_back(job);
    }
    return jobs;
}

}  // namespace rt::grading
