#pragma once
// Pieces of rt-preview shared between its main() and its benchmark.
#include <filesystem>
#include <string>
#include <vector>

namespace rt::preview {

class Canvas;
class Session;

// The coarse scale for the next frame while the camera moves: coarser when the last moving
// frame took too long, finer again when there is room, so that a moving frame stays well under
// 100 ms (the frame a mouse drag waits for).
int nextCoarseScale(int scale, double lastMovingFrameSeconds);

// rt-preview --bench: full and moving frame times of each scene, through the headless path.
int runBench(Session& session, Canvas& canvas, const std::vector<std::filesystem::path>& scenes, int frames,
             const std::string& renderer);

}  // namespace rt::preview
