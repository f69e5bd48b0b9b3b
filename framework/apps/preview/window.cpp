#include "window.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>

#include "scene_files.hpp"
#include "session.hpp"
#include "views.hpp"

namespace rt::preview {

// The views' keys are digits, and GLFW's codes of the digit keys are their characters.
static_assert(GLFW_KEY_0 == '0' && GLFW_KEY_9 == '9');

Window::Window(Controller& preview, std::string screenshot, std::string screenshotUi)
    : preview_(preview), screenshot_(std::move(screenshot)), screenshotUi_(std::move(screenshotUi)),
      context_(windowWidth(preview), windowHeight(preview), "rt-preview")
{
    GLFWwindow* w = context_.window();
    glfwSetWindowUserPointer(w, this);
    // Installed before ImGui's, which call these after their own.
    glfwSetKeyCallback(w, [](GLFWwindow* win, int key, int, int action, int) {
        if (action == GLFW_PRESS) self(win).onKey(key);
    });
    glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int mods) {
        self(win).onButton(button, action, mods);
    });
    glfwSetCursorPosCallback(w, [](GLFWwindow* win, double x, double y) { self(win).onCursor(x, y); });
    glfwSetScrollCallback(w, [](GLFWwindow* win, double, double dy) { self(win).onScroll(dy); });
    canvas_ = std::make_unique<Canvas>();
    overlay_ = std::make_unique<Overlay>();
    ImGui_ImplGlfw_InitForOpenGL(w, true);
    overlay_->fixMouse(!screenshotUi_.empty());
    preview_.setCanvas(*canvas_);
    sized_ = preview_.session().hasScene();
}

Window::~Window()
{
    ImGui_ImplGlfw_Shutdown();
    overlay_.reset();
    canvas_.reset();
}

ExitStatus Window::run()
{
    GLFWwindow* w = context_.window();
    const bool screenshotting = !screenshot_.empty() || !screenshotUi_.empty();
    if (!screenshotting) std::fputs("rt-preview: press H for the controls\n", stdout);
    int settledFrames = 0;
    while (!glfwWindowShouldClose(w)) {
        glfwWaitEventsTimeout(preview_.busy() ? 1.0 / 60 : 0.1);  // the servers need the cores more than the panel
        const Actions actions = std::exchange(input_, Actions{});
        preview_.step(actions);
        if (actions.quit) break;
        Session& session = preview_.session();
        if (screenshotting && !session.hasScene() && !session.loadPending()) return ExitStatus::BadScene;
        if (!sized_ && session.hasScene()) {
            sized_ = true;
            fitToScene();
        }
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(w, &fw, &fh);
        ImGui_ImplGlfw_NewFrame();
        input_.merge(overlay_->draw(preview_, fw, fh, false));
        if (actions.screenshot) screenshot(fw, fh);
        // A screenshot once the frame is complete, and the interface has had a few frames to settle.
        settledFrames = preview_.settled() ? settledFrames + 1 : 0;
        if (settledFrames >= 3 && screenshotting) return screenshotAndExit(fw, fh);
        glfwSwapBuffers(w);
    }
    return ExitStatus::Done;
}

Window& Window::self(GLFWwindow* w) { return *static_cast<Window*>(glfwGetWindowUserPointer(w)); }

void Window::windowSize(Controller& p, int& width, int& height)
{
    int w = 0, h = 0;
    Overlay::imageSize(p.session(), w, h);
    Interface::windowSize(w, h, width, height);
}

int Window::windowWidth(Controller& p)
{
    int w = 0, h = 0;
    windowSize(p, w, h);
    return w;
}

int Window::windowHeight(Controller& p)
{
    int w = 0, h = 0;
    windowSize(p, w, h);
    return h;
}

void Window::fitToScene()
{
    int w = 0, h = 0;
    windowSize(preview_, w, h);
    context_.resize(w, h);
}

ExitStatus Window::screenshotAndExit(int fw, int fh)
{
    Session& session = preview_.session();
    if (!screenshotUi_.empty()) {
        glReadBuffer(GL_BACK);
        if (!saveImage(screenshotUi_, Canvas::readBack(Canvas::Area{0, 0, fw, fh}, fh))) return ExitStatus::ScreenshotNotWritten;
    }
    if (!screenshot_.empty()) {
        if (!session.frameDone()) return ExitStatus::TreeFailed;
        if (!saveImage(screenshot_, session.bareImage(*canvas_))) return ExitStatus::ScreenshotNotWritten;
    }
    return session.frameDone() ? ExitStatus::Done : ExitStatus::TreeFailed;
}

