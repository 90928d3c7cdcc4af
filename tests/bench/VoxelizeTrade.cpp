// voxtree-voxelize-trade: the voxelization trade of issue 3 on one mesh:
// per resolution and mode, the time, the solid voxels, the octree's bytes
// and two errors. Not a CTest test and not a Google Benchmark (each point
// is one expensive run); tests/bench/run-voxelize-trade.sh runs it and turns
// its CSV into a table and a plot.
//
//   voxtree-voxelize-trade [--mesh FILE] [--resolutions 64,128,...] [--repetitions N]
//                          [--threads T] [--samples S]
//
// Columns (one CSV line per resolution x mode on stdout, after a header):
// - seconds: median wall time of N runs of Voxelizer::voxelize (estimate,
//   threads, merge; the import is not included), with T threads, and
//   cpu_seconds: the median CPU time of all threads over the same runs
//   (steadier than wall time on a shared machine);
// - solid_voxels, bytes (Octree::bytes());
// - volume_rel_error: (solid voxels x voxel volume - mesh volume) / mesh
//   volume, the mesh volume by the divergence theorem (sum over triangles
//   of a . (b x c) / 6; the mesh must be closed for it to mean anything, and
//   the tool says whether it is). For the surface modes the voxels are a
//   shell, so this is the shell's volume against the solid's: it tends to -1
//   as the voxels shrink, and is reported only for completeness;
// - dist_max, dist_mean: one-sided distance, in voxels, from the centres of
//   the measured voxels to the nearest point of the mesh surface (exact
//   point-triangle distance, triangles in a uniform grid). Measured voxels:
//   every solid voxel for the surface modes, the exposed ones (a solid voxel
//   with an empty 6-neighbour, the model's own surface) for solid mode,
//   whose interior is far from the surface by design. When there are more
//   than S of them (default 200000), every k-th in Morton order is measured
//   (k = ceil(count / S)), so dist_max is then the maximum over the sample;
//   measured_voxels and population say how many.
#include "TradeSupport.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/Octree.h>
#include <voxtree/TriangleMesh.h>
#include <voxtree/Voxelizer.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

using namespace voxtree;

namespace {

using voxtree::bench::median;
using voxtree::bench::parseList;
using voxtree::bench::processCpuSeconds;

/// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
glm::dvec3 closestOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c)
{
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0 && d2 <= 0)
        return a;
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3)
        return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return a + ab * (d1 / (d1 - d3));
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6)
        return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

/// Exact nearest-surface distance queries: triangles binned in a uniform
/// grid of cubic cells over `lo`..`hi`; a query searches rings of cells
/// outward until no unsearched cell can hold anything nearer.
class SurfaceDistance {
public:
    SurfaceDistance(const TriangleMesh& mesh, glm::dvec3 lo, glm::dvec3 hi, int cellsAlongLongest) : mMesh(mesh)
    {
        const glm::dvec3 ext = hi - lo;
        mCell = std::max({ext.x, ext.y, ext.z}) / cellsAlongLongest;
        mLo = lo;
        for (int a = 0; a < 3; ++a)
            mDims[a] = std::max(1, int(std::ceil(ext[a] / mCell)));
        mBins.resize(std::size_t(mDims[0]) * std::size_t(mDims[1]) * std::size_t(mDims[2]));
        const auto& v = mesh.vertices();
        for (std::uint32_t t = 0; t < mesh.triangles().size(); ++t) {
            const auto& tri = mesh.triangles()[t];
            glm::dvec3 tlo = v[tri[0]], thi = v[tri[0]];
            for (int k = 1; k < 3; ++k) {
                tlo = glm::min(tlo, v[tri[std::size_t(k)]]);
                thi = glm::max(thi, v[tri[std::size_t(k)]]);
            }
            const glm::ivec3 c0 = cellOf(tlo), c1 = cellOf(thi);
            for (int z = c0.z; z <= c1.z; ++z)
                for (int y = c0.y; y <= c1.y; ++y)
                    for (int x = c0.x; x <= c1.x; ++x)
                        mBins[index(x, y, z)].push_back(t);
        }
    }

