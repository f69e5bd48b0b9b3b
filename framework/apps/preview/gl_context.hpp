#pragma once
// The two places the preview draws: a GLFW window, or an OSMesa buffer with no window at all.
// Either way the result is a current GL 3.3 core context with every entry point loaded through
// the same glad loader, so the drawing code (canvas.hpp) cannot tell them apart.
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

struct GLFWwindow;
struct osmesa_context;

namespace rt::preview {

class DisplayError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The message for a missing display, or an empty string when DISPLAY is set.
std::string missingDisplay();

class WindowContext {
public:
    // Opens a resizable window of width x height pixels (fitted to the screen) and makes its
    // context current. Throws DisplayError
    // naming the display that is missing or refused, and pointing at --headless.
    WindowContext(int width, int height, const std::string& title);
    ~WindowContext();
    WindowContext(const WindowContext&) = delete;
    WindowContext& operator=(const WindowContext&) = delete;

    GLFWwindow* window() const { return window_; }
    // Resizes the window, fitted to the screen.
    void resize(int width, int height);
    // Shrinks width x height to what the screen can show.
    static void fit(int& width, int& height);

private:
    GLFWwindow* window_ = nullptr;
};

class HeadlessContext {
public:
    // An off-screen context drawing into a client buffer of width x height RGBA bytes.
    HeadlessContext(int width, int height);
    ~HeadlessContext();
    HeadlessContext(const HeadlessContext&) = delete;
    HeadlessContext& operator=(const HeadlessContext&) = delete;

    void resize(int width, int height);
    std::string renderer() const;

private:
    osmesa_context* context_ = nullptr;
    std::vector<unsigned char> buffer_;
};

}  // namespace rt::preview
