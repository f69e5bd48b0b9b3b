#pragma once
// Pieces of rt-preview shared between its main() and its benchmark.
#include <filesystem>
#include <string>
#include <vector>

namespace rt::preview {

class Canvas;
class Session;

// rt-preview --bench: full and moving frame times of each scene, through the headless path and
// the render servers, with the CPU time of the window's process and of the servers.
int runBench(Session& session, Canvas& canvas, const std::vector<std::filesystem::path>& scenes, int frames,
             const std::string& renderer);

}  // namespace rt::preview