    /// Distance from p (which must lie within the grid's box) to the surface.
    double distance(const glm::dvec3& p) const
    {
        const glm::ivec3 c = cellOf(p);
        const auto& v = mMesh.vertices();
        double best2 = std::numeric_limits<double>::infinity();
        const int maxRing = std::max({mDims[0], mDims[1], mDims[2]});
        for (int r = 0; r <= maxRing; ++r) {
            for (int z = c.z - r; z <= c.z + r; ++z)
                for (int y = c.y - r; y <= c.y + r; ++y)
                    for (int x = c.x - r; x <= c.x + r; ++x) {
                        if (std::max({std::abs(x - c.x), std::abs(y - c.y), std::abs(z - c.z)}) != r)
                            continue; // not on ring r
                        if (x < 0 || y < 0 || z < 0 || x >= mDims[0] || y >= mDims[1] || z >= mDims[2])
                            continue;
                        for (std::uint32_t t : mBins[index(x, y, z)]) {
                            const auto& tri = mMesh.triangles()[t];
                            const glm::dvec3 q = closestOnTriangle(p, v[tri[0]], v[tri[1]], v[tri[2]]);
                            best2 = std::min(best2, glm::dot(q - p, q - p));
                        }
                    }
            // Cells of ring r + 1 and beyond are at least r cells away from p.
            const double bound = double(r) * mCell;
            if (best2 <= bound * bound)
                break;
        }
        return std::sqrt(best2);
    }

private:
    glm::ivec3 cellOf(const glm::dvec3& p) const
    {
        glm::ivec3 c;
        for (int a = 0; a < 3; ++a)
            c[a] = std::clamp(int(std::floor((p[a] - mLo[a]) / mCell)), 0, mDims[a] - 1);
        return c;
    }
    std::size_t index(int x, int y, int z) const
    {
        return (std::size_t(z) * std::size_t(mDims[1]) + std::size_t(y)) * std::size_t(mDims[0]) + std::size_t(x);
    }

    const TriangleMesh& mMesh;
    glm::dvec3 mLo{0.0};
    double mCell = 1.0;
    int mDims[3] = {1, 1, 1};
    std::vector<std::vector<std::uint32_t>> mBins;
};

double meshVolume(const TriangleMesh& mesh)
{
    const auto& v = mesh.vertices();
    const glm::dvec3 o = v.empty() ? glm::dvec3(0.0) : v[0]; // a local origin keeps the sum well conditioned
    double six = 0.0;
    for (const auto& t : mesh.triangles())
        six += glm::dot(v[t[0]] - o, glm::cross(v[t[1]] - o, v[t[2]] - o));
    return six / 6.0;
}

} // namespace

