#pragma once
// rt-preview's exit status (docs/preview.md, "Exit status"), and the early exit that carries it.
#include <string>

namespace rt::preview {

enum class ExitStatus : int {
    Done = 0,
    BadCommandLine = 1,        // an option or a combination of options that cannot be used
    BadScene = 2,              // a scene that does not exist or does not load
    ScreenshotNotWritten = 3,  // the screenshot's file could not be written
    TreeFailed = 4,            // the tree does not build, load or render (crash, hang)
    NoDisplay = 5,             // a window was asked for and there is no display
    TargetMissed = 6,          // --bench: a scene missed a frame-rate target
};

inline int code(ExitStatus status) { return static_cast<int>(status); }

// The worse of two outcomes, by number: one run of --grade over several scenes reports its worst.
inline ExitStatus worse(ExitStatus a, ExitStatus b) { return code(a) >= code(b) ? a : b; }

// Thrown by the steps of rt-preview's main() to end it: the status, and what to print first
// (empty: nothing, as after --help).
struct EarlyExit {
    ExitStatus status;
    std::string message;
};

}  // namespace rt::preview
