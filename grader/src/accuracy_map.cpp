#include "accuracy_map.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "rt/oracle.hpp"
#include "rt/stability_cases.hpp"

namespace rt::grading {

namespace {

using LD = long double;
namespace sw = rt::sweeps;

// A value as the tree stores it: a float build rounds every input to float.
double stored(LD x, bool doublePrecision) { return doublePrecision ? double(x) : double(float(x)); }

SphereQuery query(const sw::SphereCase& c, bool dp)
{
    SphereQuery q{};
    for (int a = 0; a < 3; ++a) {
        q.ray[a] = stored(c.ray.origin[a], dp);
        q.ray[3 + a] = stored(c.ray.direction[a], dp);
        q.sphere[a] = stored(c.sphere.center[a], dp);
    }
    q.sphere[3] = stored(c.sphere.radius, dp);
    return q;
}

TriangleQuery query(const sw::TriangleCase& c, bool dp)
{
    TriangleQuery q{};
    for (int a = 0; a < 3; ++a) {
        q.ray[a] = stored(c.ray.origin[a], dp);
        q.ray[3 + a] = stored(c.ray.direction[a], dp);
        for (int v = 0; v < 3; ++v) q.p[3 * v + a] = stored(c.triangle.p[v][a], dp);
    }
    return q;
}

std::optional<LD> answered(const protocol::Answer& a)
{
    if (!a.hit) return std::nullopt;
    return LD(a.t);
}

// The cases of every sweep and the random rays, with their truths: the same for every tree.
struct Cases {
    struct Sweep {
        sw::SweepSpec spec;
        std::vector<std::size_t> stepStart;  // where each step's queries start
        std::vector<SphereQuery> spheres;
        std::vector<TriangleQuery> triangles;
        std::vector<std::optional<LD>> truths;
    };
    std::vector<Sweep> sweeps;
    std::vector<SphereQuery> randomSpheres;
    std::vector<TriangleQuery> randomTriangles;
    std::vector<std::optional<LD>> randomSphereTruths, randomTriangleTruths;
};

Cases makeCases(const MapOptions& opt)
{
    Cases out;
    for (const sw::SweepSpec& spec : sw::sweepSpecs()) {
        Cases::Sweep s{spec, {}, {}, {}, {}};
        for (double m : spec.magnitudes) {
            s.stepStart.push_back(s.truths.size());
            if (spec.shape == sw::SweepShape::Sphere) {
                for (const sw::SphereCase& c : sw::sphereCases(spec.id, m, opt.raysPerStep, opt.seed)) {
                    s.spheres.push_back(query(c, opt.doublePrecision));
                    s.truths.push_back(sw::truthOf(c));
                }
            } else {
                for (const sw::TriangleCase& c : sw::triangleCases(spec.id, m, opt.raysPerStep, opt.seed)) {
                    s.triangles.push_back(query(c, opt.doublePrecision));
                    s.truths.push_back(sw::truthOf(c));
                }
            }
        }
        s.stepStart.push_back(s.truths.size());
        out.sweeps.push_back(std::move(s));
    }
    // The lab's random rays are float values whatever the precision: every variant gets the same.
    std::vector<oracle::RayT<float>> rays;
    std::vector<oracle::SphereT<float>> spheres;
    sw::randomSpheres(opt.randomRays, rays, spheres);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const sw::SphereCase c{oracle::to<LD>(rays[i]), oracle::to<LD>(spheres[i])};
        out.randomSpheres.push_back(query(c, true));
        out.randomSphereTruths.push_back(sw::truthOf(c));
    }
    rays.clear();
    std::vector<oracle::TriangleT<float>> triangles;
    sw::randomTriangles(opt.randomRays, rays, triangles);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const sw::TriangleCase c{oracle::to<LD>(rays[i]), oracle::to<LD>(triangles[i])};
        out.randomTriangles.push_back(query(c, true));
        out.randomTriangleTruths.push_back(sw::truthOf(c));
    }
    return out;
}

