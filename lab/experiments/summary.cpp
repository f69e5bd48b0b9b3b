// summary.csv: one row per variant and precision, the numbers the plots and the docs use, from
// the random rays, the stability map, the special inputs and the cracks.
#include "experiment.hpp"
#include "table.hpp"

namespace rt::lab {

void reportSummary(const Options& opt, const std::vector<AccuracyRow>& acc, const std::vector<SweepSpec>& specs,
                   const std::vector<StabilityRow>& stab, const std::vector<SpecialRow>& special,
                   const std::vector<CrackRow>& crackRows)
{
    std::vector<Table::Column> columns{{"shape"},         {"variant"},       {"precision"},   {"wrong_fraction"},
                                       {"p99_rel_error"}, {"max_rel_error"}, {"ns_per_test"}, {"special_failures"},
                                       {"cracks"}};
    for (const SweepSpec& s : specs) columns.push_back({s.id});
    Table table(columns);
    for (const AccuracyRow& a : acc) {
        long failures = 0, crackCount = 0;
        for (const SpecialRow& s : special)
            if (s.variant == a.variant && s.precision == a.precision) failures = long(s.failed.size());
        for (const CrackRow& c : crackRows)
            if (c.variant == a.variant && c.precision == a.precision) crackCount += c.result.cracks;
        std::vector<Cell> row{written(a.shape),
                              written(a.variant),
                              written(a.precision),
                              written(format("%.6g", double(a.wrong) / double(a.rays))),
                              written(format("%.6g", a.p99Rel)),
                              written(format("%.6g", a.maxRel)),
                              written(format("%.4g", a.nsPerTest)),
                              written(std::to_string(failures)),
                              written(a.shape == "triangle" ? std::to_string(crackCount) : "")};
        for (const SweepSpec& s : specs) {
            std::string holds;
            for (const StabilityRow& r : stab)
                if (r.sweep == s.id && r.variant == a.variant && r.precision == a.precision) holds += format("%.6g", r.outcome.holdsUpTo);
            row.push_back(written(holds));
        }
        table.add(row);
    }
    writeFile(std::filesystem::path(opt.out) / "summary.csv", table.csv());
}

}  // namespace rt::lab
