// What a submission prints, and the names of its upload, reach the instructor's reports only as
// text that cannot break them (invalid UTF-8 is replaced, never thrown on) or spoof them
// (control and format characters do not get through).
#include "catch_compat.hpp"
#include <nlohmann/json.hpp>
#include <string>

#include "text.hpp"

using rt::grading::cleanText;

namespace {
const std::string kReplacement = "\xEF\xBF\xBD";  // U+FFFD
}

TEST_CASE("cleanText keeps well-formed UTF-8 and plain text as they are", "[text]")
{
    CHECK(cleanText("t = 1.5, \xCF\x80 r\xC2\xB2 \xE2\x88\x9A \xF0\x9F\x98\x80\n\tnext") ==
          "t = 1.5, \xCF\x80 r\xC2\xB2 \xE2\x88\x9A \xF0\x9F\x98\x80\n\tnext");
}

TEST_CASE("cleanText replaces every ill-formed sequence, and JSON accepts what it gives", "[text]")
{
    const char* bad[] = {
        "\xC0\xAF",          // overlong '/'
        "\xE0\x80\xAF",      // overlong, three bytes
        "\xF0\x80\x80\xAF",  // overlong, four bytes
        "\xED\xA0\x80",      // a surrogate, U+D800
        "\xF4\x90\x80\x80",  // above U+10FFFF
        "\xF8\x88\x80\x80\x80",  // a five-byte form
        "\xFF",              // never in UTF-8
        "\x80",              // a lone continuation byte
        "\xE2\x82",          // cut short at the end
    };
    for (const char* b : bad) {
        const std::string text = std::string("a") + b + "z";
        const std::string clean = cleanText(text);
        INFO(clean);
        CHECK(clean.front() == 'a');
        CHECK(clean.back() == 'z');
        CHECK(clean.find(kReplacement) != std::string::npos);
        nlohmann::json j;
        j["output"] = clean;
        CHECK_NOTHROW(j.dump());
    }
}

TEST_CASE("cleanText drops control characters and Unicode's invisible and bidirectional format characters", "[text]")
{
    // C0 and C1 controls: an escape sequence, a bell, U+0085 and U+009B (a terminal's CSI).
    CHECK(cleanText("a\x1b[2Jb\x07" "c\xC2\x85\xC2\x9B" "d") == "a?[2Jb?c??d");
    // U+202E (right-to-left override), U+2066 (left-to-right isolate), U+2028 (line separator),
    // U+200B (zero-width space), U+FEFF (byte-order mark).
    CHECK(cleanText("total: \xE2\x80\xAE" "551\xE2\x81\xA6/\xE2\x80\xA8" "x\xE2\x80\x8By\xEF\xBB\xBFz") == "total: 551/xyz");
}

TEST_CASE("cleanText cuts long text and says so", "[text]")
{
    const std::string clean = cleanText(std::string(100, 'x'), 10);
    CHECK(clean.rfind(std::string(10, 'x'), 0) == 0);
    CHECK(clean.find("cut short") != std::string::npos);
}