void scoreRandom(MapSeries& s, int shape, const std::vector<protocol::Answer>& got, const std::vector<std::optional<LD>>& truths)
{
    std::vector<double> rel;
    for (std::size_t i = 0; i < got.size(); ++i) {
        const std::optional<LD> t = answered(got[i]);
        ++s.randomRays[shape];
        if (t.has_value() != truths[i].has_value()) {
            ++s.randomWrong[shape];
            continue;
        }
        if (!t) continue;
        const LD scale = std::max(std::fabs(*truths[i]), std::numeric_limits<LD>::min());
        const double r = double(std::fabs(*t - *truths[i]) / scale);
        rel.push_back(std::isnan(r) ? std::numeric_limits<double>::infinity() : r);
    }
    if (rel.empty()) return;
    std::sort(rel.begin(), rel.end());
    s.p99RelError[shape] = rel[std::min(rel.size() - 1, rel.size() * 99 / 100)];
}

MapSeries mapOne(const MapRoutines& tree, const Cases& cases)
{
    MapSeries s;
    s.who = tree.who;
    s.speedRatio = tree.speedRatio;
    s.speedNote = tree.speedNote;
    try {
        for (const Cases::Sweep& c : cases.sweeps) {
            const bool sphere = c.spec.shape == sw::SweepShape::Sphere;
            const std::vector<protocol::Answer> got = sphere ? tree.spheres(c.spheres) : tree.triangles(c.triangles);
            if (got.size() != c.truths.size())
                throw TreeFailure("answered " + std::to_string(got.size()) + " of " + std::to_string(c.truths.size()) + " queries");
            MapSweep m{c.spec.id, c.spec.title, c.spec.unit, sphere, {}, 0, false};
            bool holding = true;
            for (std::size_t step = 0; step + 1 < c.stepStart.size(); ++step) {
                sw::StepResult r;
                for (std::size_t i = c.stepStart[step]; i < c.stepStart[step + 1]; ++i) sw::score(r, answered(got[i]), c.truths[i]);
                m.steps.push_back({c.spec.magnitudes[step], r.rays, r.wrong, r.maxRelError, r.pass()});
                if (holding && r.pass()) m.holdsUpTo = c.spec.magnitudes[step];
                else holding = false;
            }
            m.wholeSweep = holding;
            s.sweeps.push_back(std::move(m));
        }
        scoreRandom(s, 0, tree.spheres(cases.randomSpheres), cases.randomSphereTruths);
        scoreRandom(s, 1, tree.triangles(cases.randomTriangles), cases.randomTriangleTruths);
    } catch (const TreeFailure& e) {
        s.failure = e.what();
    }
    return s;
}

template <class T>
std::vector<protocol::Answer> stableSpheres(const std::vector<SphereQuery>& queries)
{
    std::vector<protocol::Answer> out;
    for (const SphereQuery& q : queries) {
        const oracle::RayT<T> ray{{T(q.ray[0]), T(q.ray[1]), T(q.ray[2])}, {T(q.ray[3]), T(q.ray[4]), T(q.ray[5])}};
        const oracle::SphereT<T> sphere{{T(q.sphere[0]), T(q.sphere[1]), T(q.sphere[2])}, T(q.sphere[3])};
        const std::optional<T> t = oracle::sphereStable(ray, sphere);
        out.push_back({t ? 1u : 0u, t ? double(*t) : 0.0});
    }
    return out;
}

template <class T>
std::vector<protocol::Answer> stableTriangles(const std::vector<TriangleQuery>& queries)
{
    std::vector<protocol::Answer> out;
    for (const TriangleQuery& q : queries) {
        const oracle::RayT<T> ray{{T(q.ray[0]), T(q.ray[1]), T(q.ray[2])}, {T(q.ray[3]), T(q.ray[4]), T(q.ray[5])}};
        oracle::TriangleT<T> tri;
        for (int v = 0; v < 3; ++v) tri.p[v] = {T(q.p[3 * v]), T(q.p[3 * v + 1]), T(q.p[3 * v + 2])};
        const std::optional<T> t = oracle::triangleWatertight(ray, tri);
        out.push_back({t ? 1u : 0u, t ? double(*t) : 0.0});
    }
    return out;
}

