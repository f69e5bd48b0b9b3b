#pragma once
// One table of the bench: its columns are defined once, and each row once, as a list of cells;
// print() writes the text table to stdout and csv() the same rows as a CSV file's text. A column
// may be printed only (a cell that joins several numbers), or written to the CSV only.
#include <string>
#include <utility>
#include <vector>

#include "rt/files.hpp"  // format

namespace rt::lab {

struct Cell {
    std::string csv;   // as written to the CSV file (quotes included, where a field needs them)
    std::string text;  // as printed, padded by its own format
};

// A text cell, printed with `format` ("%-17s"), written as it is.
Cell text(const std::string& s, const char* format = "%s");
// A count: printed with `format` ("%10ld"), written in full.
Cell count(long n, const char* format = "%ld");
// A number: printed with textFormat ("%11.2e"), written with csvFormat ("%.6g").
Cell number(double v, const char* textFormat, const char* csvFormat);
// A cell of a column that is printed only, or written only.
Cell printed(const std::string& s);
Cell written(const std::string& s);

class Table {
public:
    struct Column {
        Column(std::string csvName, std::string printedTitle = "", std::string format = "", int spaces = 1)
            : csv(std::move(csvName)), title(std::move(printedTitle)), headerFormat(std::move(format)), gap(spaces)
        {
        }
        std::string csv;           // the CSV header; empty: a printed-only column
        std::string title;         // the printed header
        std::string headerFormat;  // printf format of the title ("%-9s"); empty: a written-only column
        int gap;                   // spaces before the column in the printed table
    };

    explicit Table(std::vector<Column> columns) : columns_(std::move(columns)) {}

    // One cell per column, in the columns' order.
    void add(std::vector<Cell> row);

    // The printed table: a header line (when any column has a title) and a line per row.
    void print() const;
    // The CSV file's text: the header and a line per row, of the columns that have a CSV name.
    std::string csv() const;

private:
    std::vector<Column> columns_;
    std::vector<std::vector<Cell>> rows_;
};

}  // namespace rt::lab
