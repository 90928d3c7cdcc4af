#include "BrickMap.h"
#include "SolidFiller.h"
#include "SurfaceRasterizer.h"

#include <voxtree/Error.h>
#include <voxtree/Voxelizer.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

namespace voxtree {

namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kTriangleChunk = 64;

std::string mib(std::uint64_t bytes)
{
    std::ostringstream s;
    s.precision(3);
    s << double(bytes) / (1024.0 * 1024.0) << " MiB";
    return s.str();
}

unsigned threadCount(const Voxelizer::Options& o)
{
    unsigned n = o.threads ? o.threads : std::thread::hardware_concurrency();
    return std::clamp(n, 1u, 256u);
}

/// Runs work(thread) on `threads` threads while the calling thread reports
/// progress (from + (to - from) * done / total) and watches for a cancel.
/// Rethrows the first worker exception; throws Error(Cancelled) on cancel.
template <class Work>
void runWorkers(unsigned threads, const Work& work, const std::atomic<std::uint64_t>& done, std::uint64_t total,
                const ProgressFn& progress, std::atomic<bool>& cancel, double from, double to)
{
    std::mutex m;
    std::condition_variable cv;
    unsigned finished = 0;
    std::exception_ptr failure;
    std::vector<std::thread> pool;
    pool.reserve(threads);
    for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            try {
                work(t);
            } catch (...) {
                std::lock_guard lock(m);
                if (!failure)
                    failure = std::current_exception();
                cancel = true;
            }
            std::lock_guard lock(m);
            ++finished;
            cv.notify_all();
        });
    {
        std::unique_lock lock(m);
        while (finished < threads) {
            cv.wait_for(lock, std::chrono::milliseconds(20));
            if (progress && !cancel) {
                const double f = total ? double(done.load()) / double(total) : 1.0;
                lock.unlock();
                const bool goOn = progress(from + (to - from) * std::min(f, 1.0));
                lock.lock();
                if (!goOn)
                    cancel = true;
            }
        }
    }
    for (std::thread& t : pool)
        t.join();
    if (failure)
        std::rethrow_exception(failure);
    if (cancel)
        throw Error(Error::Kind::Cancelled, "voxelization cancelled");
}

void report(const ProgressFn& progress, double f)
{
    if (progress && !progress(f))
        throw Error(Error::Kind::Cancelled, "voxelization cancelled");
}

/// Mesh vertices in local voxel units of `frame`, with vertices within 4
/// ulps of a voxel plane put exactly on it (the rule of worldToIndex).
std::vector<glm::dvec3> localVertices(const TriangleMesh& mesh, const GridFrame& frame)
{
    const double s = frame.voxelSize();
    const glm::dvec3 o = frame.originWorld();
    const Index3 oi = frame.origin();
    const std::int64_t og[3] = {oi.x, oi.y, oi.z};
    std::vector<glm::dvec3> out(mesh.vertices().size());
    for (std::size_t i = 0; i < out.size(); ++i) {
        const glm::dvec3& p = mesh.vertices()[i];
        for (int k = 0; k < 3; ++k) {
            const double q = p[k] / s;
            const double n = std::nearbyint(q);
            if (std::abs(q - n) <= 4.0 * DBL_EPSILON * std::max(1.0, std::abs(q)) && std::abs(n) < 0x1p52)
                out[i][k] = double(std::int64_t(n) - og[k]);
            else
                out[i][k] = (p[k] - o[k]) / s;
        }
    }
    return out;
}

