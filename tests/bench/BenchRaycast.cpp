// voxtree-bench-raycast: rays per second of Voxtree's hierarchical DDA
// (Raycaster::castLocal on an OctreeSnapshot) against OpenVDB (a voxel DDA
// with a ValueAccessor, and tools::VolumeRayIntersector with a voxel DDA
// inside each leaf span it reports) and OctoMap (OcTree::castRay), on the
// same rays in one binary. Not a CTest test; run it by hand.
//
// Workloads, in one 1024^3 grid (voxel (x, y, z) covers [x, x + 1) per axis
// in every system): the foundation issue's
// - shell: voxels whose centre lies at 399.5 <= d < 400.5 from the grid
//   centre (512, 512, 512): with u = 2x + 1 - 1024 (v, w likewise),
//   799^2 <= u^2 + v^2 + w^2 < 801^2; 2,008,464 voxels;
// - random: 1,000,000 distinct voxels, the low 30 bits of successive draws
//   of std::mt19937_64 seeded 0x766f7874726565 ("voxtree"), x in bits 0-9,
//   y 10-19, z 20-29, repeats dropped.
// Rays (the same 200,000 for every system, fixed seed): origin uniform in
// the grid, direction uniform on the sphere, and a length of
// - 32 voxels ("short", mostly misses on the shell), or
// - up to where the ray leaves the grid ("grid").
// Every system reports the fraction of rays that hit (counter hit_fraction):
// they must agree (up to rays through exact edges, which random rays do not
// meet), or the comparison is void.
//
// Counters: items_per_second = rays per CPU second of one core (the
// benchmarks are single-threaded); hit_fraction; for voxtree also
// nodes_per_ray (empty cells skipped + the voxel hit) and the snapshot's
// bytes, its ray index's bytes and the tree's (benchmark snapshot/<workload>).
//
// Voxtree runs three ways: "voxtree" is the snapshot path one ray at a time
// (Raycaster::castLocal on an OctreeSnapshot: its 64-tree ray index),
// "voxtree-batch" the same rays in one Raycaster::castMany call (the walks of
// a few rays interleaved so their cache misses overlap; the same hits),
// "voxtree-live" the live-tree path (castLocal on the Octree itself,
// Octree::probe: the editor's picking).
// OctoMap walks voxel by voxel, so on whole-grid rays it runs only the first
// kOctomapGridRays rays, and "voxtree-octomap-rays" and
// "voxtree-batch-octomap-rays" run Voxtree's snapshot paths on those same
// rays for the ratio.
//
// After the runs the binary prints a side-by-side table: rays per CPU second
// of each system (the median over --benchmark_repetitions), Voxtree's ratio
// to OpenVDB's fastest method and to OctoMap (of the batch path, the
// single-ray path's in parentheses), and MET / MISS against issue 4's goals
// (at least 3x OpenVDB's fastest and 20x OctoMap on the same rays).

#include <voxtree/Octree.h>
#include <voxtree/Raycaster.h>

#include <benchmark/benchmark.h>

#ifdef VOXTREE_BENCH_HAVE_OPENVDB
#include <openvdb/math/DDA.h>
#include <openvdb/math/Ray.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/RayIntersector.h>
#endif
#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
#include <octomap/OcTree.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

namespace {

using namespace voxtree;

constexpr int kLevels = 10;
constexpr std::int64_t kSide = std::int64_t{1} << kLevels;
constexpr std::size_t kRays = 200'000;
constexpr std::size_t kOctomapGridRays = 10'000;
constexpr std::uint64_t kRaySeed = 20261214;

struct Voxel {
    std::uint32_t x, y, z;
};

std::vector<Voxel> makeShell()
{
    constexpr std::int64_t lo = 799 * 799, hi = 801 * 801;
    const auto twice = [](std::int64_t i) { return 2 * i + 1 - kSide; };
    std::vector<Voxel> out;
    for (std::int64_t z = 0; z < kSide; ++z)
        for (std::int64_t y = 0; y < kSide; ++y) {
            const std::int64_t s = twice(y) * twice(y) + twice(z) * twice(z);
            if (s >= hi)
                continue;
            for (std::int64_t x = 0; x < kSide; ++x) {
                const std::int64_t q = twice(x) * twice(x) + s;
                if (q >= lo && q < hi)
                    out.push_back({std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)});
            }
        }
    return out;
}

