// voxtree-bench-octree: point edits, queries, iteration and memory of the
// Octree against a dense bitset and, when built with them, OpenVDB and
// OctoMap. Not a CTest test; run it by hand (tests/bench/run-octree-bench.sh
// prints a side-by-side table).
//
// Workloads, all inside one 1024^3 grid (voxel indices 0..1023 per axis) and
// inserted in the same order into every system:
// - random: 1,000,000 distinct voxels. Each draw of std::mt19937_64 seeded
//   with kRandomSeed gives one voxel from its low 30 bits (x = bits 0-9,
//   y = bits 10-19, z = bits 20-29); repeats are dropped, first-draw order
//   is kept. (The engine's output is fixed by the standard, so this is the
//   same set and order with every standard library.)
// - block: the dense 128^3 block [100, 227] per axis, in scan order (x
//   fastest, then y, then z). 100 is a multiple of 4 but not of 8, so the
//   block is not aligned to octree nodes above the 4^3 bricks: its faces cut
//   through 17^3 - 15^3 = 1538 level-3 nodes.
// - block-aligned: the same 128^3 block at [128, 255], aligned to one
//   level-7 node, i.e. the case where a collapsing tree can store the whole
//   block as one bit.
// - shell: a sphere shell of radius 400 around the grid centre (512, 512,
//   512), in scan order. Voxel (x, y, z), whose centre is at (x + .5, y + .5,
//   z + .5), belongs to it when the distance d from its centre to the grid
//   centre satisfies 399.5 <= d < 400.5; in integers, with u = 2x + 1 - 1024
//   (and v, w likewise), 799^2 <= u^2 + v^2 + w^2 < 801^2. That is 2,008,464
//   voxels.
//
// Systems:
// - voxtree: Octree(10); setSolid(cursor, ..) / isSolid(cursor, ..) with one
//   Octree::Cursor per pass, forEachVoxel to iterate.
// - bitset: std::vector<std::uint64_t> of 2^30 bits (128 MiB), bit index
//   x + 1024 y + 1024^2 z; iteration scans the words with countr_zero.
// - openvdb: openvdb::MaskGrid through one ValueAccessor per pass
//   (setValueOn / isValueOn / setValueOff), iteration with cbeginValueOn
//   (tiles expanded voxel by voxel). setValueOff never frees leaf nodes and
//   nothing is pruned during the timed passes; the insert benchmark also
//   reports the size after tools::prune as pruned_bytes_per_voxel.
// - octomap: octomap::OcTree with resolution 1 (depth 16, so keys are
//   index + 32768); insert is updateNode(key, true, lazy_eval = false), which
//   prunes eagerly; query is search(key) + isNodeOccupied; iteration is the
//   leaf iterator with pruned leaves expanded voxel by voxel. No clear (see
//   OctoMapSystem::kNoClear).
//
// Benchmarks, named <workload>/<op>/<system>:
// - insert: every voxel into an empty structure (building the empty
//   structure and destroying the previous one are not timed). Also reports
//   bytes_per_voxel (voxtree: bytes(); bitset: 128 MiB; openvdb:
//   memUsage(); octomap: memoryUsage()) of the final structure, and for
//   voxtree capacity_bytes_per_voxel (capacityBytes(): the blocks handed
//   out, bytes() plus their slack) and reserved_bytes_per_voxel
//   (reservedBytes(): the pools' whole storage and the node table).
// - query: every inserted voxel, in insert order; every answer must be true.
// - iterate: every solid voxel once; the count and the sum of the packed
//   indices must match the workload.
// - clear: every voxel removed one by one in insert order (rebuilding the
//   full structure before each pass is not timed); the result must be empty.
//   Not measured for octomap: its deleteNode aborts (see OctoMapSystem).
// - insert-batch (voxtree only): the same voxels in the same order through
//   one Octree::setSolid(std::span<const voxtree::Index3>) call into an
//   empty tree; converting the packed voxels to Index3 is timed too. Also
//   reports bytes_per_voxel, which must equal insert's.
// - pooled (voxtree only, random and shell): query passes, alternating, on
//   a freshly built tree and on one that first had 90% of its voxels deleted
//   (every one whose position in the insert order is not a multiple of 10)
//   and reinserted in insert order, both alive in the same process. Reports
//   fresh_ns_per_voxel and churned_ns_per_voxel (CPU time of each tree's
//   fastest pass: the two are compared with each other, and interference
//   from other work on the machine only ever adds time) and their ratio,
//   and both trees' bytes, capacity bytes and reserved bytes. pooled queries in insert order;
//   pooled-shuffled in another fixed random order, which takes away the
//   advantage a tree gets when its nodes were allocated in query order.
// - latency (machine only, random and shell): not a system but the cost
//   of one cache miss at this workload's size on this machine, so that the
//   per-voxel figures can be read against it in the same run: a chase of
//   dependent loads, one per 64-byte line, in one random cycle (Sattolo)
//   through a buffer of voxtree's capacityBytes() for the workload, with the
//   node pools' allocator (huge pages). Reports time_per_load (CPU seconds per
//   load) and buffer_bytes. A per-voxel insert that misses the caches once on its
//   critical path cannot beat that figure, however few instructions it runs.
//
// Counter time_per_voxel is CPU seconds per voxel (the console prints it
// with an SI prefix, e.g. 2.5ns). Each benchmark runs a fixed small number of
// iterations; use --benchmark_repetitions for spread.

