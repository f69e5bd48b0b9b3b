#pragma once
// The preview without a window, on an OSMesa buffer: --screenshot and --screenshot-ui with
// --headless, --grade and --bench.
#include <filesystem>
#include <string>
#include <vector>

#include "controller.hpp"
#include "exit_status.hpp"

namespace rt::preview {

struct HeadlessRun {
    enum Kind { Screenshot, Grade, Bench } kind = Screenshot;
    std::string screenshot, screenshotUi;       // Screenshot: where to save the image, the whole window
    std::vector<std::filesystem::path> scenes;  // Grade and Bench: the scenes, in order
    int frames = 30;                            // Bench: full frames per scene
};

// The preview's scene must be open (Session::openNow).
ExitStatus runHeadless(Controller& preview, const HeadlessRun& run);

}  // namespace rt::preview
