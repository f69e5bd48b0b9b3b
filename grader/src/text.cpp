#include "text.hpp"

#include <cstdio>

namespace rt::grading {

std::string cleanText(const std::string& text, std::size_t max)
{
    std::string out;
    const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
    std::size_t i = 0;
    for (; i < text.size() && out.size() < max; ++i) {
        const unsigned char c = byte(i);
        if (c < 0x80) {
            if (c >= 0x20 && c != 0x7f) out += char(c);
            else if (c == '\n' || c == '\t') out += char(c);
            else if (c == '\r') continue;
            else out += "?";
            continue;
        }
        const int extra = (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
        bool ok = extra > 0 && i + std::size_t(extra) < text.size();
        for (int k = 1; ok && k <= extra; ++k) ok = (byte(i + std::size_t(k)) >> 6) == 2;
        // U+0080..U+009F are control characters too (C1: a terminal reads some as escapes).
        if (ok && extra == 1 && c == 0xc2 && byte(i + 1) < 0xa0) ok = false;
        if (ok) {
            out.append(text, i, std::size_t(extra) + 1);
            i += std::size_t(extra);
        } else {
            out += "?";
        }
    }
    if (i < text.size()) out += "\n[... cut short ...]";
    return out;
}

std::string quoteOutput(const std::string& text, std::size_t bytesPrinted, std::size_t maxShown)
{
    std::string shown = text.size() > maxShown ? text.substr(text.size() - maxShown) : text;
    shown = cleanText(shown, maxShown);
    std::string out = format("it printed %zu bytes", bytesPrinted);
    if (shown.empty()) return out;
    out += shown.size() < bytesPrinted ? "; the last of them:\n" : ":\n";
    std::size_t start = 0;
    while (start < shown.size()) {
        std::size_t end = shown.find('\n', start);
        if (end == std::string::npos) end = shown.size();
        out += "    | " + shown.substr(start, end - start) + "\n";
        start = end + 1;
    }
    return out;
}

}  // namespace rt::grading
