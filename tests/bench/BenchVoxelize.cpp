// Voxelization speed, side by side in one binary (never run by CTest):
// - Voxtree's Voxelizer (conservative, thin, solid; 1 and 2 threads),
// - the plain baseline: one thread, every voxel of each triangle's bounding
//   box through the same separating-axis test, into a dense bit array,
// - OpenVDB's meshToLevelSet at the same voxel size (when built with it).
// Meshes: the Stanford bunny (resources/meshes/bunny.obj, 3.7k triangles) at
// resolution 512 across its longest side, and an 82k-triangle icosphere at
// 404 voxels across. Before timing, each mesh's conservative result is
// checked voxel for voxel against the plain loop ("identical" counter).
#include <voxtree/MeshImporter.h>
#include <voxtree/TriangleVoxelTest.h>
#include <voxtree/Voxelizer.h>

#include <benchmark/benchmark.h>

#include "Icosphere.h"

#ifdef VOXTREE_BENCH_HAVE_OPENVDB
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#endif

#include <glm/geometric.hpp>

#include <array>
#include <cfloat>
#include <cmath>
#include <stdexcept>

using namespace voxtree;
using voxtree::testing::icosphere;

namespace {

struct Case {
    TriangleMesh mesh;
    int resolution;
};

const Case& bunny()
{
    static const Case c{MeshImporter::read(VOXTREE_BUNNY_OBJ), 512};
    return c;
}

const Case& sphere()
{
    static const Case c{icosphere(6, 1.0), 404};
    return c;
}

const Case& pick(int which)
{
    return which == 0 ? bunny() : sphere();
}

/// The plain loop: every voxel of every triangle's bounding box, one
/// thread, marking a dense bit array over the frame the Voxelizer picks.
struct Plain {
    std::int64_t n[3] = {0, 0, 0};
    std::vector<std::uint64_t> bits;
    std::uint64_t count = 0;

    void run(const TriangleMesh& mesh, const Voxelizer::Estimate& e)
    {
        const double s = e.frame.voxelSize();
        const glm::dvec3 o = e.frame.originWorld();
        std::vector<glm::dvec3> local(mesh.vertices().size());
        glm::dvec3 top(0.0);
        // Local voxel units as the Voxelizer defines them: a coordinate
        // within 4 ulps of a voxel plane is put on it (see Coord.h).
        const Index3 og = e.frame.origin();
        const std::int64_t oi[3] = {og.x, og.y, og.z};
        for (std::size_t i = 0; i < local.size(); ++i) {
            for (int k = 0; k < 3; ++k) {
                const double p = mesh.vertices()[i][k], q = p / s, r = std::nearbyint(q);
                local[i][k] = std::abs(q - r) <= 4.0 * DBL_EPSILON * std::max(1.0, std::abs(q))
                                  ? double(std::int64_t(r) - oi[k])
                                  : (p - o[k]) / s;
            }
            top = glm::max(top, local[i]);
        }
        for (int k = 0; k < 3; ++k)
            n[k] = std::min<std::int64_t>(std::int64_t(top[k]) + 2, std::int64_t(1) << e.levels);
        bits.assign(std::size_t(n[0] * n[1] * n[2] / 64 + 1), 0);
        for (const auto& tri : mesh.triangles()) {
            const TriangleVoxelTest t(local[tri[0]], local[tri[1]], local[tri[2]]);
            std::int64_t lo[3], hi[3];
            for (int k = 0; k < 3; ++k) {
                const double a = std::min({t.vertex(0)[k], t.vertex(1)[k], t.vertex(2)[k]});
                const double b = std::max({t.vertex(0)[k], t.vertex(1)[k], t.vertex(2)[k]});
                lo[k] = std::max<std::int64_t>(std::int64_t(std::ceil(a)) - 1, 0);
                hi[k] = std::min<std::int64_t>(std::int64_t(std::floor(b)), n[k] - 1);
            }
            for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
                for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
                    for (std::int64_t x = lo[0]; x <= hi[0]; ++x)
                        if (t.overlapsBox({double(x) + 0.5, double(y) + 0.5, double(z) + 0.5})) {
                            const std::uint64_t i = std::uint64_t((z * n[1] + y) * n[0] + x);
                            bits[i >> 6] |= std::uint64_t{1} << (i & 63);
                        }
        }
        count = 0;
        for (std::uint64_t w : bits)
            count += std::uint64_t(__builtin_popcountll(w));
    }
    bool has(std::int64_t x, std::int64_t y, std::int64_t z) const
    {
        if (x >= n[0] || y >= n[1] || z >= n[2])
            return false;
        const std::uint64_t i = std::uint64_t((z * n[1] + y) * n[0] + x);
        return (bits[i >> 6] >> (i & 63)) & 1u;
    }
};

Voxelizer::Options options(const Case& c, Voxelizer::Mode mode, unsigned threads)
{
    Voxelizer::Options o;
    o.mode = mode;
    o.resolution = c.resolution;
    o.threads = threads;
    return o;
}

/// 1 when Voxelizer's conservative voxels equal the plain loop's.
double identical(const Case& c)
{
    const auto o = options(c, Voxelizer::Mode::Conservative, 2);
    const Voxelizer::Result r = Voxelizer::voxelize(c.mesh, o);
    Plain p;
    p.run(c.mesh, r.estimate);
    if (p.count != r.grid.tree().solidVoxelCount())
        return 0.0;
    bool same = true;
    r.grid.tree().forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) { same = same && p.has(x, y, z); });
    return same ? 1.0 : 0.0;
}

