#pragma once
// The reports of a grading run, all in its output folder: summary.txt (also printed), results.json
// (Gradescope's format), report.html with the images beside it (for the student), and
// instructor-report.html with the hidden scenes' images in instructor/ (never handed out).
#include <string>

#include "grade.hpp"

namespace rt::grading {

std::string summaryText(const GradeResult& result);
std::string resultsJson(const GradeResult& result);
// For the student: no hidden scene's name, description, output or image, no hidden test's name.
std::string reportHtml(const GradeResult& result);
// For the instructor: all of it, the hidden scenes' images in instructor/images/. Never handed out.
std::string instructorReportHtml(const GradeResult& result);

// Writes them all into result.outDir.
void writeReports(const GradeResult& result);

}  // namespace rt::grading
