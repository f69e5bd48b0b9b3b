#pragma once
// The preview's files: the scenes beside a scene, a file's time, the generated mesh of the
// benchmark, and the PNGs it saves.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "rt/image.hpp"

namespace rt::preview {

// The scene files (*.json) of the folder `scene` is in, sorted: N and P step through them.
std::vector<std::filesystem::path> scenesBeside(const std::filesystem::path& scene);

// The file's last write, or nothing when it cannot be read.
std::optional<std::filesystem::file_time_type> modified(const std::filesystem::path& path);

// The generated torus knot of about `triangles` triangles (scenes/meshes/make_mesh.py) and a
// scene that frames it, made in `dir` the first time (as the lab's benchmark makes them).
// Throws std::runtime_error when the generator fails.
std::filesystem::path generatedMeshScene(const std::filesystem::path& sourceDir, const std::filesystem::path& dir,
                                         long triangles);

// Writes the image as a PNG and says so; a failure is printed with its cause, and gives false.
bool saveImage(const std::string& path, const Image& image);

}  // namespace rt::preview
