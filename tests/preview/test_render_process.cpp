// The render server seen from the window (RenderProcess): it renders what ./rt render renders,
// it never makes the window wait, and a server that crashes or stops answering is reported,
// with the signal and where it was, and replaced by a fresh one at the next frame.
#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "catch_compat.hpp"

#include "render_process.hpp"
#include "rt/image_io.hpp"
#include "rt/scene.hpp"
#include "scene_info.hpp"

namespace fs = std::filesystem;
using rt::preview::RenderProcess;

namespace {

struct Fixture {
    fs::path scene = fs::path(RT_SOURCE_DIR) / "scenes" / "spheres_and_triangles.json";
    RtSceneInfo info{};
    RenderProcess process{RT_PREVIEW_SERVER, "the solution"};
    Fixture()
    {
        rt::preview::describeLoadedScene(rt::loadScene(scene.string()), &info);
        process.setModule(RT_SOLUTION_MODULE);
        process.setScene(scene, "spheres_and_triangles");
        process.setTimeLimit(120);  // a busy machine is slow, not hung
    }
};

bool alive(pid_t pid) { return pid > 0 && ::kill(pid, 0) == 0; }

// Polls as the window does, until the state is no longer Rendering or the seconds are up.
void pollUntilSettled(RenderProcess& p, double seconds)
{
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (p.rendering() && std::chrono::steady_clock::now() < end) {
        p.poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
}

}  // namespace

TEST_CASE("RenderProcess: renders the bytes ./rt render writes, row by row into shared memory", "[preview][server]")
{
    Fixture f;
    f.process.startFrame(f.info.camera, f.info.width, f.info.height, 0);
    CHECK(f.process.rendering());
    f.process.waitFrame();
    REQUIRE(f.process.state() == RenderProcess::State::Done);
    rt::Image image(f.info.width, f.info.height);
    int rows = 0;
    for (const auto& [begin, end] : f.process.takeRows(image)) rows += end - begin;
    CHECK(rows == f.info.height);
    CHECK(f.process.takeRows(image).empty());  // each row once

    const fs::path dir = fs::path(RT_TEST_OUT) / "render-process";
    fs::create_directories(dir);
    const fs::path mine = dir / "server.png", theirs = dir / "render.png";
    rt::writeImage(mine.string(), image);
    REQUIRE(std::system((std::string(RT_RENDER_SOLUTION) + " '" + f.scene.string() + "' -q -o '" + theirs.string() + "'").c_str()) == 0);
    const rt::Image a = rt::readImage(mine.string()), b = rt::readImage(theirs.string());
    CHECK(a.pixels() == b.pixels());
}

TEST_CASE("RenderProcess: a new frame cancels the one in flight, and a probe answers after it", "[preview][server]")
{
    Fixture f;
    f.process.startFrame(f.info.camera, 2048, 2048, 0);
    f.process.startFrame(f.info.camera, 64, 64, 0);  // at once: the big frame is abandoned within a row
    f.process.waitFrame();
    REQUIRE(f.process.state() == RenderProcess::State::Done);
    CHECK(f.process.width() == 64);
    CHECK(f.process.renderSeconds() < 1.0);
    f.process.probe(f.info.camera, f.info.width, f.info.height, 256, 300);
    for (int k = 0; k < 6000 && f.process.probing(); ++k) {
        f.process.poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const auto answer = f.process.takeProbe();
    REQUIRE(answer);
    INFO(answer->error);
    CHECK(answer->ok);
    CHECK(answer->probe.hit == 1);
}

TEST_CASE("RenderProcess: a server killed by a signal is reported with the signal, routine, scene and row", "[preview][server]")
{
    Fixture f;
    f.process.startFrame(f.info.camera, 4096, 4096, 1);  // long enough to be caught rendering
    for (int k = 0; k < 6000 && f.process.rowsDone() < 2; ++k) {
        f.process.poll();
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    const pid_t pid = f.process.pid();
    REQUIRE(alive(pid));
    ::kill(pid, SIGSEGV);
    pollUntilSettled(f.process, 30);
    REQUIRE(f.process.state() == RenderProcess::State::Failed);
    INFO(f.process.failure());
    CHECK(f.process.failureKind() == "crashed");
    CHECK(f.process.seconds() < 60);
    CHECK(f.process.failure().find("SIGSEGV") != std::string::npos);
    CHECK(f.process.failure().find("scene spheres_and_triangles") != std::string::npos);
    // A signal sent from outside may land between two calls of the tree's code.
    CHECK((f.process.failure().find("in render") != std::string::npos ||
           f.process.failure().find("in intersect") != std::string::npos ||
           f.process.failure().find("in none of the tree's routines") != std::string::npos));
    CHECK(f.process.pid() == -1);

    // The next frame starts a fresh server.
    f.process.startFrame(f.info.camera, 64, 64, 0);
    f.process.waitFrame();
    CHECK(f.process.state() == RenderProcess::State::Done);
    CHECK(f.process.pid() != pid);
}

TEST_CASE("RenderProcess: a server that stops answering is stopped at the time limit and reported as a hang", "[preview][server]")
{
    Fixture f;
    f.process.setTimeLimit(0.5);
    f.process.startFrame(f.info.camera, 64, 64, 0);
    f.process.waitFrame();
    REQUIRE(f.process.state() == RenderProcess::State::Done);
    const pid_t pid = f.process.pid();
    ::kill(pid, SIGSTOP);  // as a tree in an endless loop: no reply, no progress
    const auto start = std::chrono::steady_clock::now();
    f.process.startFrame(f.info.camera, 512, 512, 0);
    // poll() never blocks: the window keeps drawing while the server does not answer.
    const auto pollStart = std::chrono::steady_clock::now();
    f.process.poll();
    CHECK(std::chrono::steady_clock::now() - pollStart < std::chrono::milliseconds(100));
    pollUntilSettled(f.process, 10);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    REQUIRE(f.process.state() == RenderProcess::State::Failed);
    INFO(f.process.failure());
    CHECK(f.process.failureKind() == "hung");
    CHECK(f.process.failure().find("0.5 s") != std::string::npos);
    CHECK(seconds >= 0.5);
    CHECK(seconds < 5);
    CHECK_FALSE(alive(pid));  // killed and reaped, not left behind
}

TEST_CASE("RenderProcess: stop() and the destructor leave no server behind", "[preview][server]")
{
    pid_t pid = -1;
    {
        Fixture f;
        f.process.startFrame(f.info.camera, 4096, 4096, 1);
        pid = f.process.pid();
        REQUIRE(alive(pid));
    }
    CHECK_FALSE(alive(pid));
}
