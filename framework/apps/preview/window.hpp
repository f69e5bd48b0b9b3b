#pragma once
// The window: the preview on screen, a GLFW window. Its loop, as in GLFW's examples:
//   poll the events (the callbacks only note what was asked for, in input_)
//   -> step the controller (apply it, start the frame the state calls for, take the rows)
//   -> draw the image and the panel (the panel's buttons are the next step's input) -> swap.
#include <memory>
#include <string>

#include "canvas.hpp"
#include "controller.hpp"
#include "exit_status.hpp"
#include "gl_context.hpp"
#include "interface.hpp"
#include "overlay.hpp"

namespace rt::preview {

class Window {
public:
    // screenshot, screenshotUi: where to save the image and the whole window once the frame is
    // complete, then close (empty: none; both empty, the window stays until it is closed).
    // Throws DisplayError when the window cannot open.
    Window(Controller& preview, std::string screenshot, std::string screenshotUi);
    ~Window();
    Window(const Window&) = delete;
    Window& operator=(const Window&) = delete;

    // Runs until the window closes, or with a screenshot path, until the frame is complete
    // and saved.
    ExitStatus run();

private:
    static Window& self(GLFWwindow* w);
    static void windowSize(Controller& p, int& width, int& height);
    static int windowWidth(Controller& p);
    static int windowHeight(Controller& p);
    void fitToScene();  // the image 1:1 beside the panel, when a scene of another size has loaded
    ExitStatus screenshotAndExit(int fw, int fh);
    void screenshot(int fw, int fh);  // S
    void onKey(int key);
    bool toPixel(double x, double y, int& px, int& py) const;  // window coordinates to the image's pixels
    void onButton(int button, int action, int mods);
    void onCursor(double x, double y);
    void onScroll(double dy);

    Controller& preview_;
    std::string screenshot_, screenshotUi_;
    WindowContext context_;
    std::unique_ptr<Canvas> canvas_;
    std::unique_ptr<Overlay> overlay_;
    Actions input_;  // asked for since the last step
    bool sized_ = false, dragged_ = false;
    int dragButton_ = -1, shots_ = 0;
    double pressX_ = 0, pressY_ = 0, lastX_ = 0, lastY_ = 0;
};

}  // namespace rt::preview
