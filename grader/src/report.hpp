#pragma once
// The three reports of a grading run, all in its output folder: summary.txt (also printed),
// results.json (Gradescope's format) and report.html with the images beside it.
#include <string>

#include "grade.hpp"

namespace rt::grading {

std::string summaryText(const GradeResult& result);
std::string resultsJson(const GradeResult& result);
std::string reportHtml(const GradeResult& result);

// Writes all three into result.outDir.
void writeReports(const GradeResult& result);

}  // namespace rt::grading
