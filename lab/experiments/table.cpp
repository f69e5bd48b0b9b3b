#include "table.hpp"

#include <cstdio>
#include <stdexcept>

namespace rt::lab {

namespace {

std::string printfText(const char* format, const std::string& s)
{
    const int n = std::snprintf(nullptr, 0, format, s.c_str());
    std::string out(std::size_t(n > 0 ? n : 0), '\0');
    std::snprintf(out.data(), out.size() + 1, format, s.c_str());
    return out;
}

// A number with a format chosen at run time (which format() cannot check when compiling).
std::string formatNumber(const char* pattern, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, pattern, v);
    return buf;
}

}  // namespace

Cell text(const std::string& s, const char* format) { return {s, printfText(format, s)}; }

Cell count(long n, const char* format)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, format, n);
    return {std::to_string(n), buf};
}

Cell number(double v, const char* textFormat, const char* csvFormat) { return {formatNumber(csvFormat, v), formatNumber(textFormat, v)}; }

Cell printed(const std::string& s) { return {"", s}; }
Cell written(const std::string& s) { return {s, ""}; }

void Table::add(std::vector<Cell> row)
{
    if (row.size() != columns_.size())
        throw std::logic_error("a table row of " + std::to_string(row.size()) + " cells for " +
                               std::to_string(columns_.size()) + " columns");
    rows_.push_back(std::move(row));
}

void Table::print() const
{
    auto line = [&](auto cellText) {
        std::string out;
        bool first = true;
        for (std::size_t c = 0; c < columns_.size(); ++c) {
            if (columns_[c].headerFormat.empty()) continue;
            if (!first) out.append(std::size_t(columns_[c].gap), ' ');
            first = false;
            out += cellText(c);
        }
        std::printf("%s\n", out.c_str());
    };
    bool titled = false;
    for (const Column& c : columns_) titled = titled || (!c.headerFormat.empty() && !c.title.empty());
    if (titled) line([&](std::size_t c) { return printfText(columns_[c].headerFormat.c_str(), columns_[c].title); });
    for (const auto& row : rows_) line([&](std::size_t c) { return row[c].text; });
}

std::string Table::csv() const
{
    std::string out;
    auto line = [&](auto cellText) {
        bool first = true;
        for (std::size_t c = 0; c < columns_.size(); ++c) {
            if (columns_[c].csv.empty()) continue;
            if (!first) out += ',';
            first = false;
            out += cellText(c);
        }
        out += '\n';
    };
    line([&](std::size_t c) { return columns_[c].csv; });
    for (const auto& row : rows_) line([&](std::size_t c) { return row[c].csv; });
    return out;
}

}  // namespace rt::lab
