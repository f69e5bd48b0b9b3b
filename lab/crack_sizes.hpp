#pragma once
// Cracks by triangle size: the crack sweep of stability.hpp repeated for quads 1, 5 and 25 units
// across, in float. A triangle's rounding in float is relative to its offset from the origin, and
// the tests' tolerances (the area sum's 1.001) are relative to its size, so the onset of cracks
// follows offset / size, not the offset alone.
#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "stability.hpp"

namespace rt::lab {

inline const std::vector<double> kCrackSizes{1, 5, 25};
inline const std::vector<double> kCrackSizeOffsets{1e3, 3e3, 1e4, 3e4, 1e5, 3e5, 1e6};

struct CrackSizeRow {
    double size, offset;
    std::string variant;
    EdgeResult result;
};

inline std::vector<CrackSizeRow> crackSizes(int rays)
{
    std::vector<CrackSizeRow> rows;
    for (double size : kCrackSizes)
        for (double offset : kCrackSizeOffsets) {
            const std::vector<EdgeCase> cases = edgeCases(offset, rays, 11, size);
            for (TriangleVariant v : kTriangleVariants) rows.push_back({size, offset, name(v), evaluateEdges<float>(v, cases)});
        }
    return rows;
}

// Prints the table (per cent of the shared-edge rays that crack) and returns crack_sizes.csv.
inline std::string reportCrackSizes(const std::vector<CrackSizeRow>& rows, int rays)
{
    std::printf("\n== Cracks by triangle size, float: per cent of %d shared-edge rays that hit neither triangle ==\n", rays);
    std::printf("%-17s %5s", "variant", "size");
    for (double o : kCrackSizeOffsets) std::printf(" %8g", o);
    std::printf("\n");
    std::map<std::pair<std::string, double>, std::map<double, double>> cells;
    std::vector<std::pair<std::string, double>> order;
    std::ostringstream csv;
    csv << "size,offset,offset_over_size,variant,precision,rays,cracks,double_hits,oracle_misses\n";
    for (const CrackSizeRow& r : rows) {
        const auto key = std::make_pair(r.variant, r.size);
        if (!cells.count(key)) order.push_back(key);
        cells[key][r.offset] = 100.0 * double(r.result.cracks) / double(r.result.rays);
        csv << r.size << ',' << r.offset << ',' << r.offset / r.size << ',' << r.variant << ",float," << r.result.rays
            << ',' << r.result.cracks << ',' << r.result.doubleHits << ',' << r.result.oracleMisses << '\n';
    }
    std::sort(order.begin(), order.end());
    for (const auto& key : order) {
        std::printf("%-17s %5g", key.first.c_str(), key.second);
        for (double o : kCrackSizeOffsets) std::printf(" %7.2f%%", cells[key][o]);
        std::printf("\n");
    }
    return csv.str();
}

}  // namespace rt::lab
