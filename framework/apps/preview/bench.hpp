#pragma once
// rt-preview --bench: full and moving frame times of each scene, through the headless path and
// the render servers, with the CPU time of the window's process and of the servers.
#include <filesystem>
#include <string>
#include <vector>

#include "exit_status.hpp"

namespace rt::preview {

class Canvas;
class Session;

// TargetMissed when a scene misses its frame-rate target.
ExitStatus runBench(Session& session, Canvas& canvas, const std::vector<std::filesystem::path>& scenes, int frames,
                    const std::string& renderer);

}  // namespace rt::preview