std::vector<Voxel> makeRandom()
{
    std::mt19937_64 rng(0x766f7874726565ull);
    std::vector<std::uint64_t> seen(std::size_t{1} << (3 * kLevels - 6), 0);
    std::vector<Voxel> out;
    while (out.size() < 1'000'000) {
        const auto p = std::uint32_t(rng() & ((std::uint64_t{1} << (3 * kLevels)) - 1));
        std::uint64_t& word = seen[p >> 6];
        if (word & (std::uint64_t{1} << (p & 63u)))
            continue;
        word |= std::uint64_t{1} << (p & 63u);
        out.push_back({p & 1023u, (p >> 10) & 1023u, (p >> 20) & 1023u});
    }
    return out;
}

struct Ray {
    glm::dvec3 origin, direction; ///< unit direction
    double length;                ///< voxels
};

/// Distance from o (inside the grid) along unit d to where it leaves the grid.
double gridExit(glm::dvec3 o, glm::dvec3 d)
{
    double t = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] > 0)
            t = std::min(t, (double(kSide) - o[a]) / d[a]);
        else if (d[a] < 0)
            t = std::min(t, -o[a] / d[a]);
    }
    return t;
}

std::vector<Ray> makeRays(bool shortRays)
{
    std::mt19937_64 rng(kRaySeed);
    std::uniform_real_distribution<double> pos(0.0, double(kSide));
    std::normal_distribution<double> g;
    std::vector<Ray> rays;
    rays.reserve(kRays);
    while (rays.size() < kRays) {
        const glm::dvec3 o{pos(rng), pos(rng), pos(rng)};
        glm::dvec3 d{g(rng), g(rng), g(rng)};
        const double n = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
        if (n < 1e-9)
            continue;
        d /= n;
        rays.push_back({o, d, shortRays ? 32.0 : gridExit(o, d)});
    }
    return rays;
}

enum class WorkloadId { Shell, Random };

struct Workload {
    std::vector<Voxel> voxels;
    std::unique_ptr<Octree> tree;
    std::unique_ptr<OctreeSnapshot> snapshot;
    double snapshotSeconds = 0;
};

double cpuSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

Workload& workload(WorkloadId id)
{
    static std::unique_ptr<Workload> cache[2];
    auto& w = cache[int(id)];
    if (!w) {
        w = std::make_unique<Workload>();
        w->voxels = id == WorkloadId::Shell ? makeShell() : makeRandom();
        w->tree = std::make_unique<Octree>(kLevels);
        Octree::Cursor c;
        for (const Voxel& v : w->voxels)
            w->tree->setSolid(c, v.x, v.y, v.z, true);
        const double t0 = cpuSeconds();
        w->snapshot = std::make_unique<OctreeSnapshot>(*w->tree);
        w->snapshotSeconds = cpuSeconds() - t0;
    }
    return *w;
}

const std::vector<Ray>& rays(bool shortRays)
{
    static std::vector<Ray> cache[2];
    auto& r = cache[shortRays ? 1 : 0];
    if (r.empty())
        r = makeRays(shortRays);
    return r;
}

const char* workloadName(WorkloadId id)
{
    return id == WorkloadId::Shell ? "shell" : "random";
}

void finish(benchmark::State& state, std::uint64_t hits, std::size_t n)
{
    state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(n));
    state.counters["hit_fraction"] = double(hits) / double(state.iterations() * n);
}

// ------------------------------------------------------------------ voxtree

void benchVoxtree(benchmark::State& state, WorkloadId id, bool shortRays, std::size_t count)
{
    const Workload& w = workload(id);
    const std::vector<Ray>& all = rays(shortRays);
    const std::size_t n = std::min(count, all.size());
    std::vector<LocalRay> prepared;
    prepared.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
        prepared.emplace_back(all[i].origin, all[i].direction);
    std::uint64_t hits = 0, nodes = 0;
    for (auto _ : state) {
        OctreeSnapshot::Cursor cursor;
        for (std::size_t i = 0; i < n; ++i) {
            std::uint64_t steps = 0;
            const auto h = Raycaster::castLocal(*w.snapshot, prepared[i], all[i].length, cursor, &steps);
            hits += h.has_value();
            nodes += steps;
        }
    }
    finish(state, hits, n);
    state.counters["nodes_per_ray"] = double(nodes) / double(state.iterations() * n);
}

