#pragma once
// The fixed scenes of the kit, for tests that go through all of them.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace rt::test {

inline std::string sourcePath(const std::string& relative) { return std::string(RT_SOURCE_DIR) + "/" + relative; }

inline std::vector<std::string> fixedScenes()
{
    std::vector<std::string> out;
    for (const auto& e : std::filesystem::directory_iterator(sourcePath("scenes")))
        if (e.path().extension() == ".json") out.push_back(e.path().string());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace rt::test
