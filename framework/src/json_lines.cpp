#include "json_lines.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <system_error>

namespace rt::detail {

std::size_t JsonValue::size() const
{
    std::size_t n = 0;
    for (auto it = begin(); it != end(); ++it) ++n;
    return n;
}

JsonValue JsonValue::operator[](std::size_t i) const
{
    auto it = begin();
    while (i-- > 0) ++it;
    return *it;
}

std::optional<JsonValue> JsonValue::find(std::string_view key) const
{
    for (const JsonValue v : *this)
        if (v.key() == key) return v;
    return std::nullopt;
}

std::pair<int, int> lineColumn(std::string_view text, std::size_t offset)
{
    offset = std::min(offset, text.size());
    const std::string_view before = text.substr(0, offset);
    const int line = 1 + int(std::count(before.begin(), before.end(), '\n'));
    const std::size_t start = before.rfind('\n');
    const int column = int(offset - (start == std::string_view::npos ? 0 : start + 1)) + 1;
    return {line, column};
}

std::string compactText(std::string_view text, const JsonNode& node, std::size_t limit)
{
    std::string out;
    bool inString = false, escaped = false;
    for (std::size_t i = node.at; i < node.at + node.size && i < text.size(); ++i) {
        const char c = text[i];
        if (inString) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            continue;
        }
        if (out.size() == limit) {
            out.resize(limit - 3);
            return out + "...";
        }
        out += c;
    }
    return out;
}

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

