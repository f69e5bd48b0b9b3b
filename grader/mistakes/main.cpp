// rt-mistakes: lists the catalogue and writes its trees, so that an instructor can build, render
// and look at a mistake exactly as the grader sees it.
//   rt-mistakes list
//   rt-mistakes write ID|all OUTDIR       one tree per mistake: OUTDIR/<id>/{intersect,trace}.cpp
//   rt-mistakes tree PARTIAL OUTDIR       a complete tree from a partial one (calibration, fixtures)
// Options before the command: --mistakes DIR (default grader/mistakes), --solution DIR (default solution).
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "mistakes.hpp"

namespace {

int usage()
{
    std::fprintf(stderr,
                 "usage: rt-mistakes [--mistakes DIR] [--solution DIR] list\n"
                 "       rt-mistakes [--mistakes DIR] [--solution DIR] write ID|all OUTDIR\n"
                 "       rt-mistakes [--solution DIR] tree PARTIAL_TREE OUTDIR\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv)
{
    using namespace rt::grading;
    std::string mistakesDir = "grader/mistakes", solutionDir = "solution";
    std::vector<std::string> args;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--mistakes" || a == "--solution") && i + 1 < argc) {
            (a == "--mistakes" ? mistakesDir : solutionDir) = argv[++i];
        } else if (a == "-h" || a == "--help") {
            usage();
            return 0;
        } else {
            args.push_back(a);
        }
    }
    if (args.empty()) return usage();
    try {
        if (args[0] == "list" && args.size() == 1) {
            for (const Mistake& m : loadMistakes(mistakesDir)) {
                std::string groups;
                for (const auto& g : m.groups) groups += (groups.empty() ? "" : ",") + g;
                std::printf("%-22s %-9s %s\n", m.id.c_str(), groups.c_str(), m.title.c_str());
            }
            return 0;
        }
        if (args[0] == "write" && args.size() == 3) {
            bool found = false;
            for (const Mistake& m : loadMistakes(mistakesDir)) {
                if (args[1] != "all" && args[1] != m.id) continue;
                const std::string out = (std::filesystem::path(args[2]) / m.id).string();
                writeMistakeTree(m, mistakesDir, solutionDir, out);
                std::printf("%s\n", out.c_str());
                found = true;
            }
            if (!found) {
                std::fprintf(stderr, "rt-mistakes: no mistake '%s' in %s (see rt-mistakes list)\n", args[1].c_str(),
                             mistakesDir.c_str());
                return 1;
            }
            return 0;
        }
        if (args[0] == "tree" && args.size() == 3) {
            writePartialTree(args[1], solutionDir, args[2]);
            return 0;
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "rt-mistakes: %s\n", e.what());
        return 1;
    }
    return usage();
}
