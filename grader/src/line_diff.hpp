#pragma once
// The lines where two texts differ, as a student reads them: each change with its line numbers
// and a line of context either side ("trace.cpp differs from the kit's"), cut to a length a report
// can show.
#include <cstddef>
#include <string>

namespace rt::grading {

struct LineDiff {
    bool same = true;
    int removed = 0, added = 0;  // lines of `before` not in `after`, and of `after` not in `before`
    std::string text;            // "@@ kit's line 73, yours 72 @@\n  ...\n- N = glm::normalize(N);\n ..."
};

// `beforeName` and `afterName` label the hunks ("the kit's", "yours"). At most `maxLines` lines of
// text (then "... and N more changed lines"); texts too long to compare line by line (over 20,000
// lines together) are said to differ without the lines.
LineDiff lineDiff(const std::string& before, const std::string& after, const std::string& beforeName,
                  const std::string& afterName, std::size_t maxLines = 60);

}  // namespace rt::grading