bool decimalOverflows(std::string_view number)
{
    std::size_t i = !number.empty() && number[0] == '-' ? 1 : 0;
    long magnitude = 0;  // the power of ten of the first significant digit, before the exponent
    bool significant = false;
    long intDigits = 0;
    for (; i < number.size() && isDigit(number[i]); ++i) {
        if (number[i] != '0' || significant) { significant = true; ++intDigits; }
    }
    if (significant) magnitude = intDigits - 1;
    if (i < number.size() && number[i] == '.') {
        for (++i; i < number.size() && isDigit(number[i]); ++i) {
            if (!significant) {
                --magnitude;
                if (number[i] != '0') significant = true;
            }
        }
    }
    long exponent = 0;
    if (i < number.size() && (number[i] == 'e' || number[i] == 'E')) {
        ++i;
        const bool negative = i < number.size() && number[i] == '-';
        if (i < number.size() && (number[i] == '+' || number[i] == '-')) ++i;
        for (; i < number.size() && isDigit(number[i]); ++i) exponent = std::min(exponent * 10 + (number[i] - '0'), 1'000'000'000L);
        if (negative) exponent = -exponent;
    }
    return magnitude + exponent > 0;
}

namespace {

class Parser {
public:
    Parser(std::string_view text, const JsonReadOptions& options)
        : text_(text), options_(options), firstKeyAt_(options.keys.size(), kNoOffset)
    {
    }

    std::vector<JsonNode> run()
    {
        if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // the UTF-8 mark some editors write first
        skipSpace();
        if (pos_ >= text_.size()) syntax("expected an object {...}, got an empty file");
        if (text_[pos_] != '{')
            throw JsonError(pos_, "", true, "expected an object {...} at the top of the file, got " + found());
        bool expectValue = true;
        for (;;) {
            if (expectValue) {
                skipSpace();
                expectValue = value();
                continue;
            }
            if (frames_.empty()) break;
            Frame& top = frames_.back();
            skipSpace();
            const char close = top.array ? ']' : '}';
            if (pos_ < text_.size() && text_[pos_] == ',') {
                ++pos_;
                if (!top.array) memberName();
                expectValue = true;
            } else if (pos_ < text_.size() && text_[pos_] == close) {
                ++pos_;
                const std::size_t node = top.node;
                frames_.pop_back();
                nodes_[node].size = pos_ - nodes_[node].at;
                complete(node);
            } else {
                syntax(std::string("expected ',' or '") + close + "' after " +
                       (top.array ? "an element of an array" : "a member of an object") + ", got " + found());
            }
        }
        skipSpace();
        if (pos_ < text_.size()) syntax("expected the end of the file after the closing '}', got " + found());
        return std::move(nodes_);
    }

private:
    struct Frame {
        std::size_t node;
        bool array;
        bool streamed = false;
        std::size_t streamedIndex = 0;  // into options.streamed
        std::size_t count = 0;          // elements or members completed so far
    };

    [[noreturn]] void syntax(const std::string& message) const { throw JsonError(pos_, "", true, "not valid JSON: " + message); }

    std::string found() const
    {
        if (pos_ >= text_.size()) return "the end of the file";
        const unsigned char c = static_cast<unsigned char>(text_[pos_]);
        char buf[16];
        if (c >= 0x20 && c < 0x7f) std::snprintf(buf, sizeof buf, "'%c'", c);
        else std::snprintf(buf, sizeof buf, "byte 0x%02x", c);
        return buf;
    }

    void skipSpace()
    {
        while (pos_ < text_.size()) {
            const char c = text_[pos_];
            if (c != ' ' && c != '\n' && c != '\t' && c != '\r') return;
            ++pos_;
        }
    }

    // The field of the value that `frames_` leads to, and of `node` within the innermost frame.
    std::string field(std::size_t node) const
    {
        std::string out;
        auto part = [&](const Frame& parent, const JsonNode& child) {
            if (parent.array) out += "[" + std::to_string(parent.count) + "]";
            else out += (out.empty() ? "" : ".") + child.key;
        };
        for (std::size_t f = 1; f < frames_.size(); ++f) part(frames_[f - 1], nodes_[frames_[f].node]);
        if (!frames_.empty() && node != frames_.back().node) part(frames_.back(), nodes_[node]);
        return out;
    }

    // A new node for the value starting here, a member or element of the innermost frame.
    std::size_t newNode(JsonKind kind)
    {
        const std::size_t index = nodes_.size();
        JsonNode& n = nodes_.emplace_back();
        n.kind = kind;
        n.at = pos_;
        if (!frames_.empty() && !frames_.back().array) {
            n.key = std::move(key_);
            n.keyAt = keyAt_;
        }
        if (frames_.size() == 1 || (frames_.size() == 2 && frames_.back().streamed)) entryStart_ = index;
        if (!frames_.empty() && index - entryStart_ >= options_.maxEntryValues) {
            throw JsonError(n.at, fieldOfEntry(), false,
                            "expected at most " + std::to_string(options_.maxEntryValues) +
                                " values in one entry, got more (a triangle, as large as a scene's entries get, has 18)");
        }
        return index;
    }

    std::string fieldOfEntry() const
    {
        if (frames_.size() >= 2 && frames_[1].streamed)
            return nodes_[frames_[1].node].key + "[" + std::to_string(frames_[1].count) + "]";
        return nodes_[entryStart_].key;
    }

    // Reads the value starting here. Returns true when a value is expected next (a container
    // was opened and is not empty).
    bool value()
    {
        if (pos_ >= text_.size()) syntax("expected a value, got the end of the file");
        const char c = text_[pos_];
        if (c == '{' || c == '[') return open(c == '[');
        if (c == '"') {
            const std::size_t node = newNode(JsonKind::String);
            readString(nodes_[node].string);
            nodes_[node].size = pos_ - nodes_[node].at;
            complete(node);
            return false;
        }
        if (c == '-' || isDigit(c)) {
            number(newNode(JsonKind::Number));
            return false;
        }
        for (const auto& [word, kind, truth] : {std::tuple{"true", JsonKind::Boolean, true},
                                                std::tuple{"false", JsonKind::Boolean, false},
                                                std::tuple{"null", JsonKind::Null, false}}) {
            const std::string_view w(word);
            if (text_.substr(pos_, w.size()) == w) {
                const std::size_t node = newNode(kind);
                nodes_[node].boolean = truth;
                pos_ += w.size();
                nodes_[node].size = w.size();
                complete(node);
                return false;
            }
        }
        syntax("expected a value (an object, array, string, number, true, false or null), got " + found());
    }

    bool open(bool array)
    {
        if (int(frames_.size()) >= options_.maxDepth)
            throw JsonError(pos_, "", true,
                            "expected at most " + std::to_string(options_.maxDepth) +
                                " levels of arrays and objects nested in each other (a scene needs 5)");
        const std::size_t node = newNode(array ? JsonKind::Array : JsonKind::Object);
        Frame frame{node, array};
        if (array && frames_.size() == 1) {
            const auto& names = options_.streamed;
            const auto it = std::find(names.begin(), names.end(), nodes_[node].key);
            frame.streamed = it != names.end();
            frame.streamedIndex = std::size_t(it - names.begin());
        }
        frames_.push_back(frame);
        ++pos_;
        skipSpace();
        if (pos_ < text_.size() && text_[pos_] == (array ? ']' : '}')) {
            ++pos_;
            frames_.pop_back();
            nodes_[node].size = pos_ - nodes_[node].at;
            complete(node);
            return false;
        }
        if (!array) memberName();
        return true;
    }

    // After a value is read: counts it, and hands a streamed element over.
    void complete(std::size_t node)
    {
        nodes_[node].end = nodes_.size();
        if (frames_.empty()) return;
        Frame& parent = frames_.back();
        if (parent.streamed) {
            if (options_.element) options_.element(parent.streamedIndex, parent.count, JsonValue(nodes_, node));
            nodes_.resize(node);
        }
        ++parent.count;
    }

    // The name of a member and its ':'; the top level's names are checked here, as they come.
    void memberName()
    {
        skipSpace();
        if (pos_ >= text_.size() || text_[pos_] != '"') syntax("expected a field name in double quotes, got " + found());
        keyAt_ = pos_;
        readString(key_);
        skipSpace();
        if (pos_ >= text_.size() || text_[pos_] != ':') syntax("expected ':' after the field name, got " + found());
        ++pos_;
        if (frames_.size() != 1) return;
        const auto& names = options_.keys;
        const auto it = std::find(names.begin(), names.end(), key_);
        if (it == names.end()) {
            std::string list;
            for (const std::string& k : names) list += (list.empty() ? "" : ", ") + k;
            throw JsonError(keyAt_, key_, false, "unknown field (expected one of: " + list + ")");
        }
        std::size_t& first = firstKeyAt_[std::size_t(it - names.begin())];
        if (first != kNoOffset)
            throw JsonError(keyAt_, key_, false,
                            "duplicate field (first given on line " + std::to_string(lineColumn(text_, first).first) + ")");
        first = keyAt_;
    }

    void readString(std::string& out)
    {
        ++pos_;  // the opening quote
        const std::size_t start = pos_;
        while (pos_ < text_.size()) {
            const unsigned char c = static_cast<unsigned char>(text_[pos_]);
            if (c == '"' || c == '\\' || c < 0x20) break;
            ++pos_;
        }
        out.assign(text_.data() + start, pos_ - start);
        for (;;) {
            if (pos_ >= text_.size()) syntax("expected the closing '\"' of a string, got the end of the file");
            const unsigned char c = static_cast<unsigned char>(text_[pos_]);
            if (c == '"') { ++pos_; return; }
            if (c < 0x20) syntax("expected an escape such as \\n instead of a control character in a string, got " + found());
            if (c != '\\') { out += char(c); ++pos_; continue; }
            ++pos_;
            if (pos_ >= text_.size()) syntax("expected an escape after '\\', got the end of the file");
            switch (text_[pos_]) {
            case '"': out += '"'; break;
            case '\\': out += '\\'; break;
            case '/': out += '/'; break;
            case 'b': out += '\b'; break;
            case 'f': out += '\f'; break;
            case 'n': out += '\n'; break;
            case 'r': out += '\r'; break;
            case 't': out += '\t'; break;
            case 'u': appendUtf8(out, codePoint()); continue;
            default: syntax("expected one of \\\" \\\\ \\/ \\b \\f \\n \\r \\t \\u after '\\', got " + found());
            }
            ++pos_;
        }
    }

    // At the 'u' of \uXXXX: the code point, joining a surrogate pair; leaves pos_ after it.
    unsigned codePoint()
    {
        auto hex4 = [&]() {
            unsigned v = 0;
            ++pos_;  // the 'u'
            for (int k = 0; k < 4; ++k, ++pos_) {
                const char c = pos_ < text_.size() ? text_[pos_] : '\0';
                unsigned d;
                if (isDigit(c)) d = unsigned(c - '0');
                else if (c >= 'a' && c <= 'f') d = unsigned(c - 'a' + 10);
                else if (c >= 'A' && c <= 'F') d = unsigned(c - 'A' + 10);
                else syntax("expected 4 hexadecimal digits after \\u, got " + found());
                v = v * 16 + d;
            }
            return v;
        };
        const unsigned high = hex4();
        if (high >= 0xDC00 && high <= 0xDFFF) syntax("expected a high surrogate before a low one in \\u escapes");
        if (high < 0xD800 || high > 0xDBFF) return high;
        if (text_.substr(pos_, 2) != "\\u") syntax("expected a low surrogate \\uDC00..\\uDFFF after a high one, got " + found());
        ++pos_;
        const unsigned low = hex4();
        if (low < 0xDC00 || low > 0xDFFF) syntax("expected a low surrogate \\uDC00..\\uDFFF after a high one");
        return 0x10000 + ((high - 0xD800) << 10) + (low - 0xDC00);
    }

    static void appendUtf8(std::string& out, unsigned cp)
    {
        if (cp < 0x80) {
            out += char(cp);
        } else if (cp < 0x800) {
            out += char(0xC0 | (cp >> 6));
            out += char(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
            out += char(0xE0 | (cp >> 12));
            out += char(0x80 | ((cp >> 6) & 0x3F));
            out += char(0x80 | (cp & 0x3F));
        } else {
            out += char(0xF0 | (cp >> 18));
            out += char(0x80 | ((cp >> 12) & 0x3F));
            out += char(0x80 | ((cp >> 6) & 0x3F));
            out += char(0x80 | (cp & 0x3F));
        }
    }

    void number(std::size_t node)
    {
        const std::size_t start = pos_;
        // The digits as one integer while it is exact in a double: with a power of ten of at most
        // 22, one multiplication or division then rounds correctly (Clinger's fast path), and
        // from_chars is left the rest.
        std::uint64_t mantissa = 0;
        bool exact = true;
        long scale = 0;
        auto digits = [&](bool fraction) {
            if (pos_ >= text_.size() || !isDigit(text_[pos_])) syntax("expected a digit in a number, got " + found());
            for (; pos_ < text_.size() && isDigit(text_[pos_]); ++pos_) {
                if (mantissa >= (std::uint64_t(1) << 53) / 10) exact = false;
                else mantissa = mantissa * 10 + std::uint64_t(text_[pos_] - '0');
                if (fraction) --scale;
            }
        };
        const bool negative = text_[pos_] == '-';
        if (negative) ++pos_;
        if (pos_ < text_.size() && text_[pos_] == '0') ++pos_;
        else digits(false);
        bool integer = true;
        if (pos_ < text_.size() && text_[pos_] == '.') {
            ++pos_;
            digits(true);
            integer = false;
        }
        if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
            ++pos_;
            const bool down = pos_ < text_.size() && text_[pos_] == '-';
            if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
            if (pos_ >= text_.size() || !isDigit(text_[pos_])) syntax("expected a digit in a number, got " + found());
            long exponent = 0;
            for (; pos_ < text_.size() && isDigit(text_[pos_]); ++pos_) exponent = std::min(exponent * 10 + (text_[pos_] - '0'), 100000L);
            scale += down ? -exponent : exponent;
            integer = false;
        }
        JsonNode& n = nodes_[node];
        n.integer = integer;
        n.size = pos_ - start;
        static constexpr double kPowers[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
        if (exact && scale >= -22 && scale <= 22) {
            const double m = double(mantissa);
            n.number = scale < 0 ? m / kPowers[-scale] : m * kPowers[scale];
            if (negative) n.number = -n.number;
            complete(node);
            return;
        }
        const std::string_view token = text_.substr(start, n.size);
        const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), n.number);
        if (ec == std::errc::result_out_of_range) {
            if (decimalOverflows(token))
                throw JsonError(start, field(node), false,
                                "expected " + options_.numberRange + ", got " + std::string(token));
            n.number = negative ? -0.0 : 0.0;
        } else if (ec != std::errc() || ptr != token.data() + token.size()) {
            pos_ = start;
            syntax("expected a number, got " + std::string(token));
        }
        complete(node);
    }

    std::string_view text_;
    const JsonReadOptions& options_;
    std::size_t pos_ = 0;
    std::vector<JsonNode> nodes_;
    std::vector<Frame> frames_;
    std::string key_;             // the name of the member being read
    std::size_t keyAt_ = 0;
    std::size_t entryStart_ = 0;  // the node that opened the current top-level member or streamed element
    std::vector<std::size_t> firstKeyAt_;
};

}  // namespace

std::vector<JsonNode> readJson(std::string_view text, const JsonReadOptions& options) { return Parser(text, options).run(); }

}  // namespace rt::detail