/// Rough upper estimate of the voxels the surface modes mark: per triangle,
/// its area times the slab thickness across the plane (L1 norm of the unit
/// normal for conservative, L-infinity for thin, plus one) plus half its
/// perimeter and one.
double surfaceVoxelEstimate(const TriangleMesh& mesh, double voxelSize, bool thin)
{
    double sum = 0.0;
    const double inv = 1.0 / voxelSize;
    const auto& v = mesh.vertices();
    for (const auto& t : mesh.triangles()) {
        const glm::dvec3 a = v[t[0]] * inv, b = v[t[1]] * inv, c = v[t[2]] * inv;
        const glm::dvec3 n = glm::cross(b - a, c - a);
        const double len = glm::length(n);
        const double area = 0.5 * len;
        // One layer more than the slab's width: a plane exactly on voxel
        // planes marks the voxels on both sides.
        double width = 2.0;
        if (len > 0) {
            const glm::dvec3 u = glm::abs(n / len);
            width = 1.0 + (thin ? std::max({u.x, u.y, u.z}) : u.x + u.y + u.z);
        }
        const double perimeter = glm::length(b - a) + glm::length(c - b) + glm::length(a - c);
        sum += area * width + 0.5 * perimeter + 1.0;
    }
    return sum;
}

struct Plan {
    GridFrame frame;
    int levels = 1;
    Box meshBox; ///< local voxels the mesh can touch, inside the grid
};

Plan planFor(const TriangleMesh::Bounds& b, double s)
{
    const GridFrame unit(s, {0, 0, 0});
    const auto lo = unit.globalIndex(b.min), hi = unit.globalIndex(b.max);
    if (!lo || !hi)
        throw Error(Error::Kind::OutOfRange,
                    "the mesh is too far from the world origin for " + std::to_string(s) + " m voxels");
    // A face exactly on a voxel plane touches the voxel below it too.
    const Index3 first = *lo - Index3{1, 1, 1};
    const std::int64_t extent = std::max({hi->x - first.x, hi->y - first.y, hi->z - first.z}) + 1;
    int levels = kMinLevels;
    while (levels < kMaxLevels && nodeSize(levels) < extent)
        ++levels;
    if (nodeSize(levels) < extent) {
        std::ostringstream m;
        m << "the mesh spans " << extent << " voxels of " << s << " m, more than the " << nodeSize(kMaxLevels)
          << " an octree holds; use a voxel size of at least " << s * double(extent) / double(nodeSize(kMaxLevels))
          << " m";
        throw Error(Error::Kind::OutOfRange, m.str());
    }
    Plan p{GridFrame(s, first), levels, {}};
    p.meshBox = {{0, 0, 0}, *hi - first};
    return p;
}

struct Work {
    const TriangleMesh& mesh;
    std::vector<glm::dvec3> local;
    Box clip; ///< voxels that may be written, local indices
    int levels;
    unsigned threads;
    std::atomic<std::uint64_t>* degenerate; ///< zero-area triangles, counted by the first pass over them
};

/// Conservative / thin: triangles in chunks over the threads, each into its
/// own BrickMap; the sorted brick lists are united and built into one tree.
Octree surface(const Work& w, bool thin, const ProgressFn& progress)
{
    const auto& tris = w.mesh.triangles();
    std::atomic<std::size_t> next{0};
    std::atomic<std::uint64_t> done{0};
    std::atomic<bool> cancel{false};
    std::vector<std::vector<BrickMap::Entry>> lists(w.threads);
    const SurfaceRasterizer raster(thin, w.clip);
    runWorkers(
        w.threads,
        [&](unsigned t) {
            BrickMap bricks;
            while (!cancel) {
                const std::size_t begin = next.fetch_add(kTriangleChunk);
                if (begin >= tris.size())
                    break;
                const std::size_t end = std::min(tris.size(), begin + kTriangleChunk);
                std::uint64_t degenerate = 0;
                for (std::size_t i = begin; i < end; ++i) {
                    const auto& tri = tris[i];
                    raster.rasterize(TriangleVoxelTest(w.local[tri[0]], w.local[tri[1]], w.local[tri[2]]), bricks);
                    degenerate += w.mesh.isDegenerate(i) ? 1 : 0;
                }
                *w.degenerate += degenerate;
                done += end - begin;
            }
            if (!cancel)
                lists[t] = bricks.takeSorted();
        },
        done, tris.size(), progress, cancel, 0.0, 0.95);
    return Octree::fromSortedBricks(w.levels, BrickMap::unite(lists));
}