std::string escaped(const std::string& s)
{
    std::string out;
    for (const char c : s) {
        switch (c) {
        case '&': out += "&amp;"; break;
        case '<': out += "&lt;"; break;
        case '>': out += "&gt;"; break;
        case '"': out += "&quot;"; break;
        default: out += c;
        }
    }
    return out;
}

std::string number(double x)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return buf;
}

std::vector<std::string> csvFields(const std::string& line)
{
    std::vector<std::string> out;
    std::string field;
    bool quoted = false;
    for (const char c : line) {
        if (c == '"') quoted = !quoted;
        else if (c == ',' && !quoted) { out.push_back(field); field.clear(); }
        else if (c != '\r') field += c;
    }
    out.push_back(field);
    return out;
}

// Red (fails at once) through yellow to green (the whole sweep), by how far along the sweep.
std::string cellColour(const MapSweep& m)
{
    if (m.wholeSweep) return "#1a7f37";
    if (m.holdsUpTo <= 0 || m.steps.empty()) return "#d73a49";
    const double lo = std::log(m.steps.front().magnitude), hi = std::log(m.steps.back().magnitude);
    const double f = hi > lo ? std::clamp((std::log(m.holdsUpTo) - lo) / (hi - lo), 0.0, 1.0) : 1.0;
    // 0: #f9d05a (yellow-orange), 1: #7cc46b (light green)
    const int r = int(0xf9 + f * (0x7c - 0xf9)), g = int(0xd0 + f * (0xc4 - 0xd0)), b = int(0x5a + f * (0x6b - 0x5a));
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
    return buf;
}

std::string cellText(const MapSweep& m)
{
    if (m.steps.empty()) return "";
    if (m.wholeSweep) return "&#8805;" + number(m.steps.back().magnitude);
    if (m.holdsUpTo <= 0) return "fails";
    return number(m.holdsUpTo);
}

std::string stabilitySvg(const AccuracyMap& map, bool sphere)
{
    std::vector<const MapSweep*> header;
    for (const MapSeries& s : map.series)
        if (s.failure.empty()) {
            for (const MapSweep& m : s.sweeps)
                if (m.sphere == sphere) header.push_back(&m);
            break;
        }
    if (header.empty()) return "";
    const int labelW = 250, cellW = 118, cellH = 26, top = 44;
    int rows = 0;
    for (const MapSeries& s : map.series) rows += s.sweeps.empty() ? 0 : 1;
    const int width = labelW + cellW * int(header.size()), height = top + cellH * rows + 6;
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
    for (std::size_t c = 0; c < header.size(); ++c) {
        const int x = labelW + cellW * int(c) + cellW / 2;
        o << "<text x=\"" << x << "\" y=\"16\" text-anchor=\"middle\">" << escaped(std::string(header[c]->title).substr(header[c]->title.find(':') + 2))
          << "</text><text x=\"" << x << "\" y=\"32\" text-anchor=\"middle\" fill=\"#555\">(" << escaped(header[c]->unit) << " to "
          << number(header[c]->steps.empty() ? 0 : header[c]->steps.back().magnitude) << ")</text>\n";
    }
    int row = 0;
    for (const MapSeries& s : map.series) {
        if (s.sweeps.empty()) continue;
        const int y = top + cellH * row++;
        o << "<text x=\"" << labelW - 8 << "\" y=\"" << y + 17 << "\" text-anchor=\"end\">" << escaped(s.who) << "</text>\n";
        int c = 0;
        for (const MapSweep& m : s.sweeps) {
            if (m.sphere != sphere) continue;
            const int x = labelW + cellW * c++;
            o << "<rect x=\"" << x << "\" y=\"" << y << "\" width=\"" << cellW - 2 << "\" height=\"" << cellH - 2 << "\" fill=\""
              << cellColour(m) << "\"><title>" << escaped(m.title);
            for (const MapStep& st : m.steps)
                o << "\n" << number(st.magnitude) << ": " << st.wrong << " of " << st.rays << " wrong, max |t - t*|/t* "
                  << number(st.maxRelError);
            o << "</title></rect><text x=\"" << x + cellW / 2 << "\" y=\"" << y + 17 << "\" text-anchor=\"middle\" fill=\""
              << (m.wholeSweep || m.holdsUpTo <= 0 ? "#fff" : "#000") << "\">" << cellText(m) << "</text>\n";
        }
    }
    o << "</svg>\n";
    return o.str();
}

