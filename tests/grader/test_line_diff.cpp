// trace.cpp's lines where it differs from the kit's, and the ray kinds' names: what a student
// reads in the report must point at the right line, and a kind's tag must read back as itself.
#include "catch_compat.hpp"

#include "line_diff.hpp"
#include "ray_kinds.hpp"

using namespace rt::grading;

namespace {

std::string numbered(int from, int to)
{
    std::string text;
    for (int i = from; i <= to; ++i) text += "line " + std::to_string(i) + "\n";
    return text;
}

}  // namespace

TEST_CASE("lineDiff: the same text has no change", "[diff]")
{
    const LineDiff d = lineDiff(numbered(1, 50), numbered(1, 50), "the kit's", "yours");
    CHECK(d.same);
    CHECK(d.text.empty());
}

TEST_CASE("lineDiff: a removed line is shown with its number and a line of context either side", "[diff]")
{
    std::string yours = numbered(1, 72) + numbered(74, 140);
    const LineDiff d = lineDiff(numbered(1, 140), yours, "the kit's", "yours");
    CHECK_FALSE(d.same);
    CHECK(d.removed == 1);
    CHECK(d.added == 0);
    CHECK(d.text == "@@ the kit's line 72, yours line 72 @@\n  line 72\n- line 73\n  line 74\n");
}

TEST_CASE("lineDiff: a changed line is a removal and an addition, and far apart changes are two hunks", "[diff]")
{
    std::string kit = numbered(1, 100), yours = kit;
    yours.replace(yours.find("line 10\n"), 8, "LINE TEN\n");
    yours.replace(yours.find("line 90\n"), 8, "LINE NINETY\n");
    const LineDiff d = lineDiff(kit, yours, "the kit's", "yours");
    CHECK(d.removed == 2);
    CHECK(d.added == 2);
    CHECK(d.text.find("- line 10\n+ LINE TEN\n") != std::string::npos);
    CHECK(d.text.find("@@ the kit's line 89, yours line 89 @@") != std::string::npos);
    CHECK(d.text.find("line 50") == std::string::npos);
}

TEST_CASE("lineDiff: a long change is cut, and says how much more there is", "[diff]")
{
    const LineDiff d = lineDiff(numbered(1, 10), numbered(11, 200), "the kit's", "yours", 20);
    CHECK(d.removed == 10);
    CHECK(d.added == 190);
    CHECK(d.text.find("more changed lines") != std::string::npos);
}

TEST_CASE("ray kinds: every kind's tag reads back as that kind, and an unknown tag is none", "[kinds]")
{
    for (int k = 0; k <= int(RayKind::Degenerate); ++k) {
        const auto kind = RayKind(k);
        CHECK(rayKindFromText(toText(kind)) == kind);
        CHECK_FALSE(describe(kind).empty());
    }
    CHECK_FALSE(rayKindFromText("hit"));
    CHECK_FALSE(rayKindFromText("sphere"));
}
