#pragma once
// The image and the interface over it, one ImGui frame, drawn into the current framebuffer: the
// same drawing in the window and in OSMesa (--headless).
#include <memory>

#include "canvas.hpp"
#include "controller.hpp"
#include "interface.hpp"

namespace rt::preview {

class ImGuiRenderer;
class Session;

class Overlay {
public:
    Overlay();  // makes ImGui's context, which the overlay owns
    ~Overlay();
    Overlay(const Overlay&) = delete;
    Overlay& operator=(const Overlay&) = delete;

    // The image and the interface over it. Without a window, the mouse is nowhere. Returns what
    // the panel's buttons asked for.
    Actions draw(Controller& preview, int fbWidth, int fbHeight, bool headless);

    const Canvas::Area& area() const { return area_; }
    double scale() const { return scale_; }
    // The image's size; before the first scene has loaded, the scenes' usual 512 x 512.
    static void imageSize(const Session& session, int& width, int& height);
    // Screenshots of the interface: the same panel whatever the mouse does.
    void fixMouse(bool fixed) { fixedMouse_ = fixed; }

private:
    std::unique_ptr<ImGuiRenderer> renderer_;
    Interface interface_;
    Canvas::Area area_;
    double scale_ = 1;
    bool fixedMouse_ = false;
};

}  // namespace rt::preview