/// All crossings of the mesh along one axis, sorted, computed on threads.
std::vector<SolidFiller::Crossing> crossings(const Work& w, const SolidFiller& filler, bool countDegenerate,
                                             const ProgressFn& progress, double from, double to)
{
    const auto& tris = w.mesh.triangles();
    std::atomic<std::size_t> next{0};
    std::atomic<std::uint64_t> done{0};
    std::atomic<bool> cancel{false};
    std::vector<std::vector<SolidFiller::Crossing>> parts(w.threads);
    runWorkers(
        w.threads,
        [&](unsigned t) {
            while (!cancel) {
                const std::size_t begin = next.fetch_add(kTriangleChunk);
                if (begin >= tris.size())
                    break;
                const std::size_t end = std::min(tris.size(), begin + kTriangleChunk);
                std::uint64_t degenerate = 0;
                for (std::size_t i = begin; i < end; ++i) {
                    const auto& tri = tris[i];
                    filler.cross(w.local[tri[0]], w.local[tri[1]], w.local[tri[2]], parts[t]);
                    if (countDegenerate)
                        degenerate += w.mesh.isDegenerate(i) ? 1 : 0;
                }
                *w.degenerate += degenerate;
                done += end - begin;
            }
            std::sort(parts[t].begin(), parts[t].end(), SolidFiller::before);
        },
        done, tris.size(), progress, cancel, from, to);
    std::vector<SolidFiller::Crossing> all = std::move(parts[0]);
    for (unsigned t = 1; t < w.threads; ++t) {
        const std::size_t mid = all.size();
        all.insert(all.end(), parts[t].begin(), parts[t].end());
        std::inplace_merge(all.begin(), all.begin() + std::ptrdiff_t(mid), all.end(), SolidFiller::before);
    }
    return all;
}

/// The inside voxels of the columns crossed by `all` (sorted by column, then
/// t), as sorted bricks: the columns are split into bands of whole brick
/// rows (the filler's brickRow) over the threads, so the threads' bricks
/// are disjoint and the result does not depend on the thread count.
std::vector<BrickMap::Entry> fillBands(const Work& w, const SolidFiller& filler,
                                       const std::vector<SolidFiller::Crossing>& all, SolidFiller::Rule rule,
                                       const ProgressFn& progress, double from, double to)
{
    std::vector<std::size_t> cuts{0};
    const std::size_t per = all.size() / w.threads + 1;
    for (std::size_t i = per; i < all.size() && cuts.size() < w.threads; i += per) {
        // Advance to the first crossing of the next brick row.
        std::size_t k = std::max(i, cuts.back() + 1);
        while (k < all.size() && filler.brickRow(all[k].column) == filler.brickRow(all[k - 1].column))
            ++k;
        if (k < all.size())
            cuts.push_back(k);
    }
    cuts.push_back(all.size());
    std::atomic<std::uint64_t> done{0};
    std::atomic<bool> cancel{false};
    const unsigned parts = unsigned(cuts.size() - 1);
    std::vector<std::vector<BrickMap::Entry>> lists(parts);
    runWorkers(
        parts,
        [&](unsigned t) {
            BrickMap bricks;
            filler.fill(all.data() + cuts[t], all.data() + cuts[t + 1], rule, bricks);
            done += cuts[t + 1] - cuts[t];
            if (!cancel)
                lists[t] = bricks.takeSorted();
        },
        done, all.size(), progress, cancel, from, to);
    return BrickMap::unite(lists);
}

