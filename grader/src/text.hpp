#pragma once
// Text from untrusted places (a submission's output, its file names) made safe to show: valid
// UTF-8 only (a byte that starts no well-formed sequence, an overlong form or a surrogate becomes
// U+FFFD, never an error), no control characters but newline and tab (no escape sequences reach a
// terminal, summary.txt, report.html or results.json), no Unicode format characters (the
// bidirectional controls, the invisible joiners, U+2028, U+FEFF: none can reorder or hide what an
// instructor reads), and kept short.
#include <cstddef>
#include <string>

#include "rt/files.hpp"  // format

namespace rt::grading {

// At most `max` bytes of `text`, cleaned; a cut is said at the end.
std::string cleanText(const std::string& text, std::size_t max = 6000);

// cleanText on one line: a name or a path (an upload's folder may be named with a newline and a
// "total:" of its own), newlines and tabs shown as '?'.
std::string cleanLine(const std::string& text, std::size_t max = 1000);

// What a child printed, quoted so that no line of it can pass for the grader's own: each line
// behind "    | ", with how many bytes it printed in all (`bytesPrinted`), not how many are shown.
std::string quoteOutput(const std::string& text, std::size_t bytesPrinted, std::size_t maxShown = 2000);

// A share as the reports write it: "0.2%", "38.1%", and "0.009%" for a share under a thousandth.
std::string percent(double fraction);

}  // namespace rt::grading
