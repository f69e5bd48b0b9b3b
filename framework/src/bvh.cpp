#include "rt/bvh.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>

namespace rt {

namespace {

constexpr int kBins = 16;
// The surface-area heuristic makes a leaf of at most this many triangles where it finds a split
// not worth it.
constexpr std::uint32_t kMaxLeaf = 4;
// A child of at most this many triangles that would need a node of its own (no slot of its parent
// is left to split it in) is a leaf instead: entering a node for a handful of triangles costs
// more than testing them, and the tree is smaller (a third of the nodes at 1,000,000 triangles).
constexpr std::uint32_t kMaxSmallSubtree = 6;
// The cost of walking into a node, in triangle tests: a node's eight box tests are two or one
// SIMD instructions each, but at a million triangles the node must come from memory. Measured:
// 2 walks faster there than 1, and no slower on the torus knot.
constexpr real kTraversalCost = real(2);
// From this depth of binary splits on, every split halves: the tree is then at most
// kHalvingDepth + 27 levels deep, which bounds the walk's stack.
constexpr int kHalvingDepth = 40;
// Ranges at least this long bin on every thread.
constexpr std::uint32_t kParallelBinning = 1u << 16;

static_assert(kMaxLeaf <= kMaxSmallSubtree && kMaxSmallSubtree <= Bvh::kMaxLeafCount,
              "a leaf's count must fit its child reference");

struct PrimRef {
    vec3 lo;
    std::uint32_t index;
    vec3 hi;
};

vec3 centerOf(const PrimRef& r) { return r.lo * real(0.5) + r.hi * real(0.5); }

inline real area(const Aabb& b)
{
    const real x = std::max(b.hi.x - b.lo.x, real(0)), y = std::max(b.hi.y - b.lo.y, real(0)),
               z = std::max(b.hi.z - b.lo.z, real(0));
    return x * y + y * z + z * x;
}

// The bin of coordinate c; NaN goes to bin 0, so that bad input cannot index out of the bins.
inline int binOf(real c, real lo, real scale, int bins)
{
    real x = (c - lo) * scale;
    x = x > real(0) ? x : real(0);
    x = x < real(bins - 1) ? x : real(bins - 1);
    return int(x);
}

// Runs f(begin, end) over [0, count) in `threads` chunks, the first on the calling thread.
template <class F>
void parallelChunks(std::uint32_t count, int threads, F&& f)
{
    if (threads <= 1 || count < kParallelBinning) {
        f(0u, count);
        return;
    }
    const std::uint32_t chunk = (count + std::uint32_t(threads) - 1) / std::uint32_t(threads);
    std::vector<std::thread> workers;
    std::uint32_t begin = chunk;
    for (; begin < count; begin += chunk) {
        const std::uint32_t end = std::min(count, begin + chunk);
        try {
            workers.emplace_back([&f, begin, end] { f(begin, end); });
        } catch (const std::system_error&) {
            break;  // no more threads: the rest runs here
        }
    }
    f(0u, chunk);
    for (; begin < count; begin += chunk) f(begin, std::min(count, begin + chunk));
    for (std::thread& w : workers) w.join();
}

struct Range {
    std::uint32_t first = 0, count = 0;
    Aabb box;      // of the triangles
    Aabb centers;  // of their boxes' centres
    int depth = 0;
};

// How a range is split: at a bin of the surface-area heuristic, in halves, or not at all.
struct Plan {
    enum class Kind { Leaf, Sah, Halves } kind = Kind::Leaf;
    int axis = 0, bin = 0, bins = kBins;
    real lo = 0, scale = 0;
    Aabb left, right;
};

struct Item {
    Range range;
    bool planned = false;
    Plan plan;

    bool leaf() const { return planned && plan.kind == Plan::Kind::Leaf; }
};

struct Bins {
    Aabb box[3][kBins];
    std::uint32_t count[3][kBins] = {};

    void add(const Bins& o)
    {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < kBins; ++b) {
                box[a][b].grow(o.box[a][b]);
                count[a][b] += o.count[a][b];
            }
    }
};

struct Builder {
    std::vector<PrimRef>& refs;

