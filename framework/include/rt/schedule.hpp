#pragma once
// Row-band scheduling: the image is cut into bands of rows that worker threads take in turn.
#include <functional>

namespace rt {

struct BandOptions {
    int threads = 0;     // 0: every hardware thread
    int bandHeight = 8;  // rows per band
};

// Calls work(rowBegin, rowEnd) for every band of [0, height), spread over the threads, and
// onBandDone(rowBegin, rowEnd) after each band (from the thread that rendered it, so it must be
// thread-safe). Returns when every band is done. An exception thrown by work stops the
// remaining bands and is rethrown here.
void forEachBand(int height, const BandOptions& options, const std::function<void(int, int)>& work,
                 const std::function<void(int, int)>& onBandDone = {});

int hardwareThreads();

}  // namespace rt