/// Bricks whose voxels at least two of the three lists hold, on threads:
/// the key space is cut at quantiles of the longest list.
std::vector<BrickMap::Entry> majority(unsigned threads, const std::vector<BrickMap::Entry> (&votes)[3],
                                      const ProgressFn& progress, double from, double to)
{
    const std::vector<BrickMap::Entry>& longest =
        *std::max_element(votes, votes + 3, [](const auto& a, const auto& b) { return a.size() < b.size(); });
    const unsigned parts = std::max(1u, std::min<unsigned>(threads, unsigned(longest.size() / 4096 + 1)));
    std::vector<std::uint64_t> cuts{0}; // first key of each part
    for (unsigned p = 1; p < parts; ++p)
        cuts.push_back(longest[longest.size() * p / parts].key);
    cuts.push_back(~std::uint64_t{0});
    std::vector<std::vector<BrickMap::Entry>> out(parts);
    std::atomic<std::uint64_t> done{0};
    std::atomic<bool> cancel{false};
    runWorkers(
        parts,
        [&](unsigned p) {
            const BrickMap::Entry* at[3];
            const BrickMap::Entry* end[3];
            const auto before = [](const BrickMap::Entry& e, std::uint64_t k) { return e.key < k; };
            for (int a = 0; a < 3; ++a) {
                at[a] = std::lower_bound(votes[a].data(), votes[a].data() + votes[a].size(), cuts[p], before);
                end[a] = p + 1 == parts
                             ? votes[a].data() + votes[a].size()
                             : std::lower_bound(at[a], votes[a].data() + votes[a].size(), cuts[p + 1], before);
            }
            std::vector<BrickMap::Entry>& merged = out[p];
            while (!cancel) {
                std::uint64_t key = ~std::uint64_t{0};
                bool any = false;
                for (int a = 0; a < 3; ++a)
                    if (at[a] != end[a]) {
                        key = any ? std::min(key, at[a]->key) : at[a]->key;
                        any = true;
                    }
                if (!any)
                    break;
                std::uint64_t m[3] = {0, 0, 0};
                for (int a = 0; a < 3; ++a)
                    if (at[a] != end[a] && at[a]->key == key)
                        m[a] = (at[a]++)->mask;
                const std::uint64_t maj = (m[0] & m[1]) | (m[0] & m[2]) | (m[1] & m[2]);
                if (maj)
                    merged.push_back({key, maj});
            }
            done += 1;
        },
        done, parts, progress, cancel, from, to);
    std::size_t total = 0;
    for (const auto& o : out)
        total += o.size();
    std::vector<BrickMap::Entry> all;
    all.reserve(total);
    for (const auto& o : out)
        all.insert(all.end(), o.begin(), o.end());
    return all;
}

Octree solid(const Work& w, Voxelizer::InsideMethod method, const ProgressFn& progress)
{
    if (method != Voxelizer::InsideMethod::ParityVoteXYZ) {
        const SolidFiller filler(0, w.clip);
        const auto all = crossings(w, filler, true, progress, 0.0, 0.4);
        const auto rule =
            method == Voxelizer::InsideMethod::WindingX ? SolidFiller::Rule::NonZero : SolidFiller::Rule::Odd;
        return Octree::fromSortedBricks(w.levels, fillBands(w, filler, all, rule, progress, 0.4, 0.95));
    }
    // Majority of parity along x, y and z.
    std::vector<BrickMap::Entry> votes[3];
    for (int a = 0; a < 3; ++a) {
        const SolidFiller filler(a, w.clip);
        const auto all = crossings(w, filler, a == 0, progress, 0.3 * a, 0.3 * a + 0.15);
        votes[a] = fillBands(w, filler, all, SolidFiller::Rule::Odd, progress, 0.3 * a + 0.15, 0.3 * a + 0.3);
    }
    return Octree::fromSortedBricks(w.levels, majority(w.threads, votes, progress, 0.9, 0.95));
}

Voxelizer::InsideMethod insideMethodFor(const TriangleMesh& mesh)
{
    const TriangleMesh::Topology t = mesh.topology();
    if (t.consistentlyOriented())
        return Voxelizer::InsideMethod::WindingX;
    if (t.watertight())
        return Voxelizer::InsideMethod::ParityX;
    return Voxelizer::InsideMethod::ParityVoteXYZ;
}

Voxelizer::Result run(const TriangleMesh& mesh, const Voxelizer::Options& options, const GridFrame& frame, int levels,
                      const Box& clip, const Voxelizer::Estimate& estimate, const ProgressFn& progress)
{
    const auto start = Clock::now();
    Voxelizer::Result r;
    r.estimate = estimate;
    r.threads = threadCount(options);
    r.triangles = mesh.triangles().size();
    report(progress, 0.0);
    std::atomic<std::uint64_t> degenerate{0};
    Work w{mesh, localVertices(mesh, frame), clip, levels, r.threads, &degenerate};
    Octree tree = [&] {
        if (options.mode == Voxelizer::Mode::Solid) {
            r.insideMethod = insideMethodFor(mesh);
            return solid(w, r.insideMethod, progress);
        }
        return surface(w, options.mode == Voxelizer::Mode::Thin, progress);
    }();
    r.degenerateTriangles = degenerate;
    report(progress, 0.99);
    r.grid = VoxelGrid(levels, frame);
    r.grid.tree() = std::move(tree);
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    report(progress, 1.0);
    return r;
}

