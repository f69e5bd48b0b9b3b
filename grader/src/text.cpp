#include "text.hpp"

#include <cstdint>
#include <cstdio>

namespace rt::grading {

namespace {

// Characters that change how the text around them reads without being seen: Unicode's
// bidirectional controls (they reorder what the instructor reads), the invisible joiners and
// separators, the line and paragraph separators and the byte-order mark.
bool formatCharacter(std::uint32_t cp)
{
    return cp == 0x00ad || cp == 0x061c || cp == 0x180e || (cp >= 0x200b && cp <= 0x200f) ||
           (cp >= 0x2028 && cp <= 0x202e) || (cp >= 0x2060 && cp <= 0x206f) || cp == 0xfeff ||
           (cp >= 0xfff9 && cp <= 0xfffb) || (cp >= 0xe0000 && cp <= 0xe007f);
}

// The code point of the well-formed UTF-8 sequence at text[i] and its length, or a length of 0:
// no overlong forms, no surrogates, nothing above U+10FFFF (what JSON writers accept).
std::size_t decode(const std::string& text, std::size_t i, std::uint32_t& cp)
{
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char c = byte(i);
    std::size_t length;
    std::uint32_t min;
    if (c >= 0xc2 && c <= 0xdf) length = 2, cp = c & 0x1fu, min = 0x80;
    else if (c >= 0xe0 && c <= 0xef) length = 3, cp = c & 0x0fu, min = 0x800;
    else if (c >= 0xf0 && c <= 0xf4) length = 4, cp = c & 0x07u, min = 0x10000;
    else return 0;
    if (i + length > text.size()) return 0;
    for (std::size_t k = 1; k < length; ++k) {
        if ((byte(i + k) >> 6) != 2) return 0;
        cp = (cp << 6) | (byte(i + k) & 0x3fu);
    }
    if (cp < min || cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) return 0;
    return length;
}

}  // namespace

std::string cleanText(const std::string& text, std::size_t max)
{
    std::string out;
    std::size_t i = 0;
    while (i < text.size() && out.size() < max) {
        const unsigned char c = static_cast<unsigned char>(text[i]);
        if (c < 0x80) {
            if (c >= 0x20 && c != 0x7f) out += char(c);
            else if (c == '\n' || c == '\t') out += char(c);
            else if (c != '\r') out += "?";
            ++i;
            continue;
        }
        std::uint32_t cp = 0;
        const std::size_t length = decode(text, i, cp);
        if (length == 0) {
            out += "\xEF\xBF\xBD";  // U+FFFD for a byte that starts no well-formed sequence
            ++i;
            continue;
        }
        // U+0080..U+009F are control characters too (C1: a terminal reads some as escapes).
        if (cp < 0xa0) out += "?";
        else if (!formatCharacter(cp)) out.append(text, i, length);
        i += length;
    }
    if (i < text.size()) out += "\n[... cut short ...]";
    return out;
}

std::string cleanLine(const std::string& text, std::size_t max)
{
    std::string line = cleanText(text, max);
    for (char& c : line)
        if (c == '\n' || c == '\t') c = '?';
    return line;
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

std::string percent(double fraction)
{
    if (fraction > 0 && fraction < 0.001) return format("%.3f%%", 100 * fraction);
    return format("%.1f%%", 100 * fraction);
}

}  // namespace rt::grading