int main(int argc, char** argv)
{
#ifdef VOXTREE_BUNNY_OBJ
    std::string meshFile = VOXTREE_BUNNY_OBJ;
#else
    std::string meshFile;
#endif
    std::vector<int> resolutions = {64, 128, 256, 512, 1024};
    int repetitions = 3;
    unsigned threads = 0;
    std::size_t samples = 200000;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--mesh")
            meshFile = argv[i + 1];
        else if (a == "--resolutions")
            resolutions = parseList(argv[i + 1]);
        else if (a == "--repetitions")
            repetitions = std::max(1, std::atoi(argv[i + 1]));
        else if (a == "--threads")
            threads = unsigned(std::atoi(argv[i + 1]));
        else if (a == "--samples")
            samples = std::size_t(std::max(1, std::atoi(argv[i + 1])));
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    try {
        const TriangleMesh mesh = MeshImporter::read(meshFile);
        const TriangleMesh::Topology topo = mesh.topology();
        const double volume = meshVolume(mesh);
        const TriangleMesh::Bounds b = mesh.bounds();
        std::printf("# mesh %s: %zu triangles, %s, volume %.9g, bounds %g x %g x %g\n", meshFile.c_str(),
                    mesh.triangles().size(), topo.watertight() ? "watertight" : "NOT watertight (volume unreliable)",
                    volume, b.max.x - b.min.x, b.max.y - b.min.y, b.max.z - b.min.z);
        std::printf("resolution,mode,voxel_size,threads,repetitions,seconds,seconds_min,seconds_max,cpu_seconds,"
                    "solid_voxels,bytes,volume_rel_error,population,measured_voxels,dist_max,dist_mean\n");
        std::fflush(stdout);
        for (int res : resolutions)
            for (Voxelizer::Mode mode :
                 {Voxelizer::Mode::Conservative, Voxelizer::Mode::Thin, Voxelizer::Mode::Solid}) {
                Voxelizer::Options o;
                o.mode = mode;
                o.resolution = res;
                o.threads = threads;
                std::vector<double> times, cpu;
                Voxelizer::Result r;
                for (int k = 0; k < repetitions; ++k) {
                    const auto t0 = std::chrono::steady_clock::now();
                    const double c0 = processCpuSeconds();
                    r = Voxelizer::voxelize(mesh, o);
                    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                    cpu.push_back(processCpuSeconds() - c0);
                }
                const Octree& tree = r.grid.tree();
                const GridFrame& frame = r.grid.frame();
                const double vs = frame.voxelSize();

                // The voxels to measure.
                std::vector<Index3> population;
                std::uint64_t populationSize = 0;
                if (mode == Voxelizer::Mode::Solid) {
                    AoSettings s;
                    s.mode = AoMode::Sky;
                    s.distance = 0.5; // only the exposed faces are wanted, not their values
                    s.threads = threads;
                    AmbientOcclusion faces(s);
                    faces.compute(tree);
                    std::uint64_t last = ~std::uint64_t{0};
                    std::vector<Index3> exposed;
                    for (const AmbientOcclusion::Face& f : faces.faces())
                        if (f.key != last) {
                            exposed.push_back(f.voxel());
                            last = f.key;
                        }
                    populationSize = exposed.size();
                    const std::size_t stride = (exposed.size() + samples - 1) / samples;
                    for (std::size_t i = 0; i < exposed.size(); i += std::max<std::size_t>(1, stride))
                        population.push_back(exposed[i]);
                } else {
                    populationSize = tree.solidVoxelCount();
                    const std::uint64_t stride = std::max<std::uint64_t>(1, (populationSize + samples - 1) / samples);
                    std::uint64_t i = 0;
                    tree.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
                        if (i++ % stride == 0)
                            population.push_back({x, y, z});
                    });
                }
                // Distance grid: the mesh bounds grown by 2 voxels hold every measured centre.
                const glm::dvec3 pad(2.0 * vs);
                const SurfaceDistance sd(mesh, b.min - pad, b.max + pad, 48);
                double dmax = 0.0, dsum = 0.0;
                for (const Index3& v : population) {
                    const double d = sd.distance(frame.voxelCentre(v)) / vs;
                    dmax = std::max(dmax, d);
                    dsum += d;
                }
                const double voxVolume = double(tree.solidVoxelCount()) * vs * vs * vs;
                std::printf("%d,%s,%.9g,%u,%d,%.6f,%.6f,%.6f,%.6f,%llu,%zu,%.6f,%llu,%zu,%.4f,%.4f\n", res,
                            Voxelizer::name(mode), vs, r.threads, repetitions, median(times),
                            *std::min_element(times.begin(), times.end()),
                            *std::max_element(times.begin(), times.end()), median(cpu),
                            static_cast<unsigned long long>(tree.solidVoxelCount()), tree.bytes(),
                            (voxVolume - volume) / volume, static_cast<unsigned long long>(populationSize),
                            population.size(), dmax, population.empty() ? 0.0 : dsum / double(population.size()));
                std::fflush(stdout);
            }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "voxtree-voxelize-trade: %s\n", e.what());
        return 1;
    }
    return 0;
}
