#pragma once
// What the preview's tests share: running a command and reading what it printed, the kit's
// scenes, a fresh output folder per test case, files in and out, and a display for the window.
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include "catch_compat.hpp"

namespace rt::preview::test {

namespace fs = std::filesystem;

struct Run {
    int status = -1;
    std::string output;  // stdout and stderr together
};

inline Run run(const std::string& command)
{
    Run r;
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    REQUIRE(pipe);
    std::array<char, 4096> chunk;
    while (std::size_t n = std::fread(chunk.data(), 1, chunk.size(), pipe)) r.output.append(chunk.data(), n);
    const int status = ::pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

inline std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

inline fs::path scene(const std::string& name) { return fs::path(RT_SOURCE_DIR) / "scenes" / (name + ".json"); }

// A fresh folder per test case under the build's test output.
inline fs::path outDir(const std::string& name)
{
    const fs::path dir = fs::path(RT_TEST_OUT) / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

inline std::string readFile(const fs::path& p)
{
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

inline void writeFile(const fs::path& p, const std::string& text)
{
    std::ofstream out(p);
    out << text;
}

// A command that needs an X display: as it is where this process has one, else under a fresh
// Xvfb, as in CI.
inline std::string withDisplay(const std::string& command)
{
    const char* display = std::getenv("DISPLAY");
    if (display && *display) return command;
    return "xvfb-run -a -s '-screen 0 1280x1024x24' " + command;
}

// Checks that the text says each of the phrases, or none of them: one check each, naming it.
inline void checkSays(const std::string& text, std::initializer_list<const char*> phrases)
{
    for (const char* phrase : phrases) {
        INFO("expected to find: " << phrase);
        CHECK(text.find(phrase) != std::string::npos);
    }
}

inline void checkDoesNotSay(const std::string& text, std::initializer_list<const char*> phrases)
{
    for (const char* phrase : phrases) {
        INFO("expected not to find: " << phrase);
        CHECK(text.find(phrase) == std::string::npos);
    }
}

}  // namespace rt::preview::test