void benchVoxtreeBatch(benchmark::State& state, WorkloadId id, bool shortRays, std::size_t count)
{
    // The same rays through Raycaster::castMany (interleaved walks), in one call.
    const Workload& w = workload(id);
    const std::vector<Ray>& all = rays(shortRays);
    const std::size_t n = std::min(count, all.size());
    std::vector<LocalRay> prepared;
    std::vector<double> lengths;
    prepared.reserve(n);
    lengths.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
        prepared.emplace_back(all[i].origin, all[i].direction);
        lengths.push_back(all[i].length);
    }
    std::vector<std::optional<LocalRayHit>> out(n);
    std::uint64_t hits = 0, nodes = 0;
    for (auto _ : state) {
        std::uint64_t steps = 0;
        Raycaster::castMany(*w.snapshot, prepared, lengths, out, &steps);
        for (const auto& h : out)
            hits += h.has_value();
        nodes += steps;
    }
    finish(state, hits, n);
    state.counters["nodes_per_ray"] = double(nodes) / double(state.iterations() * n);
}

void benchVoxtreeLive(benchmark::State& state, WorkloadId id, bool shortRays)
{
    // The live-tree path: no snapshot, Octree::probe per step.
    const Workload& w = workload(id);
    const std::vector<Ray>& rs = rays(shortRays);
    std::vector<LocalRay> prepared;
    prepared.reserve(rs.size());
    for (const Ray& r : rs)
        prepared.emplace_back(r.origin, r.direction);
    std::uint64_t hits = 0, nodes = 0;
    for (auto _ : state) {
        Octree::Cursor cursor;
        for (std::size_t i = 0; i < rs.size(); ++i) {
            std::uint64_t steps = 0;
            hits += Raycaster::castLocal(*w.tree, prepared[i], rs[i].length, cursor, &steps).has_value();
            nodes += steps;
        }
    }
    finish(state, hits, rs.size());
    state.counters["nodes_per_ray"] = double(nodes) / double(state.iterations() * rs.size());
}

void benchVoxtreeWithSetup(benchmark::State& state, WorkloadId id, bool shortRays)
{
    // The same, with the LocalRay built (validated, normalised) per ray.
    const Workload& w = workload(id);
    const std::vector<Ray>& rs = rays(shortRays);
    std::uint64_t hits = 0;
    for (auto _ : state) {
        OctreeSnapshot::Cursor cursor;
        for (const Ray& r : rs)
            hits += Raycaster::castLocal(*w.snapshot, LocalRay(r.origin, r.direction), r.length, cursor).has_value();
    }
    finish(state, hits, rs.size());
}

void benchSnapshot(benchmark::State& state, WorkloadId id)
{
    const Workload& w = workload(id);
    for (auto _ : state) {
        OctreeSnapshot s(*w.tree);
        benchmark::DoNotOptimize(s.bytes());
    }
    state.counters["snapshot_bytes"] = double(w.snapshot->bytes());
    state.counters["ray_index_bytes"] = double(w.snapshot->wideBytes());
    state.counters["tree_bytes"] = double(w.tree->bytes());
}

#ifdef VOXTREE_BENCH_HAVE_OPENVDB
// ------------------------------------------------------------------ OpenVDB

using VdbRay = openvdb::math::Ray<double>;

openvdb::MaskGrid::Ptr vdbGrid(WorkloadId id)
{
    static openvdb::MaskGrid::Ptr cache[2];
    auto& g = cache[int(id)];
    if (!g) {
        openvdb::initialize();
        g = openvdb::MaskGrid::create();
        auto acc = g->getAccessor();
        for (const Voxel& v : workload(id).voxels)
            acc.setValueOn(openvdb::Coord(int(v.x), int(v.y), int(v.z)));
    }
    return g;
}

VdbRay vdbRay(const Ray& r)
{
    return VdbRay(openvdb::Vec3d(r.origin.x, r.origin.y, r.origin.z),
                  openvdb::Vec3d(r.direction.x, r.direction.y, r.direction.z), 0.0, r.length);
}

void benchVdbDda(benchmark::State& state, WorkloadId id, bool shortRays)
{
    const openvdb::MaskGrid::Ptr grid = vdbGrid(id);
    const std::vector<Ray>& rs = rays(shortRays);
    std::uint64_t hits = 0;
    for (auto _ : state) {
        auto acc = grid->getConstAccessor();
        for (const Ray& r : rs) {
            const VdbRay ray = vdbRay(r);
            openvdb::math::DDA<VdbRay, 0> dda(ray);
            do {
                if (acc.isValueOn(dda.voxel())) {
                    ++hits;
                    break;
                }
            } while (dda.step());
        }
    }
    finish(state, hits, rs.size());
}