void checkBudget(const Voxelizer::Estimate& e, const Voxelizer::Options& o, const char* mode)
{
    if ((o.maxVoxels && e.voxels > o.maxVoxels) || (o.maxBytes && e.bytes > o.maxBytes)) {
        std::ostringstream m;
        m << mode << " voxelization at " << e.frame.voxelSize() << " m would make about " << e.voxels
          << " voxels and need about " << mib(e.bytes) << ", over the budget of ";
        if (o.maxVoxels)
            m << o.maxVoxels << " voxels";
        if (o.maxVoxels && o.maxBytes)
            m << " and ";
        if (o.maxBytes)
            m << mib(o.maxBytes);
        m << "; use bigger voxels";
        throw Error(Error::Kind::Budget, m.str());
    }
}

} // namespace

const char* Voxelizer::name(Mode m)
{
    switch (m) {
    case Mode::Conservative:
        return "conservative";
    case Mode::Thin:
        return "thin";
    case Mode::Solid:
        return "solid";
    }
    return "?";
}

const char* Voxelizer::name(InsideMethod m)
{
    switch (m) {
    case InsideMethod::None:
        return "none";
    case InsideMethod::WindingX:
        return "ray-x-winding";
    case InsideMethod::ParityX:
        return "ray-x-parity";
    case InsideMethod::ParityVoteXYZ:
        return "ray-xyz-parity-vote";
    }
    return "?";
}

Voxelizer::Mode Voxelizer::modeFromName(const std::string& n)
{
    for (Mode m : {Mode::Conservative, Mode::Thin, Mode::Solid})
        if (n == name(m))
            return m;
    throw Error(Error::Kind::InvalidArgument,
                "unknown voxelization mode '" + n + "' (expected conservative, thin or solid)");
}

namespace {

/// Voxelizer::voxelSizeFor given the mesh's bounds (used only with a resolution).
double voxelSizeWith(const Voxelizer::Options& o, const TriangleMesh::Bounds& bounds)
{
    if (o.voxelSize != 0.0) {
        if (!(o.voxelSize >= GridFrame::kMinVoxelSize && o.voxelSize <= GridFrame::kMaxVoxelSize))
            throw Error(Error::Kind::InvalidArgument,
                        "voxel size " + std::to_string(o.voxelSize) + " m is outside the supported range");
        return o.voxelSize;
    }
    if (o.resolution <= 0 || o.resolution > int(nodeSize(kMaxLevels)))
        throw Error(Error::Kind::InvalidArgument,
                    "give a voxel size or a resolution between 1 and " + std::to_string(nodeSize(kMaxLevels)));
    const glm::dvec3 size = bounds.size();
    const double longest = std::max({size.x, size.y, size.z});
    if (!(longest > 0.0))
        throw Error(Error::Kind::InvalidArgument, "the mesh has no extent to divide into voxels; give a voxel size");
    const double voxel = longest / o.resolution;
    if (voxel >= GridFrame::kMinVoxelSize && voxel <= GridFrame::kMaxVoxelSize)
        return voxel;
    // Never a silently different resolution: say which ones fit.
    const auto g = [](double v) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v);
        return std::string(buf);
    };
    const double lo = std::max(1.0, std::ceil(longest / GridFrame::kMaxVoxelSize));
    const double hi = std::min(double(nodeSize(kMaxLevels)), std::floor(longest / GridFrame::kMinVoxelSize));
    std::string message = "at resolution " + std::to_string(o.resolution) + " the voxels would be " + g(voxel) +
                          " m (the mesh's longest side is " + g(longest) + " m), outside the supported sizes " +
                          g(GridFrame::kMinVoxelSize) + " to " + g(GridFrame::kMaxVoxelSize) + " m; ";
    message += lo <= hi ? "use a resolution from " + std::to_string(std::int64_t(lo)) + " to " +
                              std::to_string(std::int64_t(hi)) + ", or scale the mesh"
                        : "scale the mesh";
    throw Error(Error::Kind::InvalidArgument, message);
}

} // namespace