#include <voxtree/Octree.h>

#include <benchmark/benchmark.h>

#ifdef VOXTREE_BENCH_HAVE_OPENVDB
#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#endif
#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
#include <octomap/OcTree.h>
#endif

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace {

constexpr int kLevels = 10;
constexpr std::uint32_t kSide = 1u << kLevels; // voxels per axis
constexpr std::uint32_t kAxisMask = kSide - 1;
constexpr std::uint64_t kRandomSeed = 0x766f7874726565ull; // "voxtree"
constexpr std::size_t kRandomCount = 1'000'000;

// A voxel is stored packed as x | y << 10 | z << 20 (4 bytes, so streaming
// the workload costs every system the same and little).
constexpr std::uint32_t pack(std::uint32_t x, std::uint32_t y, std::uint32_t z)
{
    return x | (y << kLevels) | (z << (2 * kLevels));
}
constexpr std::uint32_t unpackX(std::uint32_t p)
{
    return p & kAxisMask;
}
constexpr std::uint32_t unpackY(std::uint32_t p)
{
    return (p >> kLevels) & kAxisMask;
}
constexpr std::uint32_t unpackZ(std::uint32_t p)
{
    return (p >> (2 * kLevels)) & kAxisMask;
}

using Voxels = std::span<const std::uint32_t>;

// ---------------------------------------------------------------- workloads

enum class WorkloadId { Random, Block, BlockAligned, Shell };

struct Workload {
    std::vector<std::uint32_t> voxels; ///< packed, in insert order
    std::uint64_t checksum = 0;        ///< sum of the packed voxels
};

std::vector<std::uint32_t> makeRandom()
{
    std::mt19937_64 rng(kRandomSeed);
    std::vector<std::uint64_t> seen(std::size_t{1} << (3 * kLevels - 6), 0); // one bit per grid voxel
    std::vector<std::uint32_t> out;
    out.reserve(kRandomCount);
    while (out.size() < kRandomCount) {
        const auto p = std::uint32_t(rng() & ((std::uint64_t{1} << (3 * kLevels)) - 1));
        std::uint64_t& word = seen[p >> 6];
        const std::uint64_t bit = std::uint64_t{1} << (p & 63u);
        if (word & bit)
            continue;
        word |= bit;
        out.push_back(p);
    }
    return out;
}

std::vector<std::uint32_t> makeBlock(std::uint32_t origin)
{
    constexpr std::uint32_t n = 128;
    std::vector<std::uint32_t> out;
    out.reserve(std::size_t{n} * n * n);
    for (std::uint32_t z = origin; z < origin + n; ++z)
        for (std::uint32_t y = origin; y < origin + n; ++y)
            for (std::uint32_t x = origin; x < origin + n; ++x)
                out.push_back(pack(x, y, z));
    return out;
}

std::vector<std::uint32_t> makeShell()
{
    // Twice the offset of a voxel centre from the grid centre, per axis.
    constexpr auto twice = [](std::int64_t i) { return 2 * i + 1 - std::int64_t{kSide}; };
    constexpr std::int64_t lo = 799 * 799, hi = 801 * 801; // (2 * 399.5)^2, (2 * 400.5)^2
    std::vector<std::uint32_t> out;
    for (std::int64_t z = 0; z < kSide; ++z) {
        for (std::int64_t y = 0; y < kSide; ++y) {
            const std::int64_t s = twice(y) * twice(y) + twice(z) * twice(z);
            if (s >= hi)
                continue;
            // |u| lies in [sqrt(lo - s), sqrt(hi - s)); u = 2x - 1023. The
            // double bounds only pick candidates (with a margin); the test
            // below is exact.
            const double uMax = std::sqrt(double(hi - s));
            const double uMin = s >= lo ? 0.0 : std::sqrt(double(lo - s));
            std::int64_t next = 0; // first x not yet considered, keeps scan order and no repeats
            const auto scan = [&](double xFrom, double xTo) {
                const auto from = std::max(next, std::int64_t(std::floor(xFrom)) - 1);
                const auto to = std::min(std::int64_t{kSide} - 1, std::int64_t(std::ceil(xTo)) + 1);
                for (std::int64_t x = from; x <= to; ++x) {
                    const std::int64_t q = twice(x) * twice(x) + s;
                    if (q >= lo && q < hi)
                        out.push_back(pack(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)));
                }
                next = std::max(next, to + 1);
            };
            scan((1023.0 - uMax) / 2.0, (1023.0 - uMin) / 2.0);
            scan((1023.0 + uMin) / 2.0, (1023.0 + uMax) / 2.0);
        }
    }
    return out;
}