void BM_Voxelizer(benchmark::State& state)
{
    const Case& c = pick(int(state.range(0)));
    const auto mode = Voxelizer::Mode(state.range(1));
    const auto o = options(c, mode, unsigned(state.range(2)));
    std::uint64_t voxels = 0, bytes = 0;
    for (auto _ : state) {
        const Voxelizer::Result r = Voxelizer::voxelize(c.mesh, o);
        voxels = r.grid.tree().solidVoxelCount();
        bytes = r.grid.tree().bytes();
        benchmark::DoNotOptimize(voxels);
    }
    state.counters["triangles"] = double(c.mesh.triangles().size());
    state.counters["voxels"] = double(voxels);
    state.counters["bytes"] = double(bytes);
    if (mode == Voxelizer::Mode::Conservative && state.range(2) == 2)
        state.counters["identical"] = identical(c);
    state.SetLabel(std::string(state.range(0) == 0 ? "bunny" : "sphere82k") + " " + Voxelizer::name(mode));
}

void BM_PlainLoop(benchmark::State& state)
{
    const Case& c = pick(int(state.range(0)));
    const Voxelizer::Estimate e = Voxelizer::estimate(c.mesh, options(c, Voxelizer::Mode::Conservative, 1));
    Plain p;
    for (auto _ : state) {
        p.run(c.mesh, e);
        benchmark::DoNotOptimize(p.count);
    }
    state.counters["voxels"] = double(p.count);
    state.SetLabel(state.range(0) == 0 ? "bunny" : "sphere82k");
}

#ifdef VOXTREE_BENCH_HAVE_OPENVDB
void BM_OpenVdbLevelSet(benchmark::State& state)
{
    openvdb::initialize();
    const Case& c = pick(int(state.range(0)));
    const double s = Voxelizer::voxelSizeFor(c.mesh, options(c, Voxelizer::Mode::Conservative, 1));
    std::vector<openvdb::Vec3s> points;
    for (const auto& p : c.mesh.vertices())
        points.emplace_back(float(p.x), float(p.y), float(p.z));
    std::vector<openvdb::Vec3I> tris;
    for (const auto& t : c.mesh.triangles())
        tris.emplace_back(t[0], t[1], t[2]);
    const auto xform = openvdb::math::Transform::createLinearTransform(s);
    std::uint64_t active = 0;
    for (auto _ : state) {
        const auto grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, tris, 3.0f);
        active = grid->activeVoxelCount();
        benchmark::DoNotOptimize(active);
    }
    state.counters["active"] = double(active);
    state.SetLabel(state.range(0) == 0 ? "bunny" : "sphere82k");
}
BENCHMARK(BM_OpenVdbLevelSet)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
#endif

} // namespace

// Args: mesh (0 bunny, 1 sphere), mode (0 conservative, 1 thin, 2 solid), threads.
// CPU time is the process's (all threads), real time the wall clock.
BENCHMARK(BM_Voxelizer)
    ->ArgsProduct({{0, 1}, {0, 1, 2}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK(BM_PlainLoop)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
