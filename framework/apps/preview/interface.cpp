#include "interface.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <imgui.h>

#include "rt/files.hpp"  // format
#include "rt/hit.hpp"
#include "views.hpp"

namespace rt::preview {

namespace fs = std::filesystem;

namespace {

const ImVec4 kRed(1.0f, 0.45f, 0.4f, 1.0f), kGreen(0.5f, 0.9f, 0.5f, 1.0f), kGrey(0.65f, 0.65f, 0.65f, 1.0f);

ImU32 colourOf(Color c) { return ImGui::ColorConvertFloat4ToU32(ImVec4(c.r, c.g, c.b, 1.0f)); }

std::string vec(const double v[3])
{
    char s[96];
    std::snprintf(s, sizeof s, "(%.6g, %.6g, %.6g)", v[0], v[1], v[2]);
    return s;
}

std::string hitText(const RtPixelProbe& p)
{
    if (!p.hit) return "nothing (background)";
    char s[96];
    if (p.kind == 2)
        std::snprintf(s, sizeof s, "mesh %d, triangle %d", p.index, p.triangle);
    else
        std::snprintf(s, sizeof s, "%s %d", kindName(ObjectId::Kind(std::clamp(p.kind, 0, 2))), p.index);
    return s;
}

std::string tText(const RtPixelProbe& p)
{
    if (!p.hit) return "-";
    char s[48];
    std::snprintf(s, sizeof s, "%.9g", p.t);
    return s;
}

std::string colorText(const RtPixelProbe& p)
{
    char s[96];
    auto level = [](float v) { return int(std::lround(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255.0f)); };
    std::snprintf(s, sizeof s, "(%.4f, %.4f, %.4f) = %d %d %d", p.color[0], p.color[1], p.color[2], level(p.color[0]),
                  level(p.color[1]), level(p.color[2]));
    return s;
}

void swatch(Color c, const char* text)
{
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const float h = ImGui::GetTextLineHeight();
    draw->AddRectFilled(p, ImVec2(p.x + 2 * h, p.y + h), colourOf(c));
    draw->AddRect(p, ImVec2(p.x + 2 * h, p.y + h), IM_COL32(128, 128, 128, 255));
    ImGui::Dummy(ImVec2(2 * h, h));
    ImGui::SameLine();
    ImGui::TextUnformatted(text);
}

void hatchSwatch(const char* text)
{
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const ImVec2 p = ImGui::GetCursorScreenPos();
    const float h = ImGui::GetTextLineHeight();
    draw->AddRectFilled(p, ImVec2(p.x + 2 * h, p.y + h), IM_COL32(50, 50, 50, 255));
    draw->PushClipRect(p, ImVec2(p.x + 2 * h, p.y + h), true);
    for (float x = -h; x < 2 * h; x += 6) draw->AddLine(ImVec2(p.x + x, p.y + h), ImVec2(p.x + x + h, p.y), IM_COL32(74, 74, 74, 255), 3);
    draw->PopClipRect();
    ImGui::Dummy(ImVec2(2 * h, h));
    ImGui::SameLine();
    ImGui::TextUnformatted(text);
}

}  // namespace

void Actions::merge(const Actions& later)
{
    if (later.view) view = later.view;
    if (later.scene) scene = later.scene;
    sceneStep += later.sceneStep;
    rebuild = rebuild || later.rebuild;
    resetCamera = resetCamera || later.resetCamera;
    screenshot = screenshot || later.screenshot;
    help = help || later.help;
    quit = quit || later.quit;
    if (later.inspect) inspect = later.inspect;
    moves.insert(moves.end(), later.moves.begin(), later.moves.end());
}

Canvas::Area Interface::imageArea(int imageWidth, int imageHeight, int framebufferWidth, int framebufferHeight, double& scale)
{
    const int freeW = std::max(1, framebufferWidth - kPanelWidth), freeH = std::max(1, framebufferHeight);
    scale = std::min({1.0, double(freeW) / imageWidth, double(freeH) / imageHeight});
    Canvas::Area a;
    a.width = std::max(1, int(std::floor(imageWidth * scale)));
    a.height = std::max(1, int(std::floor(imageHeight * scale)));
    return a;
}

void Interface::windowSize(int imageWidth, int imageHeight, int& width, int& height)
{
    width = imageWidth + kPanelWidth;
    height = std::max(imageHeight, 640);
}

std::string Interface::inspectionText(const Session& session)
{
    const Inspection& in = session.inspection();
    if (!in.active) return {};
    std::string text;
    char head[128];
    std::snprintf(head, sizeof head, "pixel (%d, %d) of %s:\n", in.x, in.y, session.sceneName().c_str());
    text += head;
    auto row = [&](const char* label, auto f, bool colour = false) {
        char s[64];
        std::snprintf(s, sizeof s, "  %-15s", label);
        text += s;
        for (const auto& c : in.columns) {
            char cell[96];
            const bool shown = c.ok && (!c.imageOnly || colour);
            std::snprintf(cell, sizeof cell, " %-44s", shown ? f(c.probe).c_str() : c.imageOnly ? "-" : "");
            text += cell;
        }
        text += "\n";
    };
    text += "  " + std::string(15, ' ');
    for (const auto& c : in.columns) {
        char cell[96];
        std::snprintf(cell, sizeof cell, " %-44s", c.name.c_str());
        text += cell;
    }
    text += "\n";
    row("ray origin", [](const RtPixelProbe& p) { return vec(p.origin); });
    row("ray direction", [](const RtPixelProbe& p) { return vec(p.direction); });
    row("hit", hitText);
    row("t", tText);
    row("colour", colorText, true);
    for (const auto& c : in.columns)
        if (!c.pending && !c.ok) text += "  " + c.name + ": " + c.error + "\n";
    if (!in.verdict.empty()) text += "  -> " + in.verdict + "\n";
    return text;
}

namespace {

// On the image: the view's label, what a load is doing, and the inspected pixel's marker.
void drawOverImage(const Session& session, const std::string& shown, bool loading, const Canvas::Area& area, double scale)
{
    ImDrawList* over = ImGui::GetForegroundDrawList();
    char label[256];
    std::snprintf(label, sizeof label, " %s | %s ", viewTitle(session.view()), session.hasScene() ? session.sceneName().c_str() : shown.c_str());
    const ImVec2 size = ImGui::CalcTextSize(label);
    over->AddRectFilled(ImVec2(float(area.x) + 4, float(area.y) + 4), ImVec2(float(area.x) + 8 + size.x, float(area.y) + 8 + size.y),
                        IM_COL32(0, 0, 0, 190), 3);
    over->AddText(ImVec2(float(area.x) + 6, float(area.y) + 6), IM_COL32(255, 255, 255, 255), label);
    // While a scene loads, or when the first one failed to, say so over the image itself.
    if (loading || !session.hasScene()) {
        char text[320];
        if (loading)
            std::snprintf(text, sizeof text, "loading %s... %.1f s", shown.c_str(), session.loadProgress().seconds);
        else
            std::snprintf(text, sizeof text, "%s does not load (see the panel)", shown.c_str());
        const ImVec2 t = ImGui::CalcTextSize(text);
        const float x = float(area.x) + std::max(8.0f, (float(area.width) - t.x) / 2), y = float(area.y) + float(area.height) / 2 - t.y;
        over->AddRectFilled(ImVec2(x - 6, y - 4), ImVec2(x + t.x + 6, y + t.y + 4), IM_COL32(0, 0, 0, 190), 3);
        over->AddText(ImVec2(x, y), loading ? IM_COL32(255, 255, 255, 255) : IM_COL32(255, 115, 100, 255), text);
    }
    const Inspection& in = session.inspection();
    if (in.active) {
        const float cx = float(area.x) + (float(in.x) + 0.5f) * float(scale), cy = float(area.y) + (float(in.y) + 0.5f) * float(scale);
        for (const auto& [colour, width] : {std::pair{IM_COL32(0, 0, 0, 255), 4.0f}, std::pair{IM_COL32(0, 255, 255, 255), 2.0f}}) {
            over->AddCircle(ImVec2(cx, cy), 7, colour, 16, width);
            over->AddLine(ImVec2(cx - 12, cy), ImVec2(cx - 4, cy), colour, width);
            over->AddLine(ImVec2(cx + 4, cy), ImVec2(cx + 12, cy), colour, width);
            over->AddLine(ImVec2(cx, cy - 12), ImVec2(cx, cy - 4), colour, width);
            over->AddLine(ImVec2(cx, cy + 4), ImVec2(cx, cy + 12), colour, width);
        }
    }
}

// The scene, the tree, and the image's scale.
void headerPanel(const Session& session, const std::string& shown, double scale)
{
    if (session.hasScene())
        ImGui::Text("scene %s  (%dx%d)", session.sceneName().c_str(), session.width(), session.height());
    else
        ImGui::Text("scene %s", shown.c_str());
    ImGui::TextWrapped("tree %s", session.treeLabel().c_str());
    if (scale < 1.0) ImGui::TextColored(kGrey, "shown at %.0f%% (the window is smaller than the image)", scale * 100);
}

// A button for each view (disabled where the view cannot be had), the heat maps on a row of
// their own.
void viewsPanel(const Session& session, Actions& actions)
{
    ImGui::Separator();
    const View view = session.view();
    for (std::size_t i = 0; i < kViews.size(); ++i) {
        const ViewInfo& v = kViews[i];
        const std::string why = session.unavailable(v.id);
        if (i > 0 && !(v.heatMap() && !kViews[i - 1].heatMap())) ImGui::SameLine();
        if (!why.empty()) ImGui::BeginDisabled();
        const bool selected = v.id == view;
        if (selected) ImGui::PushStyleColor(ImGuiCol_Button, ImGui::GetStyleColorVec4(ImGuiCol_ButtonActive));
        if (ImGui::Button((std::string(1, v.key) + " " + v.button).c_str())) actions.view = v.id;
        if (selected) ImGui::PopStyleColor();
        if (!why.empty()) ImGui::EndDisabled();
    }
    ImGui::Text("view: %s", viewTitle(view));
    if (viewInfo(view).uses(Source::Solution)) ImGui::TextColored(kGrey, "against the %s", session.solutionName().c_str());
}

// The scene's load: the window's own copy (the meshes and their BVHs), then each render
// server's, or why the scene does not load. The image on screen stays until the new scene's
// first frame replaces it.
void loadPanel(const Session& session, bool loading)
{
    if (loading) {
        ImGui::Separator();
        const LoadProgress p = session.loadProgress();
        char text[320];
        std::snprintf(text, sizeof text, "loading %s: %.1f s", p.scene.c_str(), p.seconds);
        ImGui::ProgressBar(float(p.fraction()), ImVec2(-1, 0), text);
        for (const LoadProgress::Step& step : p.steps)
            ImGui::TextColored(step.done ? kGreen : kGrey, "%s %s", step.done ? "done:  " : "...    ", step.what.c_str());
    }
    if (!session.loadError().empty()) {
        ImGui::Separator();
        ImGui::PushStyleColor(ImGuiCol_Text, kRed);
        ImGui::TextWrapped("the scene does not load:");
        ImGui::TextWrapped("%s", session.loadError().c_str());
        ImGui::PopStyleColor();
        ImGui::PushStyleColor(ImGuiCol_Text, kGrey);
        ImGui::TextWrapped(session.hasScene() ? "The scene that loaded last stays. Fix the file and save it: it loads again by itself."
                                              : "Fix the file and save it: it loads again by itself.");
        ImGui::PopStyleColor();
    }
}

// The frame: its progress, then its time and rate.
void framePanel(const Session& session, bool loading)
{
    ImGui::Separator();
    if (loading) {
        ImGui::TextColored(kGrey, "the scene's first frame comes once it is loaded");
    } else if (!session.hasScene()) {
        ImGui::TextColored(kGrey, "no frame");
    } else if (session.rendering()) {
        char progress[64];
        std::snprintf(progress, sizeof progress, "rendering %.0f%%", session.progress() * 100);
        ImGui::ProgressBar(float(session.progress()), ImVec2(-1, 0), progress);
        ImGui::Text("this frame so far: %.0f ms%s", session.frameSeconds() * 1e3, session.scale() > 1 ? " (moving)" : "");
    } else if (session.frameDone()) {
        ImGui::ProgressBar(1.0f, ImVec2(-1, 0), "done");
        ImGui::Text("%s: render %.1f ms, %.1f Mrays/s", session.scale() > 1 ? "moving frame" : "frame", session.renderSeconds() * 1e3,
                    session.frameMrays());
        ImGui::TextColored(kGrey, "on screen %.1f ms after it was asked for%s", session.frameSeconds() * 1e3,
                           session.scale() > 1 ? (" (1/" + std::to_string(session.scale()) + " size)").c_str() : "");
    } else if (session.frameFailed()) {
        ImGui::TextColored(kRed, "the frame did not finish");
    } else {
        ImGui::TextColored(kGrey, "no frame");
    }
}

// A crash, a hang, an error of the tree's code.
void failurePanel(const Session& session)
{
    if (!session.frameFailed()) return;
    ImGui::Separator();
    ImGui::PushStyleColor(ImGuiCol_Text, kRed);
    ImGui::TextWrapped("%s", session.failure().c_str());
    ImGui::PopStyleColor();
    ImGui::PushStyleColor(ImGuiCol_Text, kGrey);
    ImGui::TextWrapped("Fix the tree and press R. Another view, scene or camera tries again.");
    ImGui::PopStyleColor();
}

// The tree's build: its progress, or the button that starts one; its compile errors.
void buildPanel(const BuildState& build, Actions& actions)
{
    ImGui::Separator();
    if (build.building) {
        const float f = build.progress.total > 0 ? float(build.progress.done) / float(build.progress.total) : 0.0f;
        char text[64];
        if (build.progress.total > 0)
            std::snprintf(text, sizeof text, "building the tree: %d/%d", build.progress.done, build.progress.total);
        else
            std::snprintf(text, sizeof text, "configuring the tree's build");
        ImGui::ProgressBar(f, ImVec2(-1, 0), text);
        ImGui::PushStyleColor(ImGuiCol_Text, kGrey);
        ImGui::TextWrapped("%s", build.progress.line.c_str());
        ImGui::PopStyleColor();
    } else if (ImGui::Button("R rebuild the tree")) {
        actions.rebuild = true;
    }
    if (!build.error.empty()) {
        ImGui::PushStyleColor(ImGuiCol_Text, kRed);
        ImGui::TextWrapped("the tree does not compile (the image is of the last tree that did):");
        for (const std::string& e : build.errors) ImGui::TextWrapped("%s", e.c_str());
        if (build.errors.empty()) ImGui::TextWrapped("%s", build.error.c_str());
        ImGui::PopStyleColor();
    }
}

// The grader's count and the grade of a heat map's image.
void gradingLines(const Session& session)
{
    const Grading& g = session.grading();
    const GradeRule& rule = session.gradeRule();
    if (g.valid) {
        const long objects = std::max<long>(g.foreground, g.total / 100);
        ImGui::TextWrapped("as the grader counts (threshold %g, 3x3 rule), against %s:", rule.pixelThreshold(), g.truth.c_str());
        if (g.graded && g.full())
            ImGui::TextColored(kGreen, "within tolerance: full marks");
        ImGui::Text("%ld pixels differ: %.3f%% of %ld object pixels", g.differing, g.share * 100, objects);
        if (g.precision)
            ImGui::TextWrapped("precision scene, against the solution in double: outline %.3f%% (float's own %.3f%%)",
                               g.outline * 100, g.floatOutline * 100);
        if (g.graded)
            ImGui::TextColored(g.full() ? kGreen : kRed, "grade of this image: %.2f of %g points%s", g.score, g.points,
                               g.bonus > 0 ? format(" (bonus %.2f)", g.bonus).c_str() : "");
        if (!g.note.empty()) {
            ImGui::PushStyleColor(ImGuiCol_Text, kGrey);
            ImGui::TextWrapped("%s", g.note.c_str());
            ImGui::PopStyleColor();
        }
        if (!rule.kit()) {
            ImGui::PushStyleColor(ImGuiCol_Text, kGrey);
            ImGui::TextWrapped("the threshold and the points: %s", fs::path(rule.source()).filename().string().c_str());
            ImGui::PopStyleColor();
        }
    } else if (!rule.available()) {
        ImGui::TextColored(kGrey, "no count: %s", rule.why().c_str());
    } else {
        ImGui::TextColored(kGrey, "the grader's count: when the full frame is done");
    }
}

// A heat map's legend, and the grader's count.
void heatMapPanel(const Session& session)
{
    if (!viewInfo(session.view()).heatMap()) return;
    ImGui::Separator();
    ImGui::Text("heat map: the largest channel difference, 8-bit");
    swatch(Canvas::heatColor(0), "the same bytes");
    swatch(Canvas::heatColor(1), "1 level (1/255)");
    swatch(Canvas::heatColor(Canvas::kThresholdLevels), "5 levels: within the grader's 0.02");
    swatch(Canvas::heatColor(6), "6 levels: over the threshold");
    swatch(Canvas::heatColor(40), "40 levels");
    swatch(Canvas::heatColor(255), "255 levels");
    hatchSwatch("not rendered yet");
    gradingLines(session);
}

// The inspected pixel: a column for the tree, the solution and the reference image.
void inspectorPanel(const Session& session)
{
    const Inspection& in = session.inspection();
    if (!in.active) return;
    ImGui::Separator();
    ImGui::Text("pixel (%d, %d)", in.x, in.y);
    if (ImGui::BeginTable("inspector", 1 + int(in.columns.size()), ImGuiTableFlags_Borders | ImGuiTableFlags_SizingStretchProp)) {
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        for (const auto& c : in.columns) {
            ImGui::TableNextColumn();
            ImGui::TextWrapped("%s", c.name.c_str());
        }
        auto row = [&](const char* name, auto f, bool colour = false) {
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(name);
            for (const auto& c : in.columns) {
                ImGui::TableNextColumn();
                if (c.pending)
                    ImGui::TextColored(kGrey, "asking...");
                else if (!c.ok)
                    ImGui::TextColored(kRed, "-");
                else if (c.imageOnly && !colour)
                    ImGui::TextColored(kGrey, "-");
                else
                    ImGui::TextWrapped("%s", f(c.probe).c_str());
            }
        };
        row("origin", [](const RtPixelProbe& p) { return vec(p.origin); });
        row("direction", [](const RtPixelProbe& p) { return vec(p.direction); });
        row("hit", hitText);
        row("t", tText);
        row("colour", colorText, true);
        ImGui::EndTable();
    }
    for (const auto& c : in.columns)
        if (!c.pending && !c.ok) ImGui::TextColored(kRed, "%s: %s", c.name.c_str(), c.error.c_str());
    if (!in.verdict.empty()) ImGui::TextWrapped("-> %s", in.verdict.c_str());
}

// The scene list, the camera and screenshot buttons, and the mouse's controls.
void scenesPanel(const Session& session, const std::vector<fs::path>& scenes, Actions& actions)
{
    ImGui::Separator();
    ImGui::Text("scenes (N / P)");
    if (ImGui::BeginListBox("##scenes", ImVec2(-1, 7 * ImGui::GetTextLineHeightWithSpacing()))) {
        for (const fs::path& s : scenes) {
            const bool selected = s == session.shownPath();
            if (ImGui::Selectable(s.stem().string().c_str(), selected)) actions.scene = s;
        }
        ImGui::EndListBox();
    }
    if (ImGui::Button("C scene camera")) actions.resetCamera = true;
    ImGui::SameLine();
    if (ImGui::Button("S screenshot")) actions.screenshot = true;
    ImGui::TextColored(kGrey, "drag: orbit  right drag: pan  scroll: zoom");
    ImGui::TextColored(kGrey, "click: inspect a pixel   H: help   Q: quit");
}

}  // namespace

Actions Interface::build(const Session& session, const BuildState& build, const std::vector<fs::path>& scenes,
                         const Canvas::Area& area, double scale, int framebufferWidth, int framebufferHeight)
{
    Actions actions;
    const std::string shown = session.shownPath().stem().string();
    const bool loading = session.loading();
    drawOverImage(session, shown, loading, area, scale);

    ImGui::SetNextWindowPos(ImVec2(float(framebufferWidth - kPanelWidth), 0));
    ImGui::SetNextWindowSize(ImVec2(float(kPanelWidth), float(framebufferHeight)));
    ImGui::Begin("rt-preview", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoTitleBar);
    headerPanel(session, shown, scale);
    viewsPanel(session, actions);
    loadPanel(session, loading);
    framePanel(session, loading);
    failurePanel(session);
    buildPanel(build, actions);
    heatMapPanel(session);
    inspectorPanel(session);
    scenesPanel(session, scenes, actions);
    ImGui::End();
    return actions;
}

}  // namespace rt::preview
