#pragma once
// Draws Dear ImGui's draw lists with GL 3.3 core through the preview's own glad loader, so that
// the interface is drawn the same way in a GLFW window and in an OSMesa buffer. (The OpenGL 3
// backend packaged with ImGui finds its GL functions through libGL's GLX, which cannot reach an
// OSMesa context.)
struct ImDrawData;

namespace rt::preview {

class ImGuiRenderer {
public:
    // Needs a current GL context and an ImGui context; builds the font texture.
    ImGuiRenderer();
    ~ImGuiRenderer();
    ImGuiRenderer(const ImGuiRenderer&) = delete;
    ImGuiRenderer& operator=(const ImGuiRenderer&) = delete;

    void draw(const ImDrawData* data, int framebufferWidth, int framebufferHeight);

private:
    unsigned program_ = 0, vertexArray_ = 0, vertices_ = 0, indices_ = 0, font_ = 0;
    int projection_ = -1;
};

}  // namespace rt::preview
