#include "headless.hpp"

#include <cstdio>
#include <iostream>

#include "canvas.hpp"
#include "gl_context.hpp"
#include "grade_rule.hpp"
#include "overlay.hpp"
#include "bench.hpp"
#include "scene_files.hpp"
#include "session.hpp"
#include "views.hpp"

namespace rt::preview {

namespace fs = std::filesystem;

namespace {

// --grade: each scene rendered at full size with its own camera, counted and graded as the heat
// map of the view counts it, one gradingRecord line each on stdout.
ExitStatus runGrades(Session& session, Canvas& canvas, View view, const std::vector<fs::path>& scenes)
{
    ExitStatus status = ExitStatus::Done;
    for (const fs::path& path : scenes) {
        const std::string name = path.stem().string();
        try {
            session.openNow(path);
        } catch (const std::exception& e) {
            std::cerr << "rt-preview: " << e.what() << '\n';
            std::printf("rt-preview grade: scene=%s error=the scene does not load\n", name.c_str());
            status = worse(status, ExitStatus::BadScene);
            continue;
        }
        if (const std::string why = session.select(view); !why.empty()) {
            std::cerr << "rt-preview: no " << viewName(view) << " view of " << name << ": " << why << '\n';
            std::printf("rt-preview grade: scene=%s error=no %s view\n", name.c_str(), viewName(view));
            status = worse(status, ExitStatus::TreeFailed);
            continue;
        }
        session.startFrame(canvas, 1);
        session.waitFrame(canvas);
        const Grading& g = session.grading();
        if (!session.frameDone() || !g.valid) {
            if (!session.frameDone()) std::cerr << "rt-preview: " << session.failure() << '\n';
            std::printf("rt-preview grade: scene=%s error=%s\n", name.c_str(),
                        session.frameDone() ? "no count (the images differ in size)" : "the render failed");
            status = worse(status, ExitStatus::TreeFailed);
            continue;
        }
        std::printf("%s\n", gradingRecord(name, g).c_str());
        std::fflush(stdout);
    }
    return status;
}

ExitStatus runScreenshots(Controller& preview, const HeadlessRun& run, int width, int height)
{
    Session& session = preview.session();
    preview.step({});  // the first frame
    session.waitFrame(preview.canvas());
    preview.step({});
    if (!run.screenshotUi.empty()) {
        Overlay overlay;
        // The same few frames as the window draws before its screenshot: ImGui lays out a
        // window in its first frames.
        for (int k = 0; k < 4; ++k) {
            preview.step({});
            overlay.draw(preview, width, height, true);
        }
        if (!saveImage(run.screenshotUi, Canvas::readBack(Canvas::Area{0, 0, width, height}, height)))
            return ExitStatus::ScreenshotNotWritten;
    }
    if (!run.screenshot.empty()) {
        if (!session.frameDone()) return ExitStatus::TreeFailed;
        if (!saveImage(run.screenshot, session.bareImage(preview.canvas()))) return ExitStatus::ScreenshotNotWritten;
    }
    return session.frameDone() ? ExitStatus::Done : ExitStatus::TreeFailed;
}

}  // namespace

ExitStatus runHeadless(Controller& preview, const HeadlessRun& run)
{
    Session& session = preview.session();
    int width = session.width(), height = session.height();
    if (!run.screenshotUi.empty()) Interface::windowSize(session.width(), session.height(), width, height);
    HeadlessContext context(width, height);
    Canvas canvas;
    preview.setCanvas(canvas);
    switch (run.kind) {
    case HeadlessRun::Bench: return runBench(session, canvas, run.scenes, run.frames, context.renderer());
    case HeadlessRun::Grade: return runGrades(session, canvas, session.view(), run.scenes);
    case HeadlessRun::Screenshot: break;
    }
    return runScreenshots(preview, run, width, height);
}

}  // namespace rt::preview
