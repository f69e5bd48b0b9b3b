#include "line_diff.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace rt::grading {

namespace {

std::vector<std::string> linesOf(const std::string& text)
{
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        lines.push_back(line);
    }
    return lines;
}

// One line of the edit script: kept, removed from `before`, or added from `after`.
struct Step {
    char op;  // ' ', '-', '+'
    int a, b; // 0-based line in before / after (of the line shown; the other is where it would go)
};

}  // namespace

LineDiff lineDiff(const std::string& before, const std::string& after, const std::string& beforeName,
                  const std::string& afterName, std::size_t maxLines)
{
    LineDiff d;
    if (before == after) return d;
    d.same = false;
    const std::vector<std::string> a = linesOf(before), b = linesOf(after);
    // The common head and tail first: a submission's trace.cpp mostly is the kit's.
    std::size_t head = 0;
    while (head < a.size() && head < b.size() && a[head] == b[head]) ++head;
    std::size_t tail = 0;
    while (tail < a.size() - head && tail < b.size() - head && a[a.size() - 1 - tail] == b[b.size() - 1 - tail]) ++tail;
    const std::size_t n = a.size() - head - tail, m = b.size() - head - tail;
    if (n + m > 20000) {
        d.removed = int(n);
        d.added = int(m);
        d.text = "(too long to compare line by line: " + std::to_string(n) + " lines of " + beforeName + " against " +
                 std::to_string(m) + " of " + afterName + ")";
        return d;
    }
    // The longest common subsequence of the middles, by dynamic programming on their lengths.
    std::vector<std::vector<int>> lcs(n + 1, std::vector<int>(m + 1, 0));
    for (std::size_t i = n; i-- > 0;)
        for (std::size_t j = m; j-- > 0;)
            lcs[i][j] = a[head + i] == b[head + j] ? lcs[i + 1][j + 1] + 1 : std::max(lcs[i + 1][j], lcs[i][j + 1]);
    std::vector<Step> steps;
    for (std::size_t k = 0; k < head; ++k) steps.push_back({' ', int(k), int(k)});
    std::size_t i = 0, j = 0;
    while (i < n || j < m) {
        if (i < n && j < m && a[head + i] == b[head + j]) {
            steps.push_back({' ', int(head + i), int(head + j)});
            ++i;
            ++j;
        } else if (i < n && (j == m || lcs[i + 1][j] >= lcs[i][j + 1])) {
            // A removal before the addition that replaces it, as diff shows a changed line.
            steps.push_back({'-', int(head + i), int(head + j)});
            ++i;
        } else {
            steps.push_back({'+', int(head + i), int(head + j)});
            ++j;
        }
    }
    for (std::size_t k = 0; k < tail; ++k) steps.push_back({' ', int(a.size() - tail + k), int(b.size() - tail + k)});

    // Hunks: each change with one line of context either side.
    std::ostringstream out;
    std::size_t shown = 0, hidden = 0;
    const int context = 1;
    std::size_t s = 0;
    while (s < steps.size()) {
        if (steps[s].op == ' ') {
            ++s;
            continue;
        }
        std::size_t begin = s >= std::size_t(context) ? s - context : 0;
        std::size_t end = s;
        // Extend over changes closer than twice the context.
        for (std::size_t k = s; k < steps.size(); ++k) {
            if (steps[k].op != ' ') {
                end = k + 1;
                continue;
            }
            if (k - end >= std::size_t(2 * context)) break;
        }
        end = std::min(steps.size(), end + context);
        out << "@@ " << beforeName << " line " << steps[begin].a + 1 << ", " << afterName << " line " << steps[begin].b + 1
            << " @@\n";
        for (std::size_t k = begin; k < end; ++k) {
            const Step& st = steps[k];
            if (st.op == '-') ++d.removed;
            if (st.op == '+') ++d.added;
            const std::string& line = st.op == '+' ? b[st.b] : a[st.a];
            if (shown < maxLines) {
                out << st.op << ' ' << line << "\n";
                ++shown;
            } else if (st.op != ' ') {
                ++hidden;
            }
        }
        s = end;
    }
    if (hidden > 0) out << "... and " << hidden << " more changed lines\n";
    d.text = out.str();
    return d;
}

}  // namespace rt::grading