const Workload& workload(WorkloadId id)
{
    static std::array<std::unique_ptr<Workload>, 4> cache;
    auto& slot = cache[std::size_t(id)];
    if (!slot) {
        slot = std::make_unique<Workload>();
        switch (id) {
        case WorkloadId::Random:
            slot->voxels = makeRandom();
            break;
        case WorkloadId::Block:
            slot->voxels = makeBlock(100);
            break;
        case WorkloadId::BlockAligned:
            slot->voxels = makeBlock(128);
            break;
        case WorkloadId::Shell:
            slot->voxels = makeShell();
            break;
        }
        for (const std::uint32_t p : slot->voxels)
            slot->checksum += p;
    }
    return *slot;
}

const char* workloadName(WorkloadId id)
{
    switch (id) {
    case WorkloadId::Random:
        return "random";
    case WorkloadId::Block:
        return "block";
    case WorkloadId::BlockAligned:
        return "block-aligned";
    case WorkloadId::Shell:
        return "shell";
    }
    return "?";
}

/// What an iteration pass saw: how many voxels, and the sum of their packed indices.
struct Visit {
    std::uint64_t count = 0;
    std::uint64_t checksum = 0;
    void add(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        ++count;
        checksum += pack(x, y, z);
    }
};

void setMemoryCounters(benchmark::State& state, std::size_t voxels, double bytes, const char* prefix = "")
{
    const std::string p(prefix);
    state.counters[p + "bytes_per_voxel"] = bytes / double(voxels);
    state.counters[p + "bytes"] = benchmark::Counter(bytes, benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
}

// ------------------------------------------------------------------ systems
// Each system is default-constructed empty and has insertAll, queryAll
// (returns how many answers were true), eraseAll, iterate, empty and
// memoryCounters. Each pass uses its own cursor / accessor.

struct VoxtreeSystem {
    static constexpr const char* kName = "voxtree";
    voxtree::Octree tree{kLevels};

    void insertAll(Voxels v)
    {
        voxtree::Octree::Cursor c;
        for (const std::uint32_t p : v)
            tree.setSolid(c, unpackX(p), unpackY(p), unpackZ(p), true);
    }
    std::uint64_t queryAll(Voxels v) const
    {
        voxtree::Octree::Cursor c;
        std::uint64_t hits = 0;
        for (const std::uint32_t p : v)
            hits += tree.isSolid(c, unpackX(p), unpackY(p), unpackZ(p));
        return hits;
    }
    void eraseAll(Voxels v)
    {
        voxtree::Octree::Cursor c;
        for (const std::uint32_t p : v)
            tree.setSolid(c, unpackX(p), unpackY(p), unpackZ(p), false);
    }
    Visit iterate() const
    {
        Visit visit;
        tree.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
            visit.add(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
        });
        return visit;
    }
    bool empty() const { return tree.empty() && tree.solidVoxelCount() == 0; }
    std::size_t bytes() const { return tree.bytes(); }
    void memoryCounters(benchmark::State& state, std::size_t voxels)
    {
        setMemoryCounters(state, voxels, double(tree.bytes()));
        state.counters["capacity_bytes_per_voxel"] = double(tree.capacityBytes()) / double(voxels);
        state.counters["reserved_bytes_per_voxel"] = double(tree.reservedBytes()) / double(voxels);
    }
};