void benchVdbIntersector(benchmark::State& state, WorkloadId id, bool shortRays)
{
    const openvdb::MaskGrid::Ptr grid = vdbGrid(id);
    const std::vector<Ray>& rs = rays(shortRays);
    // Spans at leaf (8^3) resolution, then a voxel DDA inside each.
    openvdb::tools::VolumeRayIntersector<openvdb::MaskGrid, 0, VdbRay> inter(*grid);
    std::uint64_t hits = 0;
    for (auto _ : state) {
        auto acc = grid->getConstAccessor();
        for (const Ray& r : rs) {
            const VdbRay ray = vdbRay(r);
            if (!inter.setIndexRay(ray))
                continue;
            double t0 = 0, t1 = 0;
            bool hit = false;
            while (!hit && inter.march(t0, t1)) {
                openvdb::math::DDA<VdbRay, 0> dda(ray, std::max(t0, 0.0), std::min(t1, r.length));
                do {
                    if (acc.isValueOn(dda.voxel())) {
                        hit = true;
                        break;
                    }
                } while (dda.step());
            }
            hits += hit;
        }
    }
    finish(state, hits, rs.size());
}
#endif

#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
// ------------------------------------------------------------------ OctoMap

octomap::OcTree& octo(WorkloadId id)
{
    static std::unique_ptr<octomap::OcTree> cache[2];
    auto& t = cache[int(id)];
    if (!t) {
        t = std::make_unique<octomap::OcTree>(1.0);
        for (const Voxel& v : workload(id).voxels)
            t->updateNode(octomap::OcTreeKey(v.x + 32768, v.y + 32768, v.z + 32768), true, false);
    }
    return *t;
}

void benchOctomap(benchmark::State& state, WorkloadId id, bool shortRays, std::size_t count)
{
    const octomap::OcTree& tree = octo(id);
    const std::vector<Ray>& all = rays(shortRays);
    const std::vector<Ray> rs(all.begin(), all.begin() + std::ptrdiff_t(std::min(count, all.size())));
    std::uint64_t hits = 0;
    for (auto _ : state) {
        for (const Ray& r : rs) {
            octomap::point3d end;
            // Unknown space is free here (nothing else is stored).
            hits += tree.castRay(octomap::point3d(float(r.origin.x), float(r.origin.y), float(r.origin.z)),
                                 octomap::point3d(float(r.direction.x), float(r.direction.y), float(r.direction.z)),
                                 end, true, r.length);
        }
    }
    finish(state, hits, rs.size());
}
#endif

void registerAll()
{
    for (WorkloadId id : {WorkloadId::Shell, WorkloadId::Random}) {
        const std::string w = workloadName(id);
        benchmark::RegisterBenchmark(("snapshot/" + w).c_str(), benchSnapshot, id)->Iterations(3);
        for (bool shortRays : {true, false}) {
            const std::string base = w + "/" + (shortRays ? "short" : "grid") + "/";
            benchmark::RegisterBenchmark((base + "voxtree").c_str(), benchVoxtree, id, shortRays, kRays)->Iterations(5);
            benchmark::RegisterBenchmark((base + "voxtree-batch").c_str(), benchVoxtreeBatch, id, shortRays, kRays)
                ->Iterations(5);
            benchmark::RegisterBenchmark((base + "voxtree-with-setup").c_str(), benchVoxtreeWithSetup, id, shortRays)
                ->Iterations(3);
            benchmark::RegisterBenchmark((base + "voxtree-live").c_str(), benchVoxtreeLive, id, shortRays)
                ->Iterations(1);
#ifdef VOXTREE_BENCH_HAVE_OPENVDB
            benchmark::RegisterBenchmark((base + "openvdb-dda").c_str(), benchVdbDda, id, shortRays)->Iterations(1);
            benchmark::RegisterBenchmark((base + "openvdb-intersector").c_str(), benchVdbIntersector, id, shortRays)
                ->Iterations(1);
#endif
#ifdef VOXTREE_BENCH_HAVE_OCTOMAP
            // OctoMap walks voxel by voxel: on whole-grid rays, only the first
            // kOctomapGridRays rays, and Voxtree again on exactly those.
            const std::size_t n = shortRays ? kRays : kOctomapGridRays;
            benchmark::RegisterBenchmark((base + "octomap").c_str(), benchOctomap, id, shortRays, n)->Iterations(1);
            if (!shortRays) {
                benchmark::RegisterBenchmark((base + "voxtree-octomap-rays").c_str(), benchVoxtree, id, shortRays, n)
                    ->Iterations(20);
                benchmark::RegisterBenchmark((base + "voxtree-batch-octomap-rays").c_str(), benchVoxtreeBatch, id,
                                             shortRays, n)
                    ->Iterations(20);
            }
#endif
        }
    }
}

