#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "build.hpp"
#include "text.hpp"

namespace rt::grading {

using nlohmann::json;

namespace {

std::string points(double score, double max) { return format("%.1f", score) + "/" + format("%.1f", max); }


std::string sceneLabel(const SceneEntry& s)
{
    if (s.kind == SceneKind::Variation) return "variation: " + s.name;
    if (s.group == Group::Stability) return toText(Group::Stability) + ": " + s.name;
    // A hidden scene's name is part of what is hidden: it shows as a number.
    if (s.kind == SceneKind::Hidden) return "hidden scene: " + std::to_string(s.hiddenNumber);
    if (s.kind == SceneKind::Variation) return "variation: " + s.name;
    return "scene: " + s.name;
}

std::string sceneLine(const SceneEntry& s)
{
    std::string line;
    if (!s.rendered) {
        line = s.problem;
        return line;
    } else {
        line = percent(s.fraction) + " of the object pixels differ from " + s.truthName;
        if (s.floatVsDouble) {
            line += " (the float solution itself: " + percent(*s.floatVsDouble) + ")";
            if (s.outline && s.floatOutline)
                line += "; outline: " + percent(*s.outline) + " of the object pixels show an object in one image only (the "
                        "float solution: " + percent(*s.floatOutline) + ")";
            if (s.rightWhereFloatWrong)
                line += "; where it is wrong you are right on " + percent(*s.rightWhereFloatWrong) +
                        format(" (bonus %.2f)", s.bonus);
        }
    }
    if (!s.reduction.empty() && s.score < s.maxScore - 1e-9) line += ". Points lost: " + s.reduction;
    return line;
}

// The counts of a group: its tests, and of its unit tests the assertions, that pass.
std::string groupCounts(const GradeResult& r, Group group)
{
    int passed = 0, total = 0, assertions = 0, assertionsPassed = 0;
    for (const TestEntry& t : r.tests)
        if (t.group == group) {
            ++total;
            passed += t.passed ? 1 : 0;
            assertions += t.assertions;
            assertionsPassed += t.assertionsPassed;
        }
    if (total == 0) return "";
    std::string out = std::to_string(passed) + " of " + std::to_string(total) + " tests pass";
    if (assertions > 0) out += ", " + std::to_string(assertionsPassed) + " of " + std::to_string(assertions) + " assertions";
    return out;
}

// The leaderboard's image error: the mean share of differing object pixels, where a precision
// scene counts only what differs beyond the float solution's own share (the solution scores 0).
double imageError(const GradeResult& r)
{
    if (r.scenes.empty()) return 0;
    double sum = 0;
    for (const SceneEntry& s : r.scenes)
        sum += !s.rendered ? 1.0 : s.floatVsDouble ? std::max(0.0, s.fraction - *s.floatVsDouble) : s.fraction;
    return sum / double(r.scenes.size());
}

std::string speedLine(const GradeResult& r)
{
    if (!(r.speedRatio > 0)) return r.speedProblem.empty() ? "not timed" : "not timed: " + r.speedProblem;
    return "your renders take " + format("%.2f", r.speedRatio) +
           " times the solution's CPU time on fresh variations of the speed scene (measured from outside, " +
           (r.speedFromCgroup ? "every process of the render counted in its cgroup" : "the processes waited for: no cgroups here") + ")";
}

std::string html(const std::string& text)
{
    // Cleaned first: no control byte, no invalid UTF-8 and no format character a submission or an
    // upload's name carried reaches the page.
    std::string out;
    for (char c : cleanText(text, text.size() + 64)) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        case '\'': out += "&#39;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string diagnosisLine(const DiagnosisEntry& d)
{
    if (!d.catalogued()) return d.title;
    std::string line = d.culprit() + ": your " + (d.routine ? shapesOf(*d.routine) : std::string("images")) + " look like '" +
                       d.title + "'";
    if (d.imageAgreement) line += ": " + percent(*d.imageAgreement) + " of the pixels that differ agree with it";
    if (d.testAgreement) line += (d.imageAgreement ? ", and " : ": ") + percent(*d.testAgreement) + " of the failing tests match";
    return line;
}

// The tests that pass but earn part of their points (the stub rule), the student's ones, by reason:
// each routine's share is one reason for all its tests.
std::vector<std::pair<std::string, std::vector<const TestEntry*>>> partlyEarned(const GradeResult& r)
{
    std::vector<std::pair<std::string, std::vector<const TestEntry*>>> out;
    for (const TestEntry& t : r.tests) {
        if (!t.gated || t.hidden) continue;
        auto it = std::find_if(out.begin(), out.end(), [&](const auto& p) { return p.first == t.reduction; });
        if (it == out.end()) it = out.insert(out.end(), {t.reduction, {}});
        it->second.push_back(&t);
    }
    return out;
}

// A text of several lines as HTML: its "- " lines a list, the others paragraphs.
std::string htmlLines(const std::string& text)
{
    std::istringstream in(text);
    std::string out;
    bool inList = false;
    for (std::string line; std::getline(in, line);) {
        const bool item = line.rfind("- ", 0) == 0;
        if (item && !inList) out += "<ul>";
        if (!item && inList) out += "</ul>";
        inList = item;
        out += item ? "<li>" + html(line.substr(2)) + "</li>" : "<p>" + html(line) + "</p>";
    }
    if (inList) out += "</ul>";
    return out;
}

// What was graded: the files (`files`: Gradescope's page has them from run_autograder, with their
// place in the upload), and trace.cpp's lines where it differs from the kit's.
std::string gradedHtml(const GradeResult& r, bool files = true)
{
    if (r.files.empty()) return "";
    std::string out = "<p>";
    if (files) {
        out += "Graded: ";
        for (std::size_t i = 0; i < r.files.size(); ++i)
            out += (i ? ", " : "") + html(r.files[i].name) + " (" + std::to_string(r.files[i].bytes) + " bytes, " +
                   std::to_string(r.files[i].lines) + " lines)";
        out += "; ";
    }
    out += r.traceChanged ? "trace.cpp differs from the kit's:</p><pre>" + html(cleanText(r.traceDiff, 6000)) + "</pre>\n"
                          : "trace.cpp is the kit's.</p>\n";
    return out;
}

}  // namespace

namespace {

// What every report says when the grader could not grade: the fault, and that no score was given.
std::string faultText(const GradeResult& r)
{
    return "rt-grade: " + cleanLine(r.treeDir) + "\n" + graderFaultText(cleanText(r.graderFault, 4000)) +
           "\nThis is a fault of the grader or of the kit, not of the submission: no score was given. "
           "Tell the course staff; the grading can be run again once it is mended.\n";
}

}  // namespace

std::string summaryText(const GradeResult& r)
{
    if (!r.graderFault.empty()) return faultText(r);
    std::ostringstream out;
    out << "rt-grade: " << cleanLine(r.treeDir) << " (seed " << r.seed << "; rerun with --seed " << r.seed << ")\n";
    out << "build: " << (r.buildOk ? "ok" : "FAILED: " + r.buildProblem) << format(" (%.1f s)", r.compileSeconds) << "\n";
    if (!r.buildOk) {
        // The compiler's first error, where the student looks first.
        std::istringstream log(r.buildLog);
        for (std::string line; std::getline(log, line);)
            if (line.find("error") != std::string::npos) {
                out << "  " << cleanText(line, 300) << "\n";
                break;
            }
    }
    for (const SceneEntry& s : r.scenes) {
        char buf[80];
        std::snprintf(buf, sizeof buf, "  %-42s %9s  ", sceneLabel(s).c_str(), points(s.score, s.maxScore).c_str());
        out << buf << sceneLine(s) << "\n";
    }
    for (const GroupTotal& g : r.groups) {
        char buf[200];
        std::snprintf(buf, sizeof buf, "group %-10s %9s", toText(g.group).c_str(), points(g.score, g.maxScore).c_str());
        out << buf;
        if (const std::string counts = groupCounts(r, g.group); !counts.empty()) out << "  (" << counts << ")";
        out << "  " << g.title << "\n";
    }
    for (const TestEntry& t : r.tests)
        if (!t.passed && !t.hidden) out << "  failed: " << t.name << " " << points(t.score, t.maxScore) << "\n";
    for (const auto& [reason, tests] : partlyEarned(r)) {
        out << "  these pass, and earn part of their points: " << reason << ":\n";
        for (const TestEntry* t : tests) out << "    " << t->name << " " << points(t->score, t->maxScore) << "\n";
    }
    for (const DiagnosisEntry& d : r.diagnosis) out << "diagnosis: " << diagnosisLine(d) << "\n";
    if (r.traceChanged) out << "trace.cpp: differs from the kit's (the lines are in the report)\n";
    for (const Event& e : r.events)
        if (!e.hidden && e.kind != EventKind::Note && e.kind != EventKind::Output)
            out << "note: " << e.where << ": " << cleanText(e.detail, 600) << "\n";
    out << "isolation: " << r.isolation << "\n";
    out << "speed: " << speedLine(r) << "\n";
    out << "total: " << points(r.score, r.maxScore) << format("  (graded in %.1f s)", r.seconds) << "\n";
    out << "report: " << cleanLine(r.outDir) << "/report.html\n";
    return out.str();
}

namespace {

std::string base64(const std::string& bytes)
{
    static const char* const digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const unsigned a = static_cast<unsigned char>(bytes[i]);
        const unsigned b = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
        const unsigned c = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
        const unsigned n = (a << 16) | (b << 8) | c;
        out += digits[(n >> 18) & 63];
        out += digits[(n >> 12) & 63];
        out += i + 1 < bytes.size() ? digits[(n >> 6) & 63] : '=';
        out += i + 2 < bytes.size() ? digits[n & 63] : '=';
    }
    return out;
}

// An image of the output folder, embedded (Gradescope shows a page's images from data, never a path).
std::string embedded(const GradeResult& r, const std::string& file, const char* alt)
{
    if (file.empty()) return "";
    std::string png;
    try {
        png = readFile(r.outDir + "/" + file);
    } catch (const std::exception&) {
        return "";
    }
    return std::string("<figure style=\"display:inline-block;margin:0 6px 0 0\"><img alt=\"") + alt +
           "\" style=\"width:128px;image-rendering:pixelated\" src=\"data:image/png;base64," + base64(png) +
           "\"><figcaption style=\"font-size:85%\">" + alt + "</figcaption></figure>";
}

// The accuracy maps for Gradescope's page: each inline SVG made an image of its own
// (data:image/svg+xml), which the page shows as it shows the scenes' thumbnails.
std::string svgsAsImages(const std::string& fragment)
{
    std::string out;
    std::size_t at = 0;
    for (;;) {
        const std::size_t start = fragment.find("<svg", at);
        const std::size_t end = start == std::string::npos ? start : fragment.find("</svg>", start);
        if (end == std::string::npos) break;
        out += fragment.substr(at, start - at);
        const std::string svg = fragment.substr(start, end + 6 - start);
        out += "<img alt=\"an accuracy map\" src=\"data:image/svg+xml;base64," + base64(svg) + "\">";
        at = end + 6;
    }
    return out + fragment.substr(at);
}

// What Gradescope shows the student (results.json's output, as HTML), in the order they read it:
// the score by group, the diagnosis with its explanation, the failing tests with what was
// expected, what happened, then the scenes that lost points with their images. Nothing hidden and
// no path: the images are in the page.
std::string gradescopeHtml(const GradeResult& r)
{
    std::ostringstream o;
    o << "<h2>" << points(r.score, r.maxScore) << "</h2>\n<table><tr><th>group</th><th>points</th><th></th></tr>\n";
    for (const GroupTotal& g : r.groups) {
        const std::string counts = groupCounts(r, g.group);
        o << "<tr><td>" << html(toText(g.group)) << "</td><td>" << points(g.score, g.maxScore) << "</td><td>" << html(g.title)
          << (counts.empty() ? "" : " (" + html(counts) + ")") << "</td></tr>\n";
    }
    o << "</table>\n";
    if (!r.buildOk)
        o << "<h3>Your code was not built</h3><p>" << html(r.buildProblem) << "</p><pre>"
          << html(cleanText(r.buildLog, 4000)) << "</pre>\n";
    if (!r.diagnosis.empty()) {
        o << "<h3>Diagnosis: where the lost points come from</h3>\n";
        for (const DiagnosisEntry& d : r.diagnosis)
            o << "<div style=\"background:#fff4d6;padding:6px 10px;margin:6px 0\"><b>" << html(diagnosisLine(d)) << "</b>"
              << htmlLines(d.explanation) << "</div>\n";
    }
    // run_autograder puts the upload's files (their place in it, size and SHA-256) here.
    o << "<!-- rt-grade: graded files -->\n" << gradedHtml(r, false);
    std::string failing;
    int shown = 0, hiddenFailed = 0;
    for (const TestEntry& t : r.tests) {
        if (t.passed) continue;
        if (t.hidden) {
            ++hiddenFailed;
            continue;
        }
        if (++shown > 12) continue;
        failing += "<li><b>" + html(t.name) + "</b> " + points(t.score, t.maxScore) + "<pre style=\"white-space:pre-wrap\">" +
                   html(cleanText(t.output, 4000)) + "</pre></li>\n";
    }
    if (!failing.empty() || hiddenFailed > 0) {
        o << "<h3>Failing tests</h3><ul>" << failing << "</ul>\n";
        if (shown > 12) o << "<p>and " << shown - 12 << " more, listed below.</p>\n";
        if (hiddenFailed > 0) o << "<p>" << hiddenFailed << " hidden test" << (hiddenFailed > 1 ? "s" : "") << " failed too.</p>\n";
    }
    const auto partly = partlyEarned(r);
    if (!partly.empty()) {
        o << "<h3>Tests that pass but earn part of their points</h3>\n";
        for (const auto& [reason, tests] : partly) {
            o << "<p>" << html(reason) << ":</p><ul>";
            for (const TestEntry* t : tests) o << "<li>" << html(t->name) << " " << points(t->score, t->maxScore) << "</li>";
            o << "</ul>\n";
        }
    }
    std::string happened;
    for (const Event& e : r.events)
        if (!e.hidden && e.kind != EventKind::Note && e.kind != EventKind::Output)
            happened += "<li><b>" + html(e.where) + "</b>: " + html(cleanText(e.detail, 600)) + "</li>\n";
    if (!happened.empty()) o << "<h3>What happened</h3><ul>" << happened << "</ul>\n";
    o << "<h3>Scenes that lost points</h3>\n";
    int pictured = 0;
    for (const SceneEntry& s : r.scenes) {
        if (!(s.score < s.maxScore - 1e-9)) continue;
        o << "<p><b>" << html(sceneLabel(s)) << "</b> " << points(s.score, s.maxScore) << ": " << html(sceneLine(s)) << "</p>\n";
        if (s.kind != SceneKind::Hidden && pictured < 6 && !s.thumbSub.empty()) {
            ++pictured;
            o << "<div>" << embedded(r, s.thumbSub, "yours") << embedded(r, s.thumbSol, "the truth")
              << embedded(r, s.thumbDiff, "difference") << "</div>\n";
        }
    }
    if (pictured == 0) o << "<p>None.</p>\n";
    o << "<p>Speed: " << html(speedLine(r)) << ". Seed " << r.seed << ".</p>\n";
    // Made by rt-grade itself (accuracy_map.cpp): its text is the grader's own, escaped there.
    if (!r.accuracyMapHtml.empty()) o << svgsAsImages(r.accuracyMapHtml);
    return o.str();
}

}  // namespace

namespace {
// An absent value is null in results.json; `places`: rounded to 1/places.
json orNull(const std::optional<double>& value, double places = 0)
{
    if (!value) return nullptr;
    return places > 0 ? std::round(*value * places) / places : *value;
}
}  // namespace

std::string resultsJson(const GradeResult& r)
{
    json j;
    if (!r.graderFault.empty()) {
        // No score and no tests: Gradescope takes such a file for a failed run, never a zero.
        j["output"] = faultText(r);
        j["output_format"] = "text";
        j["visibility"] = "visible";
        j["extra_data"] = {{"grader_error", graderFaultText(cleanText(r.graderFault, 4000))}, {"seed", r.seed}};
        return j.dump(2, ' ', false, json::error_handler_t::replace);
    }
    j["score"] = std::round(r.score * 1000) / 1000;
    j["execution_time"] = std::round(r.seconds * 10) / 10;
    j["output"] = gradescopeHtml(r);
    j["output_format"] = "html";
    j["visibility"] = "visible";
    j["stdout_visibility"] = "hidden";
    json tests = json::array();
    int number = 0;
    auto add = [&](const std::string& name, Group group, double score, double max, bool passed,
                   const std::string& output, bool hidden) {
        json t;
        t["name"] = name;
        t["number"] = std::to_string(++number);
        t["score"] = std::round(score * 1000) / 1000;
        t["max_score"] = max;
        t["status"] = passed ? "passed" : "failed";
        t["output"] = cleanText(output);
        t["output_format"] = "text";
        t["visibility"] = hidden ? "after_published" : "visible";
        t["tags"] = json::array({toText(group)});
        tests.push_back(t);
    };
    for (const SceneEntry& s : r.scenes) {
        std::string output = sceneLine(s);
        if (!s.referenceNote.empty()) output += "\n" + s.referenceNote;
        // Published after the deadline only: what a hidden scene is, and what the submission printed on it.
        if (s.kind == SceneKind::Hidden) output = s.name + ": " + s.description + "\n" + output;
        if (!s.output.empty()) output += "\nWhile rendering, " + s.output;
        add(sceneLabel(s), s.group, s.score, s.maxScore, s.score >= s.maxScore - 1e-9, output, s.kind == SceneKind::Hidden);
        tests.back()["extra_data"] = {{"fraction", s.fraction}, {"seconds", s.subSeconds}, {"solution_seconds", s.solSeconds},
                                      {"float_vs_double", orNull(s.floatVsDouble)}, {"rendered", s.rendered}, {"bonus", s.bonus},
                                      {"outline", orNull(s.outline)}, {"float_outline", orNull(s.floatOutline)},
                                      {"right_where_float_wrong", orNull(s.rightWhereFloatWrong)},
                                      // The image's own score, before a public scene is held to its variation.
                                      {"image_score", std::round((s.share * s.maxScore + s.bonus) * 1000) / 1000}};
    }
    for (const TestEntry& t : r.tests) {
        std::string output = t.output;
        // Why it lost points first, then what it found (a differential test's ends with its test case to paste).
        if (!t.reduction.empty() && t.score < t.maxScore - 1e-9 && output.find(t.reduction) == std::string::npos)
            output = "Points lost: " + t.reduction + ".\n" + output;
        add(t.name, t.group, t.score, t.maxScore, t.passed, output, t.hidden);
        if (t.assertions > 0 || t.gated)
            tests.back()["extra_data"] = {{"assertions", t.assertions}, {"assertions_passed", t.assertionsPassed},
                                          {"gated", t.gated}, {"routine", t.routine ? toText(*t.routine) : ""}};
    }
    j["tests"] = tests;
    j["leaderboard"] = json::array({
        // Nothing rendered (no build, every render crashed): last place, not first, on an ascending board.
        {{"name", "Speed (your time / solution's)"}, {"value", r.speedRatio > 0 ? std::round(r.speedRatio * 1000) / 1000 : 99.0},
         {"order", "asc"}},
        {{"name", "Image error (%)"}, {"value", std::round(imageError(r) * 1e5) / 1e3}, {"order", "asc"}},
        {{"name", "Score"}, {"value", std::round(r.score * 1000) / 1000}, {"order", "desc"}},
    });
    json diagnosis = json::array();
    for (const DiagnosisEntry& d : r.diagnosis) {
        json kinds = json::array();
        for (RayKind k : d.rayKinds) kinds.push_back(toText(k));
        diagnosis.push_back({{"group", toText(d.group)}, {"mistake", d.mistake}, {"title", d.title}, {"agreement", d.agreement},
                             {"image_agreement", orNull(d.imageAgreement)}, {"test_agreement", orNull(d.testAgreement)},
                             {"routine", d.culprit()}, {"ray_kinds", kinds}, {"catalogued", d.catalogued()},
                             {"explanation", cleanText(d.explanation, 4000)}});
    }
    json files = json::array();
    for (const GradeResult::GradedFile& f : r.files) files.push_back({{"name", f.name}, {"bytes", f.bytes}, {"lines", f.lines}});
    json events = json::array();
    for (const Event& e : r.events)
        if (!e.hidden) events.push_back({{"kind", toString(e.kind)}, {"where", e.where}, {"detail", cleanText(e.detail, 2000)}});
    json groups = json::object();
    for (const GroupTotal& g : r.groups) groups[toText(g.group)] = {{"score", std::round(g.score * 1000) / 1000}, {"max_score", g.maxScore}};
    j["extra_data"] = {
        {"diagnosis", diagnosis},
        {"files", files},
        {"trace_changed", r.traceChanged},
        {"trace_diff", cleanText(r.traceDiff, 6000)},
        {"build", {{"ok", r.buildOk}, {"seconds", r.compileSeconds}, {"log", cleanText(r.buildLog, 20000)}}},
        {"events", events},
        {"groups", groups},
        {"seed", r.seed},
        {"isolation", {{"mode", toString(r.isolationMode)}, {"details", r.isolation}}},
        {"max_score", r.maxScore},
        {"speed_ratio", r.speedRatio},
        {"image_error", imageError(r)},
        {"timings", {{"total", r.seconds}, {"solution_build", r.solutionBuildSeconds}, {"compile", r.compileSeconds},
                     {"renders", r.renderSeconds}, {"tests", r.testSeconds}, {"diagnosis", r.diagnosisSeconds}}},
    };
    return j.dump(2, ' ', false, json::error_handler_t::replace);
}

namespace {

// The report, for the student (no hidden scene's name, description, output or image, no hidden
// test's name) or for the instructor (all of it).
std::string reportFor(const GradeResult& r, bool instructor)
{
    std::ostringstream o;
    if (!r.graderFault.empty()) {
        o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Not graded: " << html(r.treeName)
          << "</title></head><body style=\"font-family:sans-serif;margin:2em;max-width:900px\">\n<h1>" << html(r.treeName)
          << " was not graded</h1>\n<pre style=\"white-space:pre-wrap;background:#fde;padding:10px\">" << html(faultText(r))
          << "</pre>\n</body></html>\n";
        return o.str();
    }
    o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Grade: " << html(r.treeName) << "</title>\n"
      << "<style>body{font-family:sans-serif;margin:2em;max-width:1300px;color:#222}"
         "table{border-collapse:collapse}td,th{padding:3px 10px;border-bottom:1px solid #ddd;text-align:left;vertical-align:top}"
         ".scene{margin:1.5em 0;padding:0.8em;border:1px solid #ccc;border-radius:6px}.scene img{width:300px;image-rendering:pixelated;margin-right:8px}"
         ".full{color:#080}.lost{color:#b00}pre{background:#f4f4f4;padding:8px;overflow-x:auto;white-space:pre-wrap}"
         ".diag{background:#fff4d6;padding:10px;border-radius:6px}figure{display:inline-block;margin:0}figcaption{font-size:90%;color:#555}</style>\n"
      << "</head><body>\n<h1>Grade of " << html(r.treeName) << ": " << points(r.score, r.maxScore) << "</h1>\n"
      << "<p>" << html(r.treeDir) << " &middot; seed " << r.seed << " (rerun with <code>--seed " << r.seed << "</code>) &middot; graded in "
      << format("%.1f", r.seconds) << " s &middot; speed: " << html(speedLine(r)) << "</p>\n"
      << "<p>isolation: " << html(r.isolation) << "</p>\n";

    // A student's order: the score, what the lost points look like, the tests to fix (with the
    // test cases to paste), what went wrong on the way, and only then the images.
    o << "<h2>Groups</h2><table><tr><th>group</th><th>points</th><th></th></tr>\n";
    for (const GroupTotal& g : r.groups) {
        const std::string counts = groupCounts(r, g.group);
        o << "<tr><td>" << html(toText(g.group)) << "</td><td class=\"" << (g.score >= g.maxScore - 1e-9 ? "full" : "lost") << "\">"
          << points(g.score, g.maxScore) << "</td><td>" << html(g.title) << (counts.empty() ? "" : " (" + html(counts) + ")")
          << "</td></tr>\n";
    }
    o << "</table>\n";

    if (!r.diagnosis.empty()) {
        o << "<h2>Diagnosis</h2>\n";
        for (const DiagnosisEntry& d : r.diagnosis)
            o << "<div class=\"diag\"><b>" << html(diagnosisLine(d)) << "</b>" << htmlLines(d.explanation) << "</div>\n";
    }
    o << gradedHtml(r);
    // A file missing or refused never reached the compiler: then the log is that reason alone.
    if (!r.buildOk && r.buildLog == r.buildProblem) {
        o << "<h2>Your code was not built</h2><p>" << html(r.buildProblem)
          << ". Every test and scene scores zero until it builds.</p>\n";
    } else if (!r.buildOk) {
        o << "<h2>Your code does not compile</h2><p>Every test and scene scores zero until it does. The compiler said:</p><pre>"
          << html(cleanText(r.buildLog, 20000)) << "</pre>\n";
    }

    std::ostringstream failing, partly, passing;
    int failed = 0, partial = 0;
    int hiddenTests = 0;
    for (const TestEntry& t : r.tests) {
        const bool lost = t.score < t.maxScore - 1e-9;
        std::ostringstream& row = !t.passed ? failing : lost ? partly : passing;
        // A hidden test is a number and its group for the student: its name says what it tests.
        const std::string name = t.hidden && !instructor ? toText(t.group) + ": hidden test " + std::to_string(++hiddenTests) : t.name;
        row << "<tr><td>" << html(name) << (t.hidden && instructor ? " <i>(hidden)</i>" : "") << "</td><td class=\""
            << (lost ? "lost" : "full") << "\">" << points(t.score, t.maxScore) << "</td><td>";
        if (!t.passed && (instructor || !t.hidden)) row << "<pre>" << html(cleanText(t.output)) << "</pre>";
        else if (!t.passed) row << "failed";
        else if (lost) row << "passed; " << html(t.reduction);
        else row << "passed";
        if (t.assertions > 0) row << " <small>(" << t.assertionsPassed << " of " << t.assertions << " assertions pass)</small>";
        row << "</td></tr>\n";
        failed += !t.passed ? 1 : 0;
        partial += t.passed && lost ? 1 : 0;
    }
    if (failed > 0) {
        o << "<h2>Failing tests</h2><p>Each with what was expected; a differential test ends with a test case to paste "
             "into a test file of your own (see docs/student-guide.md).</p>"
             "<table><tr><th>test</th><th>points</th><th>result</th></tr>\n"
          << failing.str() << "</table>\n";
    }
    if (partial > 0)
        o << "<h2>Tests that pass but earn part of their points</h2><table><tr><th>test</th><th>points</th><th>why</th></tr>\n"
          << partly.str() << "</table>\n";
    if (!r.regressionTests.empty()) {
        o << "<h2>Test cases to paste</h2>\n";
        for (const std::string& t : r.regressionTests) o << "<pre>" << html(t) << "</pre>\n";
    }
    std::string happened;
    for (const Event& e : r.events)
        if ((instructor || !e.hidden) && (e.kind != EventKind::Note || e.where.rfind("reference", 0) == 0))
            happened += "<li><b>" + html(e.where) + "</b>: " + html(cleanText(e.detail, 1500)) + "</li>\n";
    if (!happened.empty()) o << "<h2>What happened</h2><ul>" << happened << "</ul>\n";

    // The scenes that lost points first.
    std::vector<const SceneEntry*> scenes;
    for (const SceneEntry& s : r.scenes)
        if (s.score < s.maxScore - 1e-9) scenes.push_back(&s);
    for (const SceneEntry& s : r.scenes)
        if (!(s.score < s.maxScore - 1e-9)) scenes.push_back(&s);
    if (instructor)
        o << "<p><b>The instructor's report:</b> it names and shows the hidden scenes and tests. Hand out report.html "
             "and images/, never this file or instructor/.</p>\n";
    o << "<h2>Scenes</h2>\n<p>Left: yours; middle: the truth; right: the difference (grey: same; blue: off by a "
         "pixel's shift, forgiven; red to yellow: differs, by how much). The scenes that lost points come first.</p>\n";
    for (const SceneEntry* sp : scenes) {
        const SceneEntry& s = *sp;
        if (s.kind == SceneKind::Hidden && !instructor) {
            // Its points and how it was rendered, nothing of what it is.
            o << "<div class=\"scene\"><h3>" << html(sceneLabel(s)) << " <span class=\""
              << (s.score >= s.maxScore - 1e-9 ? "full" : "lost") << "\">" << points(s.score, s.maxScore) << "</span></h3>\n"
              << "<p>" << html(sceneLine(s)) << "</p><p><i>A hidden scene: what it shows is published after the deadline.</i></p></div>\n";
            continue;
        }
        const std::string label = instructor && s.kind == SceneKind::Hidden ? sceneLabel(s) + " (" + s.name + ")" : sceneLabel(s);
        o << "<div class=\"scene\"><h3>" << html(label) << " <span class=\""
          << (s.score >= s.maxScore - 1e-9 ? "full" : "lost") << "\">" << points(s.score, s.maxScore) << "</span></h3>\n"
          << "<p>" << html(s.description) << "</p><p>" << html(sceneLine(s)) << "</p>\n";
        if (!s.output.empty()) o << "<pre>While rendering, " << html(s.output) << "</pre>\n";
        if (!s.referenceNote.empty()) o << "<p><i>" << html(s.referenceNote) << "</i></p>\n";
        if (!s.imageSub.empty()) o << "<figure><img src=\"" << html(s.imageSub) << "\" alt=\"yours\"><figcaption>yours</figcaption></figure>";
        else o << "<figure><div style=\"width:300px;height:300px;background:#eee;display:inline-block\"></div><figcaption>no image</figcaption></figure>";
        o << "<figure><img src=\"" << html(s.imageSol) << "\" alt=\"truth\"><figcaption>" << html(s.truthName)
          << "</figcaption></figure>";
        if (!s.imageDiff.empty()) o << "<figure><img src=\"" << html(s.imageDiff) << "\" alt=\"difference\"><figcaption>difference"
                                    << format(", largest %.3f", s.maxDifference) << "</figcaption></figure>";
        o << "</div>\n";
    }
    o << r.accuracyMapHtml;
    o << "<h2>Passing tests</h2><table><tr><th>test</th><th>points</th><th>result</th></tr>\n" << passing.str() << "</table>\n";
    o << "</body></html>\n";
    return o.str();
}

}  // namespace

std::string reportHtml(const GradeResult& r) { return reportFor(r, false); }
std::string instructorReportHtml(const GradeResult& r) { return reportFor(r, true); }

void writeReports(const GradeResult& r)
{
    writeFile(r.outDir + "/summary.txt", summaryText(r));
    writeFile(r.outDir + "/results.json", resultsJson(r));
    writeFile(r.outDir + "/report.html", reportHtml(r));
    if (r.graderFault.empty()) writeFile(r.outDir + "/instructor-report.html", instructorReportHtml(r));
}

}  // namespace rt::grading
