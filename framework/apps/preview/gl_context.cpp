#include "gl_context.hpp"

#include <algorithm>
#include <cstdlib>

#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <GL/osmesa.h>

namespace rt::preview {

namespace {

std::string lastGlfwError;

void onGlfwError(int code, const char* description)
{
    lastGlfwError = std::string(description) + " (GLFW error " + std::to_string(code) + ")";
}

// glad wants a function of the name; OSMesa's returns a differently typed pointer.
GLADapiproc osmesaProc(const char* name) { return reinterpret_cast<GLADapiproc>(OSMesaGetProcAddress(name)); }

}  // namespace

std::string missingDisplay()
{
    const char* display = std::getenv("DISPLAY");
    if (display && *display) return {};
    return "no display: the DISPLAY environment variable is not set, so no window can open. "
           "Use --headless (with --screenshot FILE) to draw off-screen through OSMesa, or run under xvfb-run.";
}

WindowContext::WindowContext(int width, int height, const std::string& title)
{
    // GLFW here is an X11 build: without DISPLAY it can only fail, with an error that names
    // neither the way out nor this program. Say both first.
    if (const std::string why = missingDisplay(); !why.empty()) throw DisplayError(why);
    const char* display = std::getenv("DISPLAY");
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit())
        throw DisplayError("cannot open the display '" + std::string(display) + "': " + lastGlfwError +
                           ". Use --headless (with --screenshot FILE) to draw off-screen through OSMesa.");
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    // The image is shown 1:1 where the window can show it whole, smaller where it cannot.
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_FALSE);
    fit(width, height);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
        glfwTerminate();
        throw DisplayError("cannot open a GL 3.3 core window on display '" + std::string(display) + "': " +
                           lastGlfwError + ". Use --headless to draw off-screen through OSMesa.");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(0);  // frame pacing is the render's business, not the monitor's
    if (!gladLoadGL(glfwGetProcAddress)) {
        glfwDestroyWindow(window_);
        glfwTerminate();
        throw DisplayError("the window's GL context has no GL 3.3 core entry points");
    }
}

WindowContext::~WindowContext()
{
    glfwDestroyWindow(window_);
    glfwTerminate();
}

void WindowContext::fit(int& width, int& height)
{
    // A window larger than the screen would run off it: fit it to the monitor's work area.
    if (GLFWmonitor* monitor = glfwGetPrimaryMonitor()) {
        int x = 0, y = 0, w = 0, h = 0;
        glfwGetMonitorWorkarea(monitor, &x, &y, &w, &h);
        if (w > 0 && h > 0) {
            width = std::min(width, w);
            height = std::min(height, h - 32);  // the window manager's title bar
        }
    }
}

void WindowContext::resize(int width, int height)
{
    fit(width, height);
    int w = 0, h = 0;
    glfwGetWindowSize(window_, &w, &h);
    if (w != width || h != height) glfwSetWindowSize(window_, width, height);
}

HeadlessContext::HeadlessContext(int width, int height)
{
    const int attributes[] = {
        OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
        OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0,
    };
    context_ = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!context_) throw DisplayError("OSMesa cannot create a GL 3.3 core context");
    resize(width, height);
    if (!gladLoadGL(osmesaProc)) {
        OSMesaDestroyContext(context_);
        throw DisplayError("the OSMesa context has no GL 3.3 core entry points");
    }
}

HeadlessContext::~HeadlessContext() { OSMesaDestroyContext(context_); }

void HeadlessContext::resize(int width, int height)
{
    buffer_.assign(std::size_t(width) * std::size_t(height) * 4, 0);
    if (!OSMesaMakeCurrent(context_, buffer_.data(), GL_UNSIGNED_BYTE, width, height))
        throw DisplayError("OSMesa cannot draw into a " + std::to_string(width) + "x" + std::to_string(height) + " buffer");
}

std::string HeadlessContext::renderer() const
{
    const GLubyte* name = glGetString(GL_RENDERER);
    return name ? reinterpret_cast<const char*>(name) : "unknown";
}

}  // namespace rt::preview