// log10 of x, with zero drawn at `floor`.
double logOf(double x, double floor) { return std::log10(std::max(x, floor)); }

std::string paretoSvg(const AccuracyMap& map, Routine routine)
{
    const std::size_t shape = std::size_t(routine);  // the series' arrays: [0] spheres, [1] triangles
    const std::string shapeName = shapeOf(routine);
    const double floor = 1e-19;  // the lab's: the oracle's resolution for t
    struct Point { double x, y; std::string label, colour; bool square; };
    std::vector<Point> points;
    for (const LabPoint& p : map.lab)
        if (p.shape == routine && p.relativeTime > 0)
            points.push_back({p.relativeTime, p.p99RelError, p.variant + " (" + toText(p.precision) + ")", "#4a6fa5",
                              p.precision != Precision::Float});
    std::vector<const MapSeries*> untimed;
    for (const MapSeries& s : map.series) {
        if (!s.failure.empty() || s.randomRays[shape] == 0 || s.speedNote == "in process") continue;
        if (s.speedRatio > 0) points.push_back({s.speedRatio, s.p99RelError[shape], s.who, s.who == "yours" ? "#d73a49" : "#000", false});
        else untimed.push_back(&s);
    }
    if (points.empty() && untimed.empty()) return "";
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const Point& p : points) {
        x0 = std::min(x0, std::log10(p.x)); x1 = std::max(x1, std::log10(p.x));
        y0 = std::min(y0, logOf(p.y, floor)); y1 = std::max(y1, logOf(p.y, floor));
    }
    for (const MapSeries* s : untimed) {
        y0 = std::min(y0, logOf(s->p99RelError[shape], floor));
        y1 = std::max(y1, logOf(s->p99RelError[shape], floor));
    }
    if (!(x0 <= x1)) { x0 = -0.3; x1 = 0.3; }
    x0 -= 0.15; x1 += 0.15; y0 -= 0.5; y1 += 0.5;
    const int W = 470, H = 300, left = 60, right = 150, topM = 24, bottom = 40;
    auto X = [&](double v) { return left + (std::log10(v) - x0) / (x1 - x0) * (W - left - right); };
    auto Y = [&](double v) { return topM + (y1 - logOf(v, floor)) / (y1 - y0) * (H - topM - bottom); };
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
      << "\" font-family=\"sans-serif\" font-size=\"10\">\n"
      << "<text x=\"" << left << "\" y=\"14\" font-size=\"12\">" << shapeName << "s</text>\n"
      << "<rect x=\"" << left << "\" y=\"" << topM << "\" width=\"" << W - left - right << "\" height=\"" << H - topM - bottom
      << "\" fill=\"none\" stroke=\"#999\"/>\n";
    for (int e = int(std::ceil(y0)); e <= int(std::floor(y1)); e += std::max(1, int((y1 - y0) / 6)))
        o << "<text x=\"" << left - 4 << "\" y=\"" << Y(std::pow(10.0, e)) + 3 << "\" text-anchor=\"end\">1e" << e << "</text>\n";
    for (double t : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0})
        if (std::log10(t) >= x0 && std::log10(t) <= x1)
            o << "<line x1=\"" << X(t) << "\" x2=\"" << X(t) << "\" y1=\"" << topM << "\" y2=\"" << H - bottom
              << "\" stroke=\"#eee\"/><text x=\"" << X(t) << "\" y=\"" << H - bottom + 12 << "\" text-anchor=\"middle\">" << t
              << "</text>\n";
    o << "<text x=\"" << (left + W - right) / 2 << "\" y=\"" << H - 8
      << "\" text-anchor=\"middle\">time relative to the slides' method (the solution)</text>\n"
      << "<text x=\"12\" y=\"" << (topM + H - bottom) / 2 << "\" transform=\"rotate(-90 12 " << (topM + H - bottom) / 2
      << ")\" text-anchor=\"middle\">99th percentile of |t - t*| / t*</text>\n";
    for (const Point& p : points) {
        const double x = X(p.x), y = Y(p.y);
        if (p.square)
            o << "<rect x=\"" << x - 4 << "\" y=\"" << y - 4 << "\" width=\"8\" height=\"8\" fill=\"" << p.colour << "\"/>";
        else
            o << "<circle cx=\"" << x << "\" cy=\"" << y << "\" r=\"" << (p.colour == "#4a6fa5" ? 4 : 6) << "\" fill=\"" << p.colour << "\"/>";
        // Every label to the right of its point; the trees' above (yours) and below (the solution) it:
        // the solution and the lab's slides' variant in float share x = 1, and a tree may sit on either.
        const bool lab = p.colour == "#4a6fa5";
        const double dy = lab ? 3 : p.label == "yours" ? -8 : 15;
        o << "<text x=\"" << x + 8 << "\" y=\"" << y + dy << "\" fill=\"" << p.colour << "\""
          << (lab ? "" : " font-weight=\"bold\"") << ">" << escaped(p.label) << "</text>\n";
    }
    for (const MapSeries* s : untimed) {
        const double y = Y(s->p99RelError[shape]);
        o << "<line x1=\"" << left << "\" x2=\"" << W - right << "\" y1=\"" << y << "\" y2=\"" << y << "\" stroke=\""
          << (s->who == "yours" ? "#d73a49" : "#000") << "\" stroke-dasharray=\"4 3\"/><text x=\"" << W - right + 4 << "\" y=\""
          << y + 3 << "\">" << escaped(s->who) << ": not timed</text>\n";
    }
    o << "</svg>\n";
    return o.str();
}

}  // namespace

