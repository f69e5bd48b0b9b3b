#include "scene_files.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "rt/image_io.hpp"

namespace rt::preview {

namespace fs = std::filesystem;

std::vector<fs::path> scenesBeside(const fs::path& scene)
{
    std::vector<fs::path> all;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(scene.parent_path().empty() ? "." : scene.parent_path(), ec))
        if (entry.path().extension() == ".json") all.push_back(entry.path());
    std::sort(all.begin(), all.end());
    return all;
}

std::optional<fs::file_time_type> modified(const fs::path& path)
{
    std::error_code ec;
    const auto t = fs::last_write_time(path, ec);
    if (ec) return std::nullopt;
    return t;
}

fs::path generatedMeshScene(const fs::path& sourceDir, const fs::path& dir, long triangles)
{
    fs::create_directories(dir);
    const std::string name = "knot_" + std::to_string(triangles);
    const fs::path obj = dir / (name + ".obj"), scene = dir / (name + ".json");
    if (!fs::exists(obj)) {
        std::fprintf(stderr, "rt-preview: generating %s ...\n", obj.c_str());
        const fs::path tmp = obj.string() + ".tmp";
        const std::string command = "python3 '" + (sourceDir / "scenes" / "meshes" / "make_mesh.py").string() + "' " +
                                    std::to_string(triangles) + " > '" + tmp.string() + "'";
        if (std::system(command.c_str()) != 0) {
            fs::remove(tmp);
            throw std::runtime_error("could not generate " + obj.string() + ": " + command + " failed");
        }
        fs::rename(tmp, obj);
    }
    std::ofstream(scene) << "{\"description\": \"A generated torus knot (scenes/meshes/make_mesh.py " << triangles << ")\",\n"
                            " \"image\": {\"width\": 512, \"height\": 512},\n"
                            " \"camera\": {\"eye\": [0, 0.6, 4.5], \"target\": [0, 0, 0], \"up\": [0, 1, 0], \"half_angle\": 25},\n"
                            " \"light\": {\"position\": [3, 4, 6]}, \"background\": [0.1, 0.1, 0.15],\n"
                            " \"meshes\": [{\"file\": \"" << obj.filename().string() << "\", \"color\": [0.8, 0.7, 0.4]}]}\n";
    return scene;
}

bool saveImage(const std::string& path, const Image& image)
{
    try {
        writeImage(path, image);
        std::fprintf(stderr, "rt-preview: saved %s\n", path.c_str());
        return true;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-preview: %s\n", e.what());
        return false;
    }
}

}  // namespace rt::preview
