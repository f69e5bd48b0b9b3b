#include "overlay.hpp"

#include <cfloat>

#include <glad/gl.h>
#include <imgui.h>

#include "imgui_gl.hpp"
#include "session.hpp"

namespace rt::preview {

Overlay::Overlay()
{
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // no imgui.ini in the student's folder
    ImGui::StyleColorsDark();
    renderer_ = std::make_unique<ImGuiRenderer>();
}

Overlay::~Overlay()
{
    renderer_.reset();
    ImGui::DestroyContext();
}

Actions Overlay::draw(Controller& preview, int fbWidth, int fbHeight, bool headless)
{
    Session& session = preview.session();
    int width = 0, height = 0;
    imageSize(session, width, height);
    area_ = Interface::imageArea(width, height, fbWidth, fbHeight, scale_);
    glViewport(0, 0, fbWidth, fbHeight);
    glClearColor(0.12f, 0.12f, 0.12f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (session.hasScene()) session.draw(preview.canvas(), area_, fbHeight);
    ImGuiIO& io = ImGui::GetIO();
    if (headless || fixedMouse_) {
        io.DisplaySize = ImVec2(float(fbWidth), float(fbHeight));
        io.DeltaTime = 1.0f / 60.0f;
        io.MousePos = ImVec2(-FLT_MAX, -FLT_MAX);
    }
    ImGui::NewFrame();
    const Actions actions = interface_.build(session, preview.build(), preview.scenes(), area_, scale_, fbWidth, fbHeight);
    ImGui::Render();
    renderer_->draw(ImGui::GetDrawData(), fbWidth, fbHeight);
    return actions;
}

void Overlay::imageSize(const Session& session, int& width, int& height)
{
    width = session.hasScene() ? session.width() : 512;
    height = session.hasScene() ? session.height() : 512;
}

}  // namespace rt::preview