struct BitsetSystem {
    static constexpr const char* kName = "bitset";
    static constexpr std::size_t kWords = std::size_t{1} << (3 * kLevels - 6);
    std::vector<std::uint64_t> words = std::vector<std::uint64_t>(kWords); // zeroed: every page touched here

    static std::size_t index(std::uint32_t x, std::uint32_t y, std::uint32_t z)
    {
        return std::size_t{x} + std::size_t{kSide} * (std::size_t{y} + std::size_t{kSide} * std::size_t{z});
    }
    void insertAll(Voxels v)
    {
        std::uint64_t* w = words.data();
        for (const std::uint32_t p : v) {
            const std::size_t i = index(unpackX(p), unpackY(p), unpackZ(p));
            w[i >> 6] |= std::uint64_t{1} << (i & 63u);
        }
    }
    std::uint64_t queryAll(Voxels v) const
    {
        const std::uint64_t* w = words.data();
        std::uint64_t hits = 0;
        for (const std::uint32_t p : v) {
            const std::size_t i = index(unpackX(p), unpackY(p), unpackZ(p));
            hits += (w[i >> 6] >> (i & 63u)) & 1u;
        }
        return hits;
    }
    void eraseAll(Voxels v)
    {
        std::uint64_t* w = words.data();
        for (const std::uint32_t p : v) {
            const std::size_t i = index(unpackX(p), unpackY(p), unpackZ(p));
            w[i >> 6] &= ~(std::uint64_t{1} << (i & 63u));
        }
    }
    Visit iterate() const
    {
        Visit visit;
        for (std::size_t i = 0; i < kWords; ++i) {
            for (std::uint64_t w = words[i]; w != 0; w &= w - 1) {
                const std::size_t bit = (i << 6) | unsigned(std::countr_zero(w));
                visit.add(std::uint32_t(bit & kAxisMask), std::uint32_t((bit >> kLevels) & kAxisMask),
                          std::uint32_t(bit >> (2 * kLevels)));
            }
        }
        return visit;
    }
    bool empty() const
    {
        return std::all_of(words.begin(), words.end(), [](std::uint64_t w) { return w == 0; });
    }
    std::size_t bytes() const { return kWords * sizeof(std::uint64_t); }
    void memoryCounters(benchmark::State& state, std::size_t voxels)
    {
        setMemoryCounters(state, voxels, double(bytes()));
    }
};

#ifdef VOXTREE_BENCH_HAVE_OPENVDB
struct OpenVdbSystem {
    static constexpr const char* kName = "openvdb";
    openvdb::MaskGrid grid;

    static openvdb::Coord coord(std::uint32_t p)
    {
        return openvdb::Coord(int(unpackX(p)), int(unpackY(p)), int(unpackZ(p)));
    }
    void insertAll(Voxels v)
    {
        auto acc = grid.getAccessor();
        for (const std::uint32_t p : v)
            acc.setValueOn(coord(p));
    }
    std::uint64_t queryAll(Voxels v) const
    {
        auto acc = grid.getConstAccessor();
        std::uint64_t hits = 0;
        for (const std::uint32_t p : v)
            hits += acc.isValueOn(coord(p));
        return hits;
    }
    void eraseAll(Voxels v)
    {
        auto acc = grid.getAccessor();
        for (const std::uint32_t p : v)
            acc.setValueOff(coord(p));
    }
    Visit iterate() const
    {
        Visit visit;
        for (auto it = grid.cbeginValueOn(); it; ++it) {
            if (it.isVoxelValue()) {
                const openvdb::Coord c = it.getCoord();
                visit.add(std::uint32_t(c.x()), std::uint32_t(c.y()), std::uint32_t(c.z()));
                continue;
            }
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            for (int z = box.min().z(); z <= box.max().z(); ++z)
                for (int y = box.min().y(); y <= box.max().y(); ++y)
                    for (int x = box.min().x(); x <= box.max().x(); ++x)
                        visit.add(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
        }
        return visit;
    }
    bool empty() const { return grid.activeVoxelCount() == 0; }
    std::size_t bytes() const { return std::size_t(grid.memUsage()); }
    void memoryCounters(benchmark::State& state, std::size_t voxels)
    {
        setMemoryCounters(state, voxels, double(grid.memUsage()));
        openvdb::tools::prune(grid.tree(), false, /*threaded=*/false);
        state.counters["pruned_bytes_per_voxel"] = double(grid.memUsage()) / double(voxels);
    }
};
#endif

#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
struct OctoMapSystem {
    static constexpr const char* kName = "octomap";
    static constexpr unsigned kDepth = 16;        // OctoMap's fixed tree depth
    static constexpr unsigned kKeyOrigin = 32768; // key of coordinate 0 at resolution 1
    octomap::OcTree tree{1.0};