    // How to split r; with forceSplit, whenever it holds more than one triangle, even where the
    // heuristic would make it a leaf.
    Plan plan(const Range& r, int binThreads, bool forceSplit = false) const
    {
        Plan p;
        if (r.count <= 1) return p;
        if (r.depth >= kHalvingDepth) {
            if (r.count > kMaxLeaf || forceSplit) p.kind = Plan::Kind::Halves;
            return p;
        }
        const Aabb& c = r.centers;
        // Few triangles need few bins: fewer than one per triangle cannot tell more splits apart.
        const int bins = int(std::min<std::uint32_t>(kBins, std::max<std::uint32_t>(r.count, 4)));
        vec3 scale;
        for (int a = 0; a < 3; ++a) {
            const real extent = c.hi[a] - c.lo[a];
            scale[a] = extent > real(0) && std::isfinite(extent) ? real(bins) / extent : real(0);
        }
        auto binRange = [&](std::uint32_t begin, std::uint32_t end, Bins& into) {
            for (std::uint32_t i = r.first + begin; i < r.first + end; ++i) {
                const PrimRef& ref = refs[i];
                const vec3 m = centerOf(ref);
                for (int a = 0; a < 3; ++a) {
                    const int b = binOf(m[a], c.lo[a], scale[a], bins);
                    into.box[a][b].grow(Aabb{ref.lo, ref.hi});
                    ++into.count[a][b];
                }
            }
        };
        Bins binned;
        if (binThreads <= 1 || r.count < kParallelBinning) {
            binRange(0, r.count, binned);
        } else {
            std::vector<Bins> partial(static_cast<std::size_t>(binThreads));
            std::atomic<int> next{0};
            parallelChunks(r.count, binThreads, [&](std::uint32_t begin, std::uint32_t end) {
                binRange(begin, end, partial[std::size_t(next++)]);
            });
            for (int i = 0; i < next; ++i) binned.add(partial[std::size_t(i)]);
        }

        real bestCost = std::numeric_limits<real>::infinity();
        for (int a = 0; a < 3; ++a) {
            if (scale[a] == real(0)) continue;
            real rightArea[kBins];
            std::uint32_t rightCount[kBins];
            Aabb acc;
            std::uint32_t n = 0;
            for (int b = bins - 1; b > 0; --b) {
                acc.grow(binned.box[a][b]);
                n += binned.count[a][b];
                rightArea[b] = area(acc);
                rightCount[b] = n;
            }
            acc = Aabb{};
            n = 0;
            for (int s = 1; s < bins; ++s) {
                acc.grow(binned.box[a][s - 1]);
                n += binned.count[a][s - 1];
                if (n == 0 || rightCount[s] == 0) continue;
                const real cost = area(acc) * real(n) + rightArea[s] * real(rightCount[s]);
                if (cost < bestCost) {
                    bestCost = cost;
                    p.axis = a;
                    p.bin = s;
                }
            }
        }
        if (!(bestCost < std::numeric_limits<real>::infinity())) {
            // Every centre in one bin (identical or coincident triangles): halves, by index.
            if (r.count > kMaxLeaf || forceSplit) p.kind = Plan::Kind::Halves;
            return p;
        }
        const real A = area(r.box);
        if (!forceSplit && r.count <= kMaxLeaf && real(r.count) * A <= kTraversalCost * A + bestCost) return p;
        p.kind = Plan::Kind::Sah;
        p.lo = c.lo[p.axis];
        p.scale = scale[p.axis];
        p.bins = bins;
        for (int b = 0; b < bins; ++b) (b < p.bin ? p.left : p.right).grow(binned.box[p.axis][b]);
        return p;
    }

    void ensurePlan(Item& item, int binThreads) const
    {
        if (!item.planned) {
            item.plan = plan(item.range, binThreads);
            item.planned = true;
        }
    }

    std::pair<Item, Item> split(const Item& item) const
    {
        const Range& r = item.range;
        const Plan& p = item.plan;
        const auto begin = refs.begin() + r.first, end = begin + r.count;
        Item left, right;
        left.range.first = r.first;
        left.range.depth = right.range.depth = r.depth + 1;
        if (p.kind == Plan::Kind::Sah) {
            // Partition, and gather each side's centres on the way.
            auto isLeft = [&](const vec3& m) { return binOf(m[p.axis], p.lo, p.scale, p.bins) < p.bin; };
            auto i = begin, j = end;
            for (;;) {
                for (; i != j; ++i) {
                    const vec3 m = centerOf(*i);
                    if (!isLeft(m)) break;
                    left.range.centers.grow(m);
                }
                for (; i != j; --j) {
                    const vec3 m = centerOf(*(j - 1));
                    if (isLeft(m)) break;
                    right.range.centers.grow(m);
                }
                if (i == j) break;
                std::iter_swap(i, j - 1);
            }
            left.range.count = std::uint32_t(i - begin);
            left.range.box = p.left;
            right.range.box = p.right;
        } else {
            // Halves along the widest spread of centres (or by index where they coincide).
            const vec3 e = r.centers.hi - r.centers.lo;
            int axis = 0;
            if (e.y > e[axis]) axis = 1;
            if (e.z > e[axis]) axis = 2;
            left.range.count = r.count / 2;
            if (e[axis] > real(0))
                std::nth_element(begin, begin + left.range.count, end, [axis](const PrimRef& a, const PrimRef& b) {
                    return centerOf(a)[axis] < centerOf(b)[axis];
                });
            for (auto it = begin; it != end; ++it) {
                Range& side = it - begin < left.range.count ? left.range : right.range;
                side.box.grow(it->lo);
                side.box.grow(it->hi);
                side.centers.grow(centerOf(*it));
            }
        }
        right.range.first = r.first + left.range.count;
        right.range.count = r.count - left.range.count;
        return {left, right};
    }

