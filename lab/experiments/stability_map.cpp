// 2. The stability map: the largest magnitude of each sweep at which a variant still meets the
//    tolerance of stability.hpp, and the special inputs that must never hit.
#include <cstdio>
#include <map>

#include "experiment.hpp"
#include "rt/progress.hpp"
#include "table.hpp"

namespace rt::lab {

namespace {

std::string magnitude(const SweepOutcome& o)
{
    if (o.holdsUpTo == 0) return "fails";
    return (o.wholeSweep ? ">=" : "") + format("%.3g", o.holdsUpTo);
}

}  // namespace

std::vector<StabilityRow> stabilityMap(const Options& opt, const std::vector<SweepSpec>& specs)
{
    std::vector<StabilityRow> rows;
    Progress progress("stability map", long(specs.size()));
    for (const SweepSpec& spec : specs) {
        if (spec.shape == SweepShape::Sphere) {
            for (SphereVariant v : kSphereVariants) {
                rows.push_back({spec.id, name(v), "float", runSweep<float>(spec, v, opt.sweepRays, 7)});
                rows.push_back({spec.id, name(v), "double", runSweep<double>(spec, v, opt.sweepRays, 7)});
            }
        } else {
            for (TriangleVariant v : kTriangleVariants) {
                rows.push_back({spec.id, name(v), "float", runSweep<float>(spec, v, opt.sweepRays, 7)});
                rows.push_back({spec.id, name(v), "double", runSweep<double>(spec, v, opt.sweepRays, 7)});
            }
        }
        progress.advance();
    }
    progress.finish();
    return rows;
}

std::vector<SpecialRow> specialInputs()
{
    const std::vector<SpecialCase> cases = specialCases();
    std::vector<SpecialRow> rows;
    auto run = [&](auto variant, const char* shape, auto tag) {
        using T = decltype(tag);
        SpecialRow row{shape, name(variant), precisionName<T>(), {}};
        const SweepShape want = std::string(shape) == "sphere" ? SweepShape::Sphere : SweepShape::Triangle;
        for (const SpecialCase& c : cases)
            if (c.shape == want && !passesSpecial<T>(variant, c)) row.failed.push_back(c.name);
        rows.push_back(row);
    };
    for (SphereVariant v : kSphereVariants) { run(v, "sphere", float{}); run(v, "sphere", double{}); }
    for (TriangleVariant v : kTriangleVariants) { run(v, "triangle", float{}); run(v, "triangle", double{}); }
    return rows;
}

void reportStability(const Options& opt, const std::vector<SweepSpec>& specs, const std::vector<StabilityRow>& rows,
                     const std::vector<SpecialRow>& special)
{
    const std::filesystem::path out(opt.out);
    std::map<std::string, const SweepSpec*> byId;
    for (const SweepSpec& s : specs) byId[s.id] = &s;

    // Written only: every step, and the map (printed below, a column per sweep).
    Table steps({{"sweep"}, {"variant"}, {"precision"}, {"magnitude"}, {"rays"}, {"wrong"}, {"max_rel_error"}, {"pass"}});
    Table summary({{"sweep"}, {"title"}, {"unit"}, {"variant"}, {"precision"}, {"holds_up_to"}, {"whole_sweep"}, {"sweep_end"}});
    for (const StabilityRow& r : rows) {
        const SweepSpec& spec = *byId[r.sweep];
        for (std::size_t i = 0; i < r.outcome.steps.size(); ++i) {
            const StepResult& st = r.outcome.steps[i];
            steps.add({written(r.sweep), written(r.variant), written(r.precision), written(format("%.6g", spec.magnitudes[i])),
                       written(std::to_string(st.rays)), written(std::to_string(st.wrong)),
                       written(format("%.6g", st.maxRelError)), written(st.pass() ? "1" : "0")});
        }
        summary.add({written(r.sweep), written("\"" + std::string(spec.title) + "\""), written(spec.unit), written(r.variant),
                     written(r.precision), written(format("%.6g", r.outcome.holdsUpTo)), written(r.outcome.wholeSweep ? "1" : "0"),
                     written(format("%.6g", spec.magnitudes.back()))});
    }
    writeFile(out / "stability.csv", steps.csv());
    writeFile(out / "stability_summary.csv", summary.csv());

    std::printf("\n== Stability map: largest magnitude meeting the tolerance (no wrong hit/miss, rel. error in t <= %g; "
                "%d rays a step) ==\n", kRelTolerance, opt.sweepRays);
    for (SweepShape shape : {SweepShape::Sphere, SweepShape::Triangle}) {
        std::vector<Table::Column> columns{{"", "variant", "%-24s"}};
        for (const SweepSpec& s : specs)
            if (s.shape == shape) columns.push_back({"", std::string(s.id + (shape == SweepShape::Sphere ? 7 : 9)), "%17s"});
        Table map(columns);
        std::map<std::string, std::map<std::string, std::string>> cells;
        std::vector<std::string> order;
        for (const StabilityRow& r : rows) {
            if (byId[r.sweep]->shape != shape) continue;
            const std::string key = r.precision + " " + r.variant;
            if (!cells.count(key)) order.push_back(key);
            cells[key][r.sweep] = magnitude(r.outcome);
        }
        for (const std::string& key : order) {
            std::vector<Cell> row{printed(text(key, "%-24s").text)};
            for (const SweepSpec& s : specs)
                if (s.shape == shape) row.push_back(printed(text(cells[key][s.id], "%17s").text));
            map.add(row);
        }
        map.print();
        std::printf("\n");
    }

    std::printf("== Special inputs that must give no hit (NaN, inf, zero direction, parallel, degenerate) ==\n");
    Table specials({{"shape", "", "%-9s"}, {"variant", "", ""}, {"precision", "", "%-7s"}, {"", "", "%-17s"},
                    {"failed", "", ""}, {"", "", "%s"}});
    for (const SpecialRow& r : special) {
        std::string failed;
        for (const std::string& f : r.failed) failed += (failed.empty() ? "" : "; ") + f;
        specials.add({text(r.shape, "%-9s"), written(r.variant), text(r.precision, "%-7s"), printed(text(r.variant, "%-17s").text),
                      written("\"" + failed + "\""), printed(failed.empty() ? "all give no hit" : "HIT on: " + failed)});
    }
    specials.print();
    writeFile(out / "special.csv", specials.csv());
}

}  // namespace rt::lab
