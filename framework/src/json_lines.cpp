#include "json_lines.hpp"

#include <cctype>

namespace rt::detail {

namespace {

struct Walker {
    const std::string& text;
    std::unordered_map<std::string, int>& lines;
    std::size_t pos = 0;
    int line = 1;

    void skipSpace()
    {
        while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) {
            if (text[pos] == '\n') ++line;
            ++pos;
        }
    }

    std::string readString()
    {
        std::string out;
        ++pos;  // opening quote
        while (pos < text.size() && text[pos] != '"') {
            if (text[pos] == '\\' && pos + 1 < text.size()) {
                // Keys of the scene format are plain; escapes are kept verbatim except \" and \\.
                const char c = text[pos + 1];
                out += (c == '"' || c == '\\' || c == '/') ? c : text[pos + 1];
                pos += 2;
                continue;
            }
            if (text[pos] == '\n') ++line;
            out += text[pos++];
        }
        ++pos;  // closing quote
        return out;
    }

    static std::string escapePointer(const std::string& key)
    {
        std::string out;
        for (char c : key) {
            if (c == '~') out += "~0";
            else if (c == '/') out += "~1";
            else out += c;
        }
        return out;
    }

    void value(const std::string& pointer, int keyLine)
    {
        skipSpace();
        lines.emplace(pointer, keyLine > 0 ? keyLine : line);
        if (pos >= text.size()) return;
        const char c = text[pos];
        if (c == '{') {
            ++pos;
            for (;;) {
                skipSpace();
                if (pos >= text.size() || text[pos] == '}') { ++pos; return; }
                if (text[pos] == ',') { ++pos; continue; }
                const int at = line;
                const std::string key = readString();
                skipSpace();
                ++pos;  // ':'
                value(pointer + "/" + escapePointer(key), at);
            }
        }
        if (c == '[') {
            ++pos;
            int index = 0;
            for (;;) {
                skipSpace();
                if (pos >= text.size() || text[pos] == ']') { ++pos; return; }
                if (text[pos] == ',') { ++pos; continue; }
                value(pointer + "/" + std::to_string(index++), 0);
            }
        }
        if (c == '"') { readString(); return; }
        while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos])) && text[pos] != ','
               && text[pos] != ']' && text[pos] != '}')
            ++pos;
    }
};

}  // namespace

std::unordered_map<std::string, int> jsonLines(const std::string& text)
{
    std::unordered_map<std::string, int> lines;
    Walker w{text, lines};
    w.value("", 0);
    return lines;
}

std::pair<int, int> lineColumn(const std::string& text, std::size_t offset)
{
    int line = 1, column = 1;
    for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
        if (text[i] == '\n') { ++line; column = 1; }
        else ++column;
    }
    return {line, column};
}

}  // namespace rt::detail