AccuracyMap mapAccuracy(const std::vector<MapRoutines>& trees, const MapOptions& options)
{
    if (options.raysPerStep < 2 || options.randomRays < 1)
        throw std::invalid_argument("mapAccuracy: raysPerStep must be at least 2 (a hit and a miss) and randomRays at least 1");
    const Cases cases = makeCases(options);
    AccuracyMap map;
    for (const MapRoutines& t : trees) map.series.push_back(mapOne(t, cases));
    return map;
}

MapRoutines stableRoutines(bool doublePrecision)
{
    MapRoutines r;
    r.who = "the stable forms (" + toText(doublePrecision ? Precision::Double : Precision::Float) + ")";
    r.speedNote = "in process";
    if (doublePrecision) {
        r.spheres = stableSpheres<double>;
        r.triangles = stableTriangles<double>;
    } else {
        r.spheres = stableSpheres<float>;
        r.triangles = stableTriangles<float>;
    }
    return r;
}

std::vector<LabPoint> readLabAccuracy(const std::string& csvPath)
{
    std::ifstream in(csvPath);
    if (!in) throw std::runtime_error(csvPath + ": cannot be read (./rt bench writes the lab's accuracy.csv)");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error(csvPath + ": empty, not the lab's accuracy.csv");
    const std::vector<std::string> head = csvFields(line);
    std::map<std::string, std::size_t> column;
    for (std::size_t i = 0; i < head.size(); ++i) column[head[i]] = i;
    for (const char* need : {"shape", "variant", "precision", "p99_rel_error", "ns_per_test"})
        if (!column.count(need))
            throw std::runtime_error(csvPath + ": no column '" + need + "' (the lab's accuracy.csv has shape, variant, precision, "
                                               "p99_rel_error and ns_per_test)");
    std::vector<LabPoint> points;
    int lineNo = 1;
    while (std::getline(in, line)) {
        ++lineNo;
        if (line.empty()) continue;
        const std::vector<std::string> f = csvFields(line);
        if (f.size() != head.size())
            throw std::runtime_error(csvPath + ":" + std::to_string(lineNo) + ": " + std::to_string(f.size()) + " fields, the header has " +
                                     std::to_string(head.size()));
        const auto shape = routineOfShape(f[column["shape"]]);
        const auto precision = precisionFromText(f[column["precision"]]);
        if (!shape || !precision)
            throw std::runtime_error(csvPath + ":" + std::to_string(lineNo) + ": shape must be sphere or triangle and "
                                     "precision float or double, not " + f[column["shape"]] + " and " + f[column["precision"]]);
        LabPoint p{*shape, f[column["variant"]], *precision, 0, 0, 0};
        try {
            p.p99RelError = std::stod(f[column["p99_rel_error"]]);
            p.nsPerTest = std::stod(f[column["ns_per_test"]]);
        } catch (const std::exception&) {
            throw std::runtime_error(csvPath + ":" + std::to_string(lineNo) + ": p99_rel_error or ns_per_test is not a number");
        }
        if (!(p.nsPerTest > 0)) throw std::runtime_error(csvPath + ":" + std::to_string(lineNo) + ": ns_per_test must be positive");
        points.push_back(p);
    }
    for (const Routine shape : kRoutines) {
        const std::string slides = shape == Routine::Sphere ? "slides-quadratic" : "slides-area-sum";
        const auto base = std::find_if(points.begin(), points.end(), [&](const LabPoint& p) {
            return p.shape == shape && p.variant == slides && p.precision == Precision::Float;
        });
        if (base == points.end())
            throw std::runtime_error(csvPath + ": no row for " + slides + " in float, which the times are relative to");
        const double ns = base->nsPerTest;
        for (LabPoint& p : points)
            if (p.shape == shape) p.relativeTime = p.nsPerTest / ns;
    }
    return points;
}