// The image as graded, and the window as drawn into the back buffer just now (reading the front
// buffer gave black under Xvfb).
void Window::screenshot(int fw, int fh)
{
    Session& session = preview_.session();
    // Named after the scene on screen, or, before the first has loaded, the one loading.
    const std::string name = session.hasScene() ? session.sceneName() : session.shownPath().stem().string();
    const std::string base = "preview-" + name + "-" + std::to_string(++shots_);
    glReadBuffer(GL_BACK);
    const Image window = Canvas::readBack(Canvas::Area{0, 0, fw, fh}, fh);
    if (session.hasScene()) saveImage(base + ".png", session.bareImage(*canvas_));
    saveImage(base + "-window.png", window);
}

void Window::onKey(int key)
{
    if (ImGui::GetIO().WantTextInput) return;
    if (const std::optional<View> view = viewForKey(key)) {
        input_.view = view;
        return;
    }
    switch (key) {
    case GLFW_KEY_H: input_.help = true; break;
    case GLFW_KEY_N: input_.sceneStep += 1; break;
    case GLFW_KEY_P: input_.sceneStep -= 1; break;
    case GLFW_KEY_R: input_.rebuild = true; break;
    case GLFW_KEY_C: input_.resetCamera = true; break;
    case GLFW_KEY_S: input_.screenshot = true; break;
    case GLFW_KEY_Q: case GLFW_KEY_ESCAPE: input_.quit = true; break;
    default: break;
    }
}

bool Window::toPixel(double x, double y, int& px, int& py) const
{
    const Canvas::Area& a = overlay_->area();
    int ww = 0, wh = 0, fw = 0, fh = 0;
    glfwGetWindowSize(context_.window(), &ww, &wh);
    glfwGetFramebufferSize(context_.window(), &fw, &fh);
    const double sx = ww > 0 ? double(fw) / ww : 1, sy = wh > 0 ? double(fh) / wh : 1;
    const double fx = x * sx - a.x, fy = y * sy - a.y;
    if (fx < 0 || fy < 0 || fx >= a.width || fy >= a.height) return false;
    px = int(std::floor(fx / overlay_->scale()));
    py = int(std::floor(fy / overlay_->scale()));
    return true;
}

void Window::onButton(int button, int action, int mods)
{
    double x = 0, y = 0;
    glfwGetCursorPos(context_.window(), &x, &y);
    if (action == GLFW_PRESS) {
        int px = 0, py = 0;
        if (!toPixel(x, y, px, py)) return;  // on the panel: ImGui's
        dragButton_ = (button == GLFW_MOUSE_BUTTON_LEFT && (mods & GLFW_MOD_SHIFT)) ? GLFW_MOUSE_BUTTON_RIGHT : button;
        pressX_ = lastX_ = x;
        pressY_ = lastY_ = y;
        dragged_ = false;
        return;
    }
    int px = 0, py = 0;
    if (action == GLFW_RELEASE && button == GLFW_MOUSE_BUTTON_LEFT && !dragged_ && dragButton_ == GLFW_MOUSE_BUTTON_LEFT &&
        toPixel(x, y, px, py))
        input_.inspect = std::pair{px, py};
    dragButton_ = -1;
}

void Window::onCursor(double x, double y)
{
    if (dragButton_ < 0) return;
    if (!dragged_ && std::hypot(x - pressX_, y - pressY_) < 3) return;  // a click may wobble
    dragged_ = true;
    const double dx = x - lastX_, dy = y - lastY_;
    lastX_ = x;
    lastY_ = y;
    const int size = std::max(1, overlay_->area().height);
    input_.moves.push_back({dragButton_ == GLFW_MOUSE_BUTTON_LEFT ? Actions::Move::Orbit : Actions::Move::Pan, dx, dy, size});
}

void Window::onScroll(double dy)
{
    if (ImGui::GetIO().WantCaptureMouse) return;
    input_.moves.push_back({Actions::Move::Zoom, 0, dy, 0});
}

}  // namespace rt::preview