double Voxelizer::voxelSizeFor(const TriangleMesh& mesh, const Options& o)
{
    if (mesh.empty())
        throw Error(Error::Kind::InvalidArgument, "the mesh has no triangles to voxelize");
    return voxelSizeWith(o, o.voxelSize != 0.0 ? TriangleMesh::Bounds{} : mesh.bounds());
}

Voxelizer::Estimate Voxelizer::estimate(const TriangleMesh& mesh, const Options& o)
{
    if (mesh.empty())
        throw Error(Error::Kind::InvalidArgument, "the mesh has no triangles to voxelize");
    const TriangleMesh::Bounds bounds = mesh.bounds();
    const double s = voxelSizeWith(o, bounds);
    const Plan p = planFor(bounds, s);
    Estimate e;
    e.frame = p.frame;
    e.levels = p.levels;
    const double box = double(p.meshBox.volume());
    const double surfaceVoxels = std::min(box, surfaceVoxelEstimate(mesh, s, o.mode == Mode::Thin));
    const double base = double(mesh.vertices().size()) * 24.0 + double(mesh.triangles().size()) * 12.0;
    if (o.mode == Mode::Solid) {
        const TriangleMesh::Topology t = mesh.topology();
        const double inside = t.watertight() ? std::abs(mesh.signedVolume()) / (s * s * s) : box;
        const double voxels = std::min(box, inside + surfaceVoxels);
        const double rays = t.consistentlyOriented() || t.watertight() ? 1.0 : 3.0;
        // Crossings (24 bytes, about two per column per ray axis), interior
        // bricks in the working map (voxels / 64 at ~40 bytes), the octree.
        const double columns = std::pow(box, 2.0 / 3.0);
        e.voxels = std::uint64_t(voxels);
        e.bytes = std::uint64_t(base + rays * (columns * 2.0 * 24.0 + voxels / 64.0 * 40.0) + surfaceVoxels * 4.0);
    } else {
        // Working brick maps and sorted bricks (~56 bytes per brick, a brick
        // holding ~8 surface voxels) plus the octrees.
        e.voxels = std::uint64_t(surfaceVoxels);
        e.bytes = std::uint64_t(base + surfaceVoxels * 12.0);
    }
    return e;
}

Voxelizer::Result Voxelizer::voxelize(const TriangleMesh& mesh, const Options& options, const ProgressFn& progress)
{
    const Estimate e = estimate(mesh, options);
    checkBudget(e, options, name(options.mode));
    const Box all{{0, 0, 0}, {nodeSize(e.levels) - 1, nodeSize(e.levels) - 1, nodeSize(e.levels) - 1}};
    return run(mesh, options, e.frame, e.levels, all, e, progress);
}

Voxelizer::Result Voxelizer::voxelizeInto(VoxelGrid& target, const TriangleMesh& mesh, const Options& options,
                                          const ProgressFn& progress)
{
    if (mesh.empty())
        throw Error(Error::Kind::InvalidArgument, "the mesh has no triangles to voxelize");
    Options o = options;
    o.voxelSize = target.frame().voxelSize();
    Estimate e;
    e.frame = target.frame();
    e.levels = target.levels();
    try {
        const Estimate full = estimate(mesh, o);
        e.voxels = full.voxels;
        e.bytes = full.bytes;
    } catch (const Error&) {
        // The mesh alone may not fit an octree at this size; clipping to the
        // target still works. Leave the estimate at zero.
    }
    checkBudget(e, o, name(o.mode));
    Result r = run(mesh, o, target.frame(), target.levels(), target.tree().bounds(), e, progress);
    target.tree().merge(r.grid.tree());
    r.grid = target;
    return r;
}

} // namespace voxtree