std::string accuracyMapHtml(const AccuracyMap& map)
{
    std::ostringstream o;
    o << "<h2>Your routines on the lab's maps</h2>\n"
      << "<p>The stability map: each column is a sweep of one magnitude, its rays aimed well inside or well outside the shape "
         "and judged against the exact answer (long double); a cell is the largest magnitude up to which every hit or miss is "
         "right and t is within 1e-4 of the exact t (&#8805;: the whole sweep). Hover over a cell for each step. "
         "The course's lab measures its variants on the same map with ten times as many rays a step: a cell here may "
         "sit a step beyond the lab's.</p>\n";
    for (const MapSeries& s : map.series)
        if (!s.failure.empty()) o << "<p>" << escaped(s.who) << ": not mapped past its failure: " << escaped(s.failure) << "</p>\n";
    o << "<h3>Spheres</h3>\n" << stabilitySvg(map, true) << "<h3>Triangles</h3>\n" << stabilitySvg(map, false);
    o << "<h3>Error against time</h3>\n<p>The error on the lab's random rays (the 99th percentile of |t - t*| / t*";
    for (const MapSeries& s : map.series)
        if (s.failure.empty() && s.randomRays[0] > 0)
            o << "; " << escaped(s.who) << ": " << number(s.p99RelError[0]) << " for spheres (" << s.randomWrong[0] << " of "
              << s.randomRays[0] << " hits or misses wrong), " << number(s.p99RelError[1]) << " for triangles (" << s.randomWrong[1]
              << " of " << s.randomRays[1] << " wrong)";
    o << ") against the time. A tree's time is its render's CPU time over the solution's on the speed scene";
    for (const MapSeries& s : map.series)
        if (s.speedNote != "in process" && !s.speedNote.empty()) o << " (" << escaped(s.who) << ": " << escaped(s.speedNote) << ")";
    // The file's name only: where it lies on the grading machine is nobody's business.
    const std::string source = map.labSource.substr(map.labSource.find_last_of('/') + 1);
    o << "; the lab's variants are its own measurements (" << (map.lab.empty() ? std::string("none here") : escaped(source))
      << ": ns per intersection test over the slides' method in float), circles float, squares double.</p>\n";
    if (!map.labProblem.empty()) o << "<p>No lab measurements here: the lab's accuracy.csv was not found or not read.</p>\n";
    o << paretoSvg(map, Routine::Sphere) << paretoSvg(map, Routine::Triangle);
    return o.str();
}

}  // namespace rt::grading