    struct Job {
        Item item;
        std::uint32_t parent;
        int slot;
        std::vector<Bvh::Node> nodes;
    };

    // Fills node `index` with up to kWidth children of `item`: the child with the largest box is
    // split again until there are kWidth. Once every child is a leaf, slots still free split the
    // largest leaves further: the walk tests a node's eight boxes at once, so smaller leaves in
    // them cost nothing and ask fewer triangles. Children of more than kMaxSmallSubtree triangles
    // and at most jobSize go to `jobs` instead of being built here (when jobs is not null).
    void buildNode(std::vector<Bvh::Node>& nodes, std::uint32_t index, Item item, int binThreads,
                   std::vector<Job>* jobs, std::uint32_t jobSize) const
    {
        ensurePlan(item, binThreads);
        Item items[Bvh::kWidth];
        int n = 1;
        items[0] = item;
        while (n < Bvh::kWidth) {
            int widest = -1;
            real widestArea = -1;
            for (int i = 0; i < n; ++i) {
                if (items[i].leaf()) continue;
                const real a = area(items[i].range.box);
                if (widest < 0 || a > widestArea) { widest = i; widestArea = a; }
            }
            if (widest < 0) {
                for (int i = 0; i < n; ++i) {
                    if (items[i].range.count < 2) continue;
                    const real a = area(items[i].range.box);
                    if (widest < 0 || a > widestArea) { widest = i; widestArea = a; }
                }
                if (widest < 0) break;
                items[widest].plan = plan(items[widest].range, 1, true);
            }
            ensurePlan(items[widest], binThreads);
            if (items[widest].leaf()) continue;
            const auto [l, r] = split(items[widest]);
            items[widest] = l;
            items[n++] = r;
        }
        // The inner children's nodes side by side, then their subtrees: a walk that enters a
        // node often goes on to several of its children.
        std::uint32_t inner[Bvh::kWidth];
        int innerCount = 0;
        for (int i = 0; i < Bvh::kWidth; ++i) {
            Bvh::Node& node = nodes[index];
            if (i >= n) {
                for (int a = 0; a < 3; ++a) {
                    node.bound[a][i] = std::numeric_limits<real>::infinity();
                    node.bound[a + 3][i] = -std::numeric_limits<real>::infinity();
                }
                node.child[i] = Bvh::kLeaf;
                continue;
            }
            const Range& r = items[i].range;
            for (int a = 0; a < 3; ++a) {
                node.bound[a][i] = r.box.lo[a];
                node.bound[a + 3][i] = r.box.hi[a];
            }
            // A child of at most kMaxSmallSubtree triangles is a leaf, as is every one the
            // heuristic made a leaf.
            if (r.count <= kMaxSmallSubtree) {
                node.child[i] = Bvh::kLeaf | r.first << Bvh::kCountBits | r.count;
            } else if (jobs && r.count <= jobSize) {
                node.child[i] = Bvh::kLeaf;  // set when the job's nodes are merged
                jobs->push_back(Job{items[i], index, i, {}});
            } else {
                node.child[i] = std::uint32_t(nodes.size() + std::size_t(innerCount));
                inner[innerCount++] = std::uint32_t(i);
            }
        }
        const auto firstChild = std::uint32_t(nodes.size());
        nodes.resize(nodes.size() + std::size_t(innerCount));
        for (int k = 0; k < innerCount; ++k)
            buildNode(nodes, firstChild + std::uint32_t(k), items[inner[k]], binThreads, jobs, jobSize);
    }
};

}  // namespace

