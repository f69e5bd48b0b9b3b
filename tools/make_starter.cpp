// rt-make-starter: generates the starter tree from the annotated solution tree. The kit's one
// reader of the solution markers: the handout's packaging (grader/package/package.py) and its
// test (tests/grader/check_packages.py) ask it for the solution's lines instead of parsing.
//
//   rt-make-starter SOLUTION_DIR STARTER_DIR           write STARTER_DIR/<file> for every tree file
//   rt-make-starter SOLUTION_DIR STARTER_DIR --check   exit 1 (and say where) if STARTER_DIR differs
//   rt-make-starter --solution-lines SOLUTION_DIR      print the code lines of the solution regions,
//                                                      one a line (see kSecretLength)
//
// In a solution file:
//   // BEGIN SOLUTION ... // END SOLUTION   the lines between (and the markers) are left out
//   // STUB: text                           appears in the starter as `text`, at the marker's indent
// A region that is unclosed, nested, or holds a STUB line is an error naming the file and line.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "rt/files.hpp"

namespace fs = std::filesystem;

namespace {

const char* const kTreeFiles[] = {"intersect.cpp", "trace.cpp"};

// A line of a solution region, trimmed, counts as the solution's own code (what no handout file may
// hold) when it is at least this long and not a comment: shorter lines (`return false;`, a brace)
// are in any program.
const std::size_t kSecretLength = 24;

struct MarkerError {
    std::string message;
};

// A solution file split by its markers.
struct Parsed {
    std::string starter;                     // the starter's text
    std::vector<std::string> solutionLines;  // the region lines that are the solution's own code
};

std::string trimmedStart(const std::string& line) { return line.substr(std::min(line.size(), line.find_first_not_of(" \t"))); }

Parsed parse(const std::string& text, const std::string& name)
{
    Parsed parsed;
    std::istringstream in(text);
    std::ostringstream out;
    std::string line;
    int number = 0, openedAt = 0;
    while (std::getline(in, line)) {
        ++number;
        const std::string body = trimmedStart(line);
        const std::string indent = line.substr(0, line.size() - body.size());
        const auto where = [&] { return name + ":" + std::to_string(number) + ": "; };
        if (body.rfind("// BEGIN SOLUTION", 0) == 0) {
            if (openedAt) throw MarkerError{where() + "BEGIN SOLUTION inside the region opened at line " + std::to_string(openedAt)};
            openedAt = number;
            continue;
        }
        if (body.rfind("// END SOLUTION", 0) == 0) {
            if (!openedAt) throw MarkerError{where() + "END SOLUTION without a BEGIN SOLUTION"};
            openedAt = 0;
            continue;
        }
        if (body.rfind("// STUB:", 0) == 0) {
            if (openedAt) throw MarkerError{where() + "a STUB line inside the solution region opened at line " + std::to_string(openedAt)};
            std::string stub = body.substr(8);
            if (!stub.empty() && stub[0] == ' ') stub.erase(0, 1);
            out << indent << stub << '\n';
            continue;
        }
        if (!openedAt) {
            out << line << '\n';
        } else {
            const std::string code = body.substr(0, body.find_last_not_of(" \t\r") + 1);
            if (code.size() >= kSecretLength && code.rfind("//", 0) != 0) parsed.solutionLines.push_back(code);
        }
    }
    if (openedAt) throw MarkerError{name + ":" + std::to_string(openedAt) + ": BEGIN SOLUTION is never closed"};
    parsed.starter = out.str();
    return parsed;
}

int firstDifferentLine(const std::string& a, const std::string& b)
{
    std::istringstream ia(a), ib(b);
    std::string la, lb;
    for (int n = 1;; ++n) {
        const bool ga = bool(std::getline(ia, la)), gb = bool(std::getline(ib, lb));
        if (!ga && !gb) return 0;
        if (ga != gb || la != lb) return n;
    }
}

// Reads and parses SOLUTION_DIR/file; on a failure says why on stderr and returns false.
bool parseTreeFile(const fs::path& solution, const char* file, Parsed& parsed)
{
    try {
        parsed = parse(rt::readFile(solution / file), (solution / file).string());
    } catch (const std::runtime_error& e) {
        std::cerr << "error: " << e.what() << '\n';
        return false;
    } catch (const MarkerError& e) {
        std::cerr << "error: " << e.message << '\n';
        return false;
    }
    return true;
}

int printSolutionLines(const fs::path& solution)
{
    for (const char* file : kTreeFiles) {
        Parsed parsed;
        if (!parseTreeFile(solution, file, parsed)) return 2;
        for (const std::string& line : parsed.solutionLines) std::cout << line << '\n';
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    if (argc == 3 && std::string(argv[1]) == "--solution-lines") return printSolutionLines(argv[2]);
    if (argc < 3 || argc > 4 || (argc == 4 && std::string(argv[3]) != "--check")) {
        std::cerr << "usage: rt-make-starter SOLUTION_DIR STARTER_DIR [--check]\n"
                     "       rt-make-starter --solution-lines SOLUTION_DIR\n";
        return 2;
    }
    const fs::path solution = argv[1], starter = argv[2];
    const bool check = argc == 4;
    int stale = 0;
    for (const char* file : kTreeFiles) {
        Parsed parsed;
        if (!parseTreeFile(solution, file, parsed)) return 2;
        const std::string& generated = parsed.starter;
        const fs::path target = starter / file;
        std::error_code ec;
        const bool exists = fs::exists(target, ec);
        std::string current;
        try {
            if (exists) current = rt::readFile(target);
        } catch (const std::runtime_error& e) {
            std::cerr << "error: " << e.what() << '\n';
            return 2;
        }
        if (check) {
            if (!exists) {
                std::cerr << target.string() << ": missing; run ./rt starter\n";
                ++stale;
            } else if (current != generated) {
                std::cerr << target.string() << ":" << firstDifferentLine(current, generated)
                          << ": differs from what " << (solution / file).string() << " generates; run ./rt starter\n";
                ++stale;
            }
            continue;
        }
        if (exists && current == generated) continue;
        fs::create_directories(starter, ec);
        try {
            rt::writeFile(target, generated);
        } catch (const std::runtime_error& e) {
            std::cerr << "error: " << e.what() << '\n';
            return 2;
        }
        std::cout << "wrote " << target.string() << '\n';
    }
    if (check && stale == 0) std::cout << "starter/ is in sync with solution/\n";
    return stale == 0 ? 0 : 1;
}
