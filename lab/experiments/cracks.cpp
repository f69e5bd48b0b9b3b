// 3. Cracks and double hits at shared edges, by offset from the origin, and by triangle size.
#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>

#include "experiment.hpp"
#include "rt/progress.hpp"
#include "table.hpp"

namespace rt::lab {

namespace {

const std::vector<double> kCrackOffsets{1, 10, 100, 1e3, 1e4, 1e5, 1e6, 1e7};

// The quads' sizes and their offsets from the origin in the crack-by-size table.
const std::vector<double> kCrackSizes{1, 5, 25};
const std::vector<double> kCrackSizeOffsets{1e3, 3e3, 1e4, 3e4, 1e5, 3e5, 1e6};

}  // namespace

std::vector<CrackRow> cracks(const Options& opt)
{
    std::vector<CrackRow> rows;
    Progress progress("cracks", long(kCrackOffsets.size()));
    for (double offset : kCrackOffsets) {
        const std::vector<EdgeCase> cases = edgeCases(offset, opt.edgeRays, 11);
        for (TriangleVariant v : kTriangleVariants) {
            rows.push_back({offset, name(v), "float", evaluateEdges<float>(v, cases)});
            rows.push_back({offset, name(v), "double", evaluateEdges<double>(v, cases)});
        }
        progress.advance();
    }
    progress.finish();
    return rows;
}

std::vector<CrackSizeRow> crackSizes(int rays)
{
    std::vector<CrackSizeRow> rows;
    for (double size : kCrackSizes)
        for (double offset : kCrackSizeOffsets) {
            const std::vector<EdgeCase> cases = edgeCases(offset, rays, 11, size);
            for (TriangleVariant v : kTriangleVariants) rows.push_back({size, offset, name(v), evaluateEdges<float>(v, cases)});
        }
    return rows;
}

void reportCracks(const Options& opt, const std::vector<CrackRow>& rows)
{
    std::printf("\n== Cracks (hit neither triangle at a shared edge) / double hits, of %d rays, by offset ==\n", opt.edgeRays);
    // Printed with a column per offset; written a row per offset.
    std::vector<Table::Column> columns{{"", "variant", "%-24s"}};
    for (double o : kCrackOffsets) columns.push_back({"", format("%g", o), "%13s"});
    Table table(columns);
    Table csv({{"offset"}, {"variant"}, {"precision"}, {"rays"}, {"cracks"}, {"double_hits"}, {"oracle_misses"}});
    std::map<std::string, std::map<double, std::string>> cells;
    std::vector<std::string> order;
    for (const CrackRow& r : rows) {
        const std::string key = r.precision + " " + r.variant;
        if (!cells.count(key)) order.push_back(key);
        cells[key][r.offset] = std::to_string(r.result.cracks) + "/" + std::to_string(r.result.doubleHits);
        csv.add({written(format("%g", r.offset)), written(r.variant), written(r.precision), written(std::to_string(r.result.rays)),
                 written(std::to_string(r.result.cracks)), written(std::to_string(r.result.doubleHits)),
                 written(std::to_string(r.result.oracleMisses))});
    }
    for (const std::string& key : order) {
        std::vector<Cell> row{printed(text(key, "%-24s").text)};
        for (double o : kCrackOffsets) row.push_back(printed(text(cells[key][o], "%13s").text));
        table.add(row);
    }
    table.print();
    writeFile(std::filesystem::path(opt.out) / "cracks.csv", csv.csv());
}

// Per cent of the shared-edge rays that crack, a column per offset; crack_sizes.csv a row per cell.
void reportCrackSizes(const Options& opt, const std::vector<CrackSizeRow>& rows)
{
    std::printf("\n== Cracks by triangle size, float: per cent of %d shared-edge rays that hit neither triangle ==\n",
                opt.edgeRays);
    std::vector<Table::Column> columns{{"", "variant", "%-17s"}, {"", "size", "%5s"}};
    for (double o : kCrackSizeOffsets) columns.push_back({"", format("%g", o), "%8s"});
    Table table(columns);
    Table csv({{"size"}, {"offset"}, {"offset_over_size"}, {"variant"}, {"precision"}, {"rays"}, {"cracks"},
               {"double_hits"}, {"oracle_misses"}});
    std::map<std::pair<std::string, double>, std::map<double, double>> cells;
    std::vector<std::pair<std::string, double>> order;
    // The CSV's numbers as a stream writes them (six significant digits).
    auto streamed = [](double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    };
    for (const CrackSizeRow& r : rows) {
        const auto key = std::make_pair(r.variant, r.size);
        if (!cells.count(key)) order.push_back(key);
        cells[key][r.offset] = 100.0 * double(r.result.cracks) / double(r.result.rays);
        csv.add({written(streamed(r.size)), written(streamed(r.offset)), written(streamed(r.offset / r.size)),
                 written(r.variant), written("float"), written(std::to_string(r.result.rays)),
                 written(std::to_string(r.result.cracks)), written(std::to_string(r.result.doubleHits)),
                 written(std::to_string(r.result.oracleMisses))});
    }
    std::sort(order.begin(), order.end());
    for (const auto& key : order) {
        std::vector<Cell> row{printed(text(key.first, "%-17s").text), printed(format("%5g", key.second))};
        for (double o : kCrackSizeOffsets) row.push_back(printed(format("%7.2f%%", cells[key][o])));
        table.add(row);
    }
    table.print();
    writeFile(std::filesystem::path(opt.out) / "crack_sizes.csv", csv.csv());
}

}  // namespace rt::lab
