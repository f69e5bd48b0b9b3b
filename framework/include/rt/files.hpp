#pragma once
// Small file and text helpers for the kit's programs (the grader, the lab, the instructor's
// tools): a whole file in, a whole file out without a half-written state, printf into a string.
// Header only, so that a program that links nothing of the framework can use it.
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <unistd.h>

namespace rt {

// The whole file. Throws std::runtime_error naming the file (and why) when it cannot be read.
inline std::string readFile(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error(path.string() + ": cannot be read (" + std::strerror(errno) + ")");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw std::runtime_error(path.string() + ": reading failed");
    return text.str();
}

// Writes text to a file beside path (its name and ".tmp" and the process id) and renames it over
// path: a reader never sees half a file, and an interrupted write leaves the old one. Throws
// std::runtime_error naming the file when it cannot be written. Follows links and replaces what
// is there: not for folders a less trusted process can write into.
inline void writeFile(const std::filesystem::path& path, const std::string& text)
{
    const std::filesystem::path temp = path.string() + ".tmp" + std::to_string(::getpid());
    {
        std::ofstream out(temp, std::ios::binary | std::ios::trunc);
        if (!out) throw std::runtime_error(path.string() + ": cannot be written (" + std::strerror(errno) + ")");
        out << text;
        if (!out.flush()) throw std::runtime_error(path.string() + ": writing failed");
    }
    std::error_code ec;
    std::filesystem::rename(temp, path, ec);
    if (ec) {
        std::filesystem::remove(temp, ec);
        throw std::runtime_error(path.string() + ": cannot be written (" + ec.message() + ")");
    }
}

// printf into a std::string, of any length.
inline std::string format(const char* pattern, ...) __attribute__((format(printf, 1, 2)));
inline std::string format(const char* pattern, ...)
{
    va_list args;
    va_start(args, pattern);
    char buf[512];
    const int n = std::vsnprintf(buf, sizeof buf, pattern, args);
    va_end(args);
    if (n < 0) return {};
    if (std::size_t(n) < sizeof buf) return std::string(buf, std::size_t(n));
    std::string out(std::size_t(n) + 1, '\0');
    va_start(args, pattern);
    std::vsnprintf(out.data(), out.size(), pattern, args);
    va_end(args);
    out.resize(std::size_t(n));
    return out;
}

}  // namespace rt