    static octomap::OcTreeKey key(std::uint32_t p)
    {
        return octomap::OcTreeKey(octomap::key_type(unpackX(p) + kKeyOrigin),
                                  octomap::key_type(unpackY(p) + kKeyOrigin),
                                  octomap::key_type(unpackZ(p) + kKeyOrigin));
    }
    void insertAll(Voxels v)
    {
        for (const std::uint32_t p : v)
            tree.updateNode(key(p), true, /*lazy_eval=*/false);
    }
    std::uint64_t queryAll(Voxels v) const
    {
        std::uint64_t hits = 0;
        for (const std::uint32_t p : v) {
            const octomap::OcTreeNode* node = tree.search(key(p));
            hits += node != nullptr && tree.isNodeOccupied(node);
        }
        return hits;
    }
    Visit iterate() const
    {
        Visit visit;
        for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
            if (!tree.isNodeOccupied(*it))
                continue;
            // Iterator keys are node centres: a node of side s > 1 starts s/2 below.
            const unsigned side = 1u << (kDepth - it.getDepth());
            const octomap::OcTreeKey k = it.getKey();
            const unsigned x0 = k[0] - (side >> 1) - kKeyOrigin;
            const unsigned y0 = k[1] - (side >> 1) - kKeyOrigin;
            const unsigned z0 = k[2] - (side >> 1) - kKeyOrigin;
            for (unsigned z = z0; z < z0 + side; ++z)
                for (unsigned y = y0; y < y0 + side; ++y)
                    for (unsigned x = x0; x < x0 + side; ++x)
                        visit.add(x, y, z);
        }
        return visit;
    }
    // No eraseAll: deleteNode(key) is OctoMap's way to remove a voxel, but in
    // 1.9.7 it deletes a node that lost its last child without freeing the
    // node's child array, which trips assert(children == NULL) in
    // ~OcTreeDataNode (Debian's liboctomap keeps asserts on, so the process
    // aborts; an NDEBUG build leaks 64 bytes instead). OctoMap issues #283 /
    // #287, fix proposed in the unmerged PR #288.
    static constexpr const char* kNoClear =
        "not measured: OctoMap 1.9.7 deleteNode aborts on assert(children == NULL) once a node loses its last "
        "child (OctoMap issue #287)";
    std::size_t bytes() const { return tree.memoryUsage(); }
    void memoryCounters(benchmark::State& state, std::size_t voxels)
    {
        setMemoryCounters(state, voxels, double(tree.memoryUsage()));
    }
};
#endif

// --------------------------------------------------------------- benchmarks