bool Bvh::cpuRunsAvx()
{
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
    // GCC's and Clang's check includes the operating system's saving of the AVX registers.
    static const bool runs = __builtin_cpu_supports("avx");
    return runs;
#else
    return false;
#endif
}

Bvh::Bvh(const std::vector<Triangle>& triangles, int threads) : avx_(cpuRunsAvx())
{
    if (triangles.empty()) return;
    if (triangles.size() > kMaxTriangles)
        throw std::length_error("Bvh: " + std::to_string(triangles.size()) + " triangles, more than the " +
                                std::to_string(kMaxTriangles) + " one tree holds");
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    const auto count = std::uint32_t(triangles.size());

    std::vector<PrimRef> refs(count);
    std::vector<Aabb> partialBounds(static_cast<std::size_t>(threads)), partialCenters(partialBounds);
    std::atomic<int> next{0};
    parallelChunks(count, threads, [&](std::uint32_t begin, std::uint32_t end) {
        const int chunk = next++;
        Aabb& b = partialBounds[std::size_t(chunk)];
        Aabb& c = partialCenters[std::size_t(chunk)];
        for (std::uint32_t i = begin; i < end; ++i) {
            const Triangle& tri = triangles[i];
            PrimRef& r = refs[i];
            r.lo = glm::min(tri.p[0], glm::min(tri.p[1], tri.p[2]));
            r.hi = glm::max(tri.p[0], glm::max(tri.p[1], tri.p[2]));
            r.index = i;
            b.grow(Aabb{r.lo, r.hi});
            c.grow(centerOf(r));
        }
    });
    Range root{0, count, {}, {}, 0};
    for (int i = 0; i < next; ++i) {
        root.box.grow(partialBounds[std::size_t(i)]);
        root.centers.grow(partialCenters[std::size_t(i)]);
    }
    bounds_ = root.box;

    const Builder b{refs};
    Item rootItem;
    rootItem.range = root;
    nodes_.reserve(std::size_t(count) / 8 + 16);
    nodes_.emplace_back();
    if (threads <= 1) {
        b.buildNode(nodes_, 0, rootItem, 1, nullptr, 0);
    } else {
        // The top of the tree here, with binning spread over the threads; then its subtrees, a
        // few per thread, each into nodes of its own, merged at the end.
        std::vector<Builder::Job> jobs;
        const std::uint32_t jobSize = std::max<std::uint32_t>(1024, count / std::uint32_t(8 * threads));
        b.buildNode(nodes_, 0, rootItem, threads, &jobs, jobSize);
        std::sort(jobs.begin(), jobs.end(), [](const Builder::Job& x, const Builder::Job& y) {
            return x.item.range.count > y.item.range.count;
        });
        std::atomic<std::size_t> nextJob{0};
        std::exception_ptr failure;
        std::atomic<bool> failed{false};
        auto work = [&] {
            try {
                for (std::size_t j; !failed && (j = nextJob++) < jobs.size();) {
                    Builder::Job& job = jobs[j];
                    job.nodes.emplace_back();
                    b.buildNode(job.nodes, 0, job.item, 1, nullptr, 0);
                }
            } catch (...) {
                if (!failed.exchange(true)) failure = std::current_exception();
            }
        };
        std::vector<std::thread> workers;
        for (int t = 1; t < threads; ++t) {
            try {
                workers.emplace_back(work);
            } catch (const std::system_error&) {
                break;
            }
        }
        work();
        for (std::thread& w : workers) w.join();
        if (failure) std::rethrow_exception(failure);

        std::size_t total = nodes_.size();
        for (const Builder::Job& job : jobs) total += job.nodes.size();
        nodes_.reserve(total);
        for (const Builder::Job& job : jobs) {
            const auto offset = std::uint32_t(nodes_.size());
            for (Node node : job.nodes) {
                for (std::uint32_t& c : node.child)
                    if (!isLeaf(c)) c += offset;
                nodes_.push_back(node);
            }
            nodes_[job.parent].child[job.slot] = offset;
        }
    }
    nodes_.shrink_to_fit();

    order_.resize(count);
    for (std::uint32_t i = 0; i < count; ++i) order_[i] = refs[i].index;
}

std::vector<std::uint32_t> Bvh::renumberInLeafOrder()
{
    std::vector<std::uint32_t> old = order_;
    for (std::uint32_t i = 0; i < order_.size(); ++i) order_[i] = i;
    inLeafOrder_ = true;
    return old;
}

}  // namespace rt
