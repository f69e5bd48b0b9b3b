#pragma once
// The preview's interface, drawn with Dear ImGui over the image: the view's label and buttons,
// the scene list, the frame's progress and time, the heat map's legend and the grader's count,
// the pixel inspector, the tree's build and its compile errors, and the report of a crash or a
// hang. The same code draws into the window and into OSMesa (--headless).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "builder.hpp"
#include "canvas.hpp"
#include "session.hpp"

namespace rt::preview {

// What the person asked for since the window's last step, by key, mouse or the panel's
// buttons: gathered as it comes and applied in one place (the window's step).
struct Actions {
    std::optional<View> view;
    std::optional<std::filesystem::path> scene;
    int sceneStep = 0;  // N: +1, P: -1
    bool rebuild = false, resetCamera = false, screenshot = false, help = false, quit = false;
    std::optional<std::pair<int, int>> inspect;  // a click on this pixel of the image
    // Drags and scrolls, in order: orbit or pan by (dx, dy) mouse pixels of an image `size`
    // pixels high, or zoom by dy steps.
    struct Move {
        enum Kind { Orbit, Pan, Zoom } kind;
        double dx, dy;
        int size;
    };
    std::vector<Move> moves;
    // Adds what `later` asks for to this.
    void merge(const Actions& later);
};

class Interface {
public:
    static constexpr int kPanelWidth = 380;

    // Where the image goes in a framebuffer of this size, and at what scale (1 or smaller:
    // the image is shrunk only when the window is too small for it).
    static Canvas::Area imageArea(int imageWidth, int imageHeight, int framebufferWidth, int framebufferHeight, double& scale);
    // The window size for an image of this size: the image 1:1 beside the panel.
    static void windowSize(int imageWidth, int imageHeight, int& width, int& height);

    // Builds the interface for this frame (between ImGui::NewFrame and ImGui::Render): the
    // labels over the image, then the panel's parts from top to bottom.
    Actions build(const Session& session, const BuildState& build, const std::vector<std::filesystem::path>& scenes,
                  const Canvas::Area& area, double scale, int framebufferWidth, int framebufferHeight);

    // The text the panel shows for reports (crash, hang, compile error, inspector), printed
    // by the window when it changes, so that a terminal (or a test) can read it too.
    static std::string inspectionText(const Session& session);
};

}  // namespace rt::preview