void setTimePerVoxel(benchmark::State& state, std::size_t voxels)
{
    // Rate per iteration, inverted: CPU seconds per voxel.
    state.counters["time_per_voxel"] =
        benchmark::Counter(double(voxels), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["voxels"] = double(voxels);
}

template <class Sys> void benchInsert(benchmark::State& state, WorkloadId id)
{
    const Workload& w = workload(id);
    std::unique_ptr<Sys> sys;
    for (auto _ : state) {
        state.PauseTiming();
        sys.reset();
        sys = std::make_unique<Sys>();
        state.ResumeTiming();
        sys->insertAll(w.voxels);
        benchmark::ClobberMemory();
    }
    setTimePerVoxel(state, w.voxels.size());
    sys->memoryCounters(state, w.voxels.size());
}

template <class Sys> void benchQuery(benchmark::State& state, WorkloadId id)
{
    const Workload& w = workload(id);
    Sys sys;
    sys.insertAll(w.voxels);
    for (auto _ : state) {
        const std::uint64_t hits = sys.queryAll(w.voxels);
        benchmark::DoNotOptimize(hits);
        if (hits != w.voxels.size()) {
            state.SkipWithError(("only " + std::to_string(hits) + " of " + std::to_string(w.voxels.size()) +
                                 " inserted voxels answered solid")
                                    .c_str());
            break;
        }
    }
    setTimePerVoxel(state, w.voxels.size());
}

template <class Sys> void benchIterate(benchmark::State& state, WorkloadId id)
{
    const Workload& w = workload(id);
    Sys sys;
    sys.insertAll(w.voxels);
    for (auto _ : state) {
        const Visit v = sys.iterate();
        benchmark::DoNotOptimize(v);
        if (v.count != w.voxels.size() || v.checksum != w.checksum) {
            state.SkipWithError(("iteration visited " + std::to_string(v.count) + " voxels (checksum " +
                                 std::to_string(v.checksum) + "), expected " + std::to_string(w.voxels.size()) +
                                 " (checksum " + std::to_string(w.checksum) + ")")
                                    .c_str());
            break;
        }
    }
    setTimePerVoxel(state, w.voxels.size());
}

template <class Sys> void benchClear(benchmark::State& state, WorkloadId id)
{
    if constexpr (requires { Sys::kNoClear; }) {
        state.SkipWithError(Sys::kNoClear);
        for (auto _ : state) {
        }
    } else {
        const Workload& w = workload(id);
        std::unique_ptr<Sys> sys;
        for (auto _ : state) {
            state.PauseTiming();
            sys.reset();
            sys = std::make_unique<Sys>();
            sys->insertAll(w.voxels);
            state.ResumeTiming();
            sys->eraseAll(w.voxels);
            benchmark::ClobberMemory();
            state.PauseTiming();
            const bool ok = sys->empty();
            state.ResumeTiming();
            if (!ok) {
                state.SkipWithError("voxels remain after removing every inserted voxel");
                break;
            }
        }
        setTimePerVoxel(state, w.voxels.size());
        if (sys)
            state.counters["bytes_after_clear"] =
                benchmark::Counter(double(sys->bytes()), benchmark::Counter::kDefaults, benchmark::Counter::kIs1024);
    }
}

void benchInsertBatch(benchmark::State& state, WorkloadId id)
{
    const Workload& w = workload(id);
    std::unique_ptr<VoxtreeSystem> sys;
    for (auto _ : state) {
        state.PauseTiming();
        sys.reset();
        sys = std::make_unique<VoxtreeSystem>();
        state.ResumeTiming();
        std::vector<voxtree::Index3> voxels;
        voxels.reserve(w.voxels.size());
        for (const std::uint32_t p : w.voxels)
            voxels.push_back({unpackX(p), unpackY(p), unpackZ(p)});
        sys->tree.setSolid(voxels);
        benchmark::ClobberMemory();
    }
    if (sys->tree.solidVoxelCount() != w.voxels.size()) {
        state.SkipWithError("the batch insert did not set every voxel");
        return;
    }
    setTimePerVoxel(state, w.voxels.size());
    sys->memoryCounters(state, w.voxels.size());
}

/// CPU time of the calling thread, in seconds.
double threadCpuSeconds()
{
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

/// The workload's voxels in another fixed pseudo-random order (Fisher-Yates
/// written out, so that the order does not depend on the standard library).
std::vector<std::uint32_t> shuffled(std::vector<std::uint32_t> v)
{
    std::mt19937_64 rng(kRandomSeed + 1);
    for (std::size_t i = v.size(); i > 1; --i)
        std::swap(v[i - 1], v[std::size_t(rng() % i)]);
    return v;
}

void benchPooled(benchmark::State& state, WorkloadId id, bool shuffleQueries)
{
    const Workload& w = workload(id);
    const std::vector<std::uint32_t> queries = shuffleQueries ? shuffled(w.voxels) : w.voxels;
    VoxtreeSystem fresh;
    fresh.insertAll(w.voxels);
    VoxtreeSystem churned;
    churned.insertAll(w.voxels);
    {
        voxtree::Octree::Cursor c;
        for (std::size_t i = 0; i < w.voxels.size(); ++i)
            if (i % 10 != 0)
                churned.tree.setSolid(c, unpackX(w.voxels[i]), unpackY(w.voxels[i]), unpackZ(w.voxels[i]), false);
        for (std::size_t i = 0; i < w.voxels.size(); ++i)
            if (i % 10 != 0)
                churned.tree.setSolid(c, unpackX(w.voxels[i]), unpackY(w.voxels[i]), unpackZ(w.voxels[i]), true);
    }
    if (churned.tree.solidVoxelCount() != w.voxels.size() || !(churned.tree == fresh.tree)) {
        state.SkipWithError("the churned tree does not hold the same voxels as the fresh one");
        return;
    }
    // Alternate which tree goes first, so that drifting load on a shared
    // machine and cache warmth hit both alike.
    double best[2] = {1e30, 1e30}; // fastest pass per tree: interference on a shared machine only adds time
    std::uint64_t pass = 0;
    bool failed = false;
    for (auto _ : state) {
        for (int k = 0; k < 2 && !failed; ++k) {
            const int which = int((pass + std::uint64_t(k)) & 1u);
            const double t0 = threadCpuSeconds();
            const std::uint64_t hits = (which == 0 ? fresh : churned).queryAll(queries);
            best[which] = std::min(best[which], threadCpuSeconds() - t0);
            benchmark::DoNotOptimize(hits);
            if (hits != w.voxels.size()) {
                state.SkipWithError("an inserted voxel answered empty");
                failed = true;
            }
        }
        if (failed)
            break;
        ++pass;
    }
    if (failed)
        return;
    const double perVoxel = 1e9 / double(w.voxels.size());
    state.counters["fresh_ns_per_voxel"] = best[0] * perVoxel;
    state.counters["churned_ns_per_voxel"] = best[1] * perVoxel;
    state.counters["churned_over_fresh"] = best[1] / best[0];
    const double n = double(w.voxels.size());
    state.counters["fresh_bytes_per_voxel"] = double(fresh.tree.bytes()) / n;
    state.counters["churned_bytes_per_voxel"] = double(churned.tree.bytes()) / n;
    state.counters["fresh_capacity_bytes_per_voxel"] = double(fresh.tree.capacityBytes()) / n;
    state.counters["churned_capacity_bytes_per_voxel"] = double(churned.tree.capacityBytes()) / n;
    state.counters["fresh_reserved_bytes_per_voxel"] = double(fresh.tree.reservedBytes()) / n;
    state.counters["churned_reserved_bytes_per_voxel"] = double(churned.tree.reservedBytes()) / n;
    state.counters["voxels"] = n;
}

void benchLatency(benchmark::State& state, WorkloadId id)
{
    // The buffer has the size of voxtree's tree of this workload: the
    // working set a point edit's descent reaches into.
    VoxtreeSystem sys;
    sys.insertAll(workload(id).voxels);
    constexpr std::size_t kLineWords = 64 / sizeof(std::uint64_t);
    const std::size_t lines = std::max<std::size_t>(sys.tree.capacityBytes() / 64, 2);
    std::vector<std::uint64_t, voxtree::PoolAllocator<std::uint64_t>> words(lines * kLineWords);
    // One cycle through every line (Sattolo's algorithm, written out): the
    // chase never settles into a short loop the caches could hold.
    std::vector<std::uint32_t> order(lines);
    for (std::size_t i = 0; i < lines; ++i)
        order[i] = std::uint32_t(i);
    std::mt19937_64 rng(kRandomSeed + 2);
    for (std::size_t i = lines - 1; i > 0; --i)
        std::swap(order[i], order[std::size_t(rng() % i)]);
    for (std::size_t i = 0; i < lines; ++i)
        words[std::size_t(order[i]) * kLineWords] = std::uint64_t(order[(i + 1) % lines]) * kLineWords;
    constexpr std::size_t kSteps = std::size_t{1} << 21;
    std::uint64_t at = 0;
    for (std::size_t i = 0; i < lines; ++i) // touch every line once, untimed: page faults are not latency
        at = words[at];
    for (auto _ : state) {
        for (std::size_t i = 0; i < kSteps; ++i)
            at = words[at];
        benchmark::DoNotOptimize(at);
    }
    // Rate per iteration, inverted: CPU seconds per load (as time_per_voxel).
    state.counters["time_per_load"] =
        benchmark::Counter(double(kSteps), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
    state.counters["buffer_bytes"] = double(lines * 64);
}

/// Iterations per benchmark: enough to average a little, few enough to
/// keep the binary to a couple of minutes. OctoMap needs ~1-2 us per random
/// voxel, so it gets fewer.
template <class Sys> int iterationsFor(WorkloadId id)
{
#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
    if constexpr (std::is_same_v<Sys, OctoMapSystem>)
        return id == WorkloadId::Random ? 1 : 2;
#endif
    (void)id;
    return 3;
}

template <class Sys> void registerOp(const char* op, void (*fn)(benchmark::State&, WorkloadId), WorkloadId id)
{
    const std::string name = std::string(workloadName(id)) + "/" + op + "/" + Sys::kName;
    benchmark::RegisterBenchmark(name.c_str(), fn, id)
        ->Iterations(iterationsFor<Sys>(id))
        ->Unit(benchmark::kMillisecond);
}

template <class... Systems> void registerAll()
{
    constexpr WorkloadId kWorkloads[] = {WorkloadId::Random, WorkloadId::Block, WorkloadId::BlockAligned,
                                         WorkloadId::Shell};
    for (const WorkloadId id : kWorkloads) {
        (registerOp<Systems>("insert", &benchInsert<Systems>, id), ...);
        (registerOp<Systems>("query", &benchQuery<Systems>, id), ...);
        (registerOp<Systems>("iterate", &benchIterate<Systems>, id), ...);
        (registerOp<Systems>("clear", &benchClear<Systems>, id), ...);
    }
    for (const WorkloadId id : kWorkloads) {
        const std::string name = std::string(workloadName(id)) + "/insert-batch/" + VoxtreeSystem::kName;
        benchmark::RegisterBenchmark(name.c_str(), benchInsertBatch, id)->Iterations(3)->Unit(benchmark::kMillisecond);
    }
    for (const WorkloadId id : {WorkloadId::Random, WorkloadId::Shell}) {
        const std::string name = std::string(workloadName(id)) + "/latency/machine";
        benchmark::RegisterBenchmark(name.c_str(), benchLatency, id)->Iterations(3)->Unit(benchmark::kMillisecond);
    }
    for (const WorkloadId id : {WorkloadId::Random, WorkloadId::Shell}) {
        for (const bool shuffle : {false, true}) {
            const std::string name =
                std::string(workloadName(id)) + (shuffle ? "/pooled-shuffled/" : "/pooled/") + VoxtreeSystem::kName;
            benchmark::RegisterBenchmark(name.c_str(), benchPooled, id, shuffle)
                ->Iterations(6)
                ->Unit(benchmark::kMillisecond);
        }
    }
}

} // namespace

int main(int argc, char** argv)
{
#ifdef VOXTREE_BENCH_HAVE_OPENVDB
    openvdb::initialize();
    const std::string vdbInfo = std::string("yes (") + openvdb::getLibraryAbiVersionString() + ")";
#else
    const std::string vdbInfo = "no (not found, or disabled, when configuring)";
#endif
#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
    const std::string octoInfo = "yes (" VOXTREE_BENCH_OCTOMAP_VERSION ")";
#else
    const std::string octoInfo = "no (not found, or disabled, when configuring)";
#endif
    benchmark::AddCustomContext("voxtree_bench_openvdb", vdbInfo);
    benchmark::AddCustomContext("voxtree_bench_octomap", octoInfo);
    // stderr, so that --benchmark_format=json on stdout stays valid JSON.
    std::fprintf(stderr, "voxtree-bench-octree: systems voxtree, bitset; OpenVDB: %s; OctoMap: %s\n", vdbInfo.c_str(),
                 octoInfo.c_str());

    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    registerAll<BitsetSystem, VoxtreeSystem
#ifdef VOXTREE_BENCH_HAVE_OPENVDB
                ,
                OpenVdbSystem
#endif
#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
                ,
                OctoMapSystem
#endif
                >();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