/// Keeps every run's rays per CPU second (by benchmark name) for the table.
class TableReporter : public benchmark::ConsoleReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override
    {
        for (const Run& r : runs) {
            if (r.run_type != Run::RT_Iteration || r.error_occurred || r.cpu_accumulated_time <= 0)
                continue;
            const auto it = r.counters.find("items_per_second");
            if (it != r.counters.end())
                mRates[r.run_name.function_name].push_back(double(it->second));
        }
        ConsoleReporter::ReportRuns(runs);
    }
    /// Median rays per second of a benchmark, or 0 when it did not run.
    double rate(const std::string& name) const
    {
        const auto it = mRates.find(name);
        if (it == mRates.end() || it->second.empty())
            return 0;
        std::vector<double> v = it->second;
        std::sort(v.begin(), v.end());
        const std::size_t n = v.size();
        return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    }
    std::size_t repetitions(const std::string& name) const
    {
        const auto it = mRates.find(name);
        return it == mRates.end() ? 0 : it->second.size();
    }

private:
    std::map<std::string, std::vector<double>> mRates;
};

std::string millions(double rate)
{
    if (rate <= 0)
        return "-";
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", rate / 1e6);
    return b;
}

void printTable(const TableReporter& rep)
{
    std::printf("\nRays per CPU second (millions, median of %zu repetitions), one core:\n\n",
                rep.repetitions("shell/short/voxtree"));
    std::printf(
        "| workload | rays | voxtree | voxtree-batch | voxtree-live | openvdb-dda | openvdb-intersector | octomap | "
        "voxtree-batch on octomap's rays | vs OpenVDB's fastest | vs OctoMap |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
    std::vector<std::string> verdicts;
    for (const char* w : {"shell", "random"})
        for (const char* len : {"short", "grid"}) {
            const std::string base = std::string(w) + "/" + len + "/";
            const double vox = rep.rate(base + "voxtree"), batch = rep.rate(base + "voxtree-batch");
            const double live = rep.rate(base + "voxtree-live");
            const double dda = rep.rate(base + "openvdb-dda"), inter = rep.rate(base + "openvdb-intersector");
            const double octo = rep.rate(base + "octomap");
            const bool shortRays = std::string(len) == "short";
            const double voxOcto = shortRays ? vox : rep.rate(base + "voxtree-octomap-rays");
            const double batchOcto = shortRays ? batch : rep.rate(base + "voxtree-batch-octomap-rays");
            const double vdb = std::max(dda, inter);
            // The ratios use the batch (castMany) figure, the single-ray
            // (castLocal) one in parentheses.
            char vdbRatio[48] = "-", octoRatio[48] = "-";
            if (batch > 0 && vox > 0 && vdb > 0)
                std::snprintf(vdbRatio, sizeof vdbRatio, "%.2fx (%.2fx)", batch / vdb, vox / vdb);
            if (batchOcto > 0 && voxOcto > 0 && octo > 0)
                std::snprintf(octoRatio, sizeof octoRatio, "%.1fx (%.1fx)", batchOcto / octo, voxOcto / octo);
            std::printf("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", w,
                        shortRays ? "32 voxels" : "whole grid", millions(vox).c_str(), millions(batch).c_str(),
                        millions(live).c_str(), millions(dda).c_str(), millions(inter).c_str(), millions(octo).c_str(),
                        shortRays ? "(same)" : millions(batchOcto).c_str(), vdbRatio, octoRatio);
            const std::string what = std::string(w) + ", " + (shortRays ? "32-voxel rays" : "whole-grid rays");
            if (batch > 0 && vdb > 0)
                verdicts.push_back(std::string(batch >= 3 * vdb ? "MET " : "MISS") + "  " + what + ": " + vdbRatio +
                                   " OpenVDB's fastest (goal 3x; batch, single ray in parentheses)");
            if (batchOcto > 0 && octo > 0)
                verdicts.push_back(std::string(batchOcto >= 20 * octo ? "MET " : "MISS") + "  " + what + ": " +
                                   octoRatio + " OctoMap (goal 20x; batch, single ray in parentheses)");
        }
    std::printf("\n");
    for (const std::string& v : verdicts)
        std::printf("%s\n", v.c_str());
}

} // namespace

int main(int argc, char** argv)
{
    registerAll();
    benchmark::Initialize(&argc, argv);
    TableReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    printTable(reporter);
    benchmark::Shutdown();
    return 0;
}
