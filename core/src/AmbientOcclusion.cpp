#include "AoKernel.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Error.h>
#include <voxtree/Octree.h>
#include <voxtree/OctreeSnapshot.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

namespace voxtree {

namespace {

/// 2: the cone mode's near field is exact (AoNearField); version 1 cone
/// values came from the older cones-only algorithm and are stale. Sky and
/// rays values are the same in both versions.
constexpr std::uint32_t kSectionVersion = 2;
constexpr std::size_t kSectionHeader = 72;

bool inAny(std::span<const Box> regions, Index3 p)
{
    for (const Box& r : regions)
        if (r.contains(p))
            return true;
    return false;
}

bool overlapsAny(std::span<const Box> regions, const Box& b)
{
    for (const Box& r : regions)
        if (overlaps(r, b))
            return true;
    return false;
}

std::uint64_t keyOf(Index3 v)
{
    return mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z));
}

/// Inclusive ranges of Morton keys, ascending and disjoint, that together
/// hold every voxel of `box` (and some outside it): the box split along the
/// octree's node boundaries, a few levels deep, so the ranges skip most of
/// what lies between its corners in Morton order. Morton keys grow with
/// each coordinate, so a piece inside one node has its keys between its
/// corners' keys.
void keyRanges(const Box& box, int depth, std::vector<std::pair<std::uint64_t, std::uint64_t>>& out)
{
    const std::uint64_t differ = std::uint64_t(box.min.x ^ box.max.x) | std::uint64_t(box.min.y ^ box.max.y) |
                                 std::uint64_t(box.min.z ^ box.max.z);
    if (depth == 0 || differ == 0) {
        out.emplace_back(keyOf(box.min), keyOf(box.max));
        return;
    }
    // The smallest node holding the box has children of size `half`: split
    // at their boundary along each axis the box crosses; children in Morton
    // order (x fastest).
    const std::int64_t half = std::int64_t(1) << (63 - std::countl_zero(differ));
    const auto split = [half](std::int64_t lo, std::int64_t hi) {
        const std::int64_t mid = (hi / half) * half; // the boundary inside [lo, hi], if any
        return mid > lo ? std::array<std::pair<std::int64_t, std::int64_t>, 2>{{{lo, mid - 1}, {mid, hi}}}
                        : std::array<std::pair<std::int64_t, std::int64_t>, 2>{{{lo, hi}, {1, 0}}};
    };
    const auto xs = split(box.min.x, box.max.x), ys = split(box.min.y, box.max.y), zs = split(box.min.z, box.max.z);
    for (const auto& z : zs)
        for (const auto& y : ys)
            for (const auto& x : xs)
                if (x.first <= x.second && y.first <= y.second && z.first <= z.second)
                    keyRanges({{x.first, y.first, z.first}, {x.second, y.second, z.second}}, depth - 1, out);
}

Box spanning(Index3 a, Index3 b)
{
    return {{std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)},
            {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)}};
}

/// Appends the exposed faces of the voxels inside `regions`, in canonical
/// order (Morton order of the voxels, then face), with value 0. Leaves of
/// levels 0-2 lie in one brick: their faces come from the brick's six
/// exposure masks (its bits against its neighbours', read once per brick).
/// A bigger leaf's sides are split like a quadtree: a square of the side
/// whose neighbouring layer lies in one uniform node (probe) is settled
/// whole, so the cost follows the exposed surface, not the leaves' total
/// area.
/// With a `limit`, it stops once it has found more than `limit` faces
/// (overflowed()), so a hostile file's tree cannot make it enumerate the
/// 6 * 4^20 faces of a full 21-level grid.
class FaceCollector {
public:
    FaceCollector(const Octree& tree, const OctreeSnapshot& s, std::span<const Box> regions,
                  std::vector<AmbientOcclusion::Face>& out, std::size_t limit = std::numeric_limits<std::size_t>::max())
        : mTree(tree), mSnapshot(s), mRegions(regions), mOut(out), mLimit(limit),
          mEverywhere(regions.size() == 1 &&
                      regions[0].contains(Box{{0, 0, 0}, {s.size() - 1, s.size() - 1, s.size() - 1}}))
    {
    }

    bool faceLess(const AmbientOcclusion::Face& a, const AmbientOcclusion::Face& b) const
    {
        return a.key != b.key ? a.key < b.key : a.face < b.face;
    }

    void run()
    {
        mSnapshot.forEachLeaf(mRegions, [this](const OctreeSnapshot::Leaf& leaf) {
            if (overflowed())
                return;
            if (leaf.level <= OctreeSnapshot::kBrickLevel) {
                brickLeaf(leaf);
                return;
            }
            mLeaf = leaf;
            const std::size_t first = mOut.size();
            for (int f = 0; f < AmbientOcclusion::kFaces && !overflowed(); ++f)
                side(f, 0, 0, nodeSize(leaf.level));
            std::sort(mOut.begin() + std::ptrdiff_t(first), mOut.end(),
                      [this](const auto& a, const auto& b) { return faceLess(a, b); });
        });
    }

    bool overflowed() const { return mOut.size() > mLimit; }

private:
    bool wanted(Index3 v) const { return mEverywhere || inAny(mRegions, v); }

    /// Brick-local Morton index -> brick bit.
    static constexpr std::array<std::uint8_t, 64> kMortonToBit = [] {
        std::array<std::uint8_t, 64> t{};
        for (std::uint32_t z = 0; z < 4; ++z)
            for (std::uint32_t y = 0; y < 4; ++y)
                for (std::uint32_t x = 0; x < 4; ++x)
                    t[std::size_t(mortonKey(x, y, z))] = std::uint8_t(brickBit(x, y, z));
        return t;
    }();

    /// The faces of a leaf inside one brick, from the brick's exposure masks.
    void brickLeaf(const OctreeSnapshot::Leaf& leaf)
    {
        const Index3 b{leaf.min.x & ~std::int64_t{3}, leaf.min.y & ~std::int64_t{3}, leaf.min.z & ~std::int64_t{3}};
        if (!(b == mBrick))
            loadBrick(b);
        const std::uint64_t base = mortonKey(std::uint32_t(b.x), std::uint32_t(b.y), std::uint32_t(b.z));
        const std::uint64_t key0 =
            mortonKey(std::uint32_t(leaf.min.x), std::uint32_t(leaf.min.y), std::uint32_t(leaf.min.z));
        const std::uint64_t n = std::uint64_t{1} << (3 * leaf.level);
        for (std::uint64_t i = 0; i < n && !overflowed(); ++i) {
            const std::uint64_t key = key0 + i;
            const unsigned bit = kMortonToBit[std::size_t(key - base)];
            if (!mEverywhere) {
                const Index3 o = brickBitOffset(bit);
                if (!wanted({b.x + o.x, b.y + o.y, b.z + o.z}))
                    continue;
            }
            for (int f = 0; f < AmbientOcclusion::kFaces; ++f)
                if ((mExposed[std::size_t(f)] >> bit) & 1u)
                    mOut.push_back({key, std::uint8_t(f), 0.0f});
        }
    }

    /// Exposure masks of brick b: bit set where a solid voxel's neighbour
    /// across face f is empty (outside the grid counts as empty).
    void loadBrick(Index3 b)
    {
        mBrick = b;
        const auto bits = [&](std::int64_t x, std::int64_t y, std::int64_t z) -> std::uint64_t {
            return mTree.inBounds(x, y, z)
                       ? mTree.brickBits(mTreeCursor, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z))
                       : 0;
        };
        const std::uint64_t self = bits(b.x, b.y, b.z);
        // Voxels with x = 0 (y = 0, z = 0) in brickBit order (x + 4y + 16z).
        constexpr std::uint64_t x0 = 0x1111111111111111ull, y0 = 0x000F000F000F000Full, z0 = 0xFFFFull;
        // For each face, the solidity of every voxel's neighbour across it.
        const std::uint64_t px = ((self >> 1) & ~(x0 << 3)) | ((bits(b.x + 4, b.y, b.z) & x0) << 3);
        const std::uint64_t nx = ((self << 1) & ~x0) | ((bits(b.x - 4, b.y, b.z) & (x0 << 3)) >> 3);
        const std::uint64_t py = ((self >> 4) & ~(y0 << 12)) | ((bits(b.x, b.y + 4, b.z) & y0) << 12);
        const std::uint64_t ny = ((self << 4) & ~y0) | ((bits(b.x, b.y - 4, b.z) & (y0 << 12)) >> 12);
        const std::uint64_t pz = (self >> 16) | ((bits(b.x, b.y, b.z + 4) & z0) << 48);
        const std::uint64_t nz = (self << 16) | ((bits(b.x, b.y, b.z - 4) & (z0 << 48)) >> 48);
        mExposed = {self & ~px, self & ~nx, self & ~py, self & ~ny, self & ~pz, self & ~nz};
    }

    /// The voxel of the current leaf on side f at tangential offsets (i, j)
    /// (i along axis (a+1)%3, j along (a+2)%3), and its outside neighbour.
    Index3 voxelOnSide(int f, std::int64_t i, std::int64_t j, bool outside) const
    {
        const int a = f / 2, u = (a + 1) % 3, w = (a + 2) % 3;
        std::int64_t c[3] = {mLeaf.min.x, mLeaf.min.y, mLeaf.min.z};
        c[u] += i;
        c[w] += j;
        if (f % 2 == 0)
            c[a] += nodeSize(mLeaf.level) - 1 + (outside ? 1 : 0);
        else
            c[a] -= outside ? 1 : 0;
        return {c[0], c[1], c[2]};
    }

    /// The k x k square at (i, j) of side f: settle it whole or split it.
    void side(int f, std::int64_t i, std::int64_t j, std::int64_t k)
    {
        if (overflowed())
            return;
        const Index3 lo = voxelOnSide(f, i, j, false), hi = voxelOnSide(f, i + k - 1, j + k - 1, false);
        if (!mEverywhere && !overlapsAny(mRegions, spanning(lo, hi)))
            return;
        const Index3 nb = voxelOnSide(f, i, j, true);
        bool exposed = true; // outside the grid nothing is solid
        if (mSnapshot.inBounds(nb.x, nb.y, nb.z)) {
            const OctreeSnapshot::Probe p =
                mSnapshot.probe(mCursor, std::uint32_t(nb.x), std::uint32_t(nb.y), std::uint32_t(nb.z));
            if (nodeSize(p.level) < k) {
                const std::int64_t h = k / 2;
                side(f, i, j, h);
                side(f, i + h, j, h);
                side(f, i, j + h, h);
                side(f, i + h, j + h, h);
                return;
            }
            exposed = !p.solid;
        }
        if (!exposed)
            return;
        for (std::int64_t jj = j; jj < j + k && !overflowed(); ++jj)
            for (std::int64_t ii = i; ii < i + k && !overflowed(); ++ii) {
                const Index3 v = voxelOnSide(f, ii, jj, false);
                if (wanted(v))
                    mOut.push_back(
                        {mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z)), std::uint8_t(f), 0.0f});
            }
    }

    const Octree& mTree;
    const OctreeSnapshot& mSnapshot;
    std::span<const Box> mRegions;
    std::vector<AmbientOcclusion::Face>& mOut;
    std::size_t mLimit;
    bool mEverywhere;
    OctreeSnapshot::Cursor mCursor;
    OctreeSnapshot::Leaf mLeaf;
    Octree::Cursor mTreeCursor;
    Index3 mBrick{-1, -1, -1};
    std::array<std::uint64_t, AmbientOcclusion::kFaces> mExposed{};
};

bool faceLess(const AmbientOcclusion::Face& a, const AmbientOcclusion::Face& b)
{
    return a.key != b.key ? a.key < b.key : a.face < b.face;
}

// Little-endian helpers for the section.
void put32(std::vector<std::uint8_t>& out, std::uint32_t v)
{
    for (int i = 0; i < 4; ++i)
        out.push_back(std::uint8_t(v >> (8 * i)));
}
void put64(std::vector<std::uint8_t>& out, std::uint64_t v)
{
    for (int i = 0; i < 8; ++i)
        out.push_back(std::uint8_t(v >> (8 * i)));
}
void putF64(std::vector<std::uint8_t>& out, double v)
{
    put64(out, std::bit_cast<std::uint64_t>(v));
}
std::uint32_t get32(std::span<const std::uint8_t> b, std::size_t at)
{
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
        v |= std::uint32_t(b[at + std::size_t(i)]) << (8 * i);
    return v;
}
std::uint64_t get64(std::span<const std::uint8_t> b, std::size_t at)
{
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
        v |= std::uint64_t(b[at + std::size_t(i)]) << (8 * i);
    return v;
}

[[noreturn]] void badSection(const std::string& why)
{
    throw Error(Error::Kind::Format, std::string("ambient occlusion section (AOCC): ") + why);
}

} // namespace

// ------------------------------------------------------------- settings

void AoSettings::validate() const
{
    const auto bad = [](const std::string& why) {
        throw Error(Error::Kind::InvalidArgument, "ambient occlusion: " + why);
    };
    if (mode != AoMode::Sky && mode != AoMode::Rays && mode != AoMode::Cones)
        bad("unknown mode " + std::to_string(int(mode)));
    if (rays < 1 || rays > kMaxRays)
        bad("the ray count must be between 1 and " + std::to_string(kMaxRays) + ", not " + std::to_string(rays));
    if (cones < 1 || cones > kMaxCones)
        bad("the cone count must be between 1 and " + std::to_string(kMaxCones) + ", not " + std::to_string(cones));
    if (!(distance > 0.0))
        bad("the distance must be positive (voxels), not " + std::to_string(distance));
    if (!std::isfinite(up.x) || !std::isfinite(up.y) || !std::isfinite(up.z) || up == glm::dvec3(0.0))
        bad("the up direction must be finite and nonzero");
    if (threads > 1024)
        bad("at most 1024 threads, not " + std::to_string(threads));
}

const char* modeName(AoMode mode)
{
    switch (mode) {
    case AoMode::Sky:
        return "sky";
    case AoMode::Rays:
        return "rays";
    case AoMode::Cones:
        return "cones";
    }
    return "?";
}

AoMode modeFromName(const std::string& name)
{
    for (AoMode m : {AoMode::Sky, AoMode::Rays, AoMode::Cones})
        if (name == modeName(m))
            return m;
    throw Error(Error::Kind::InvalidArgument,
                "unknown ambient occlusion mode '" + name + "' (expected sky, rays or cones)");
}

// ------------------------------------------------------------ the values

glm::ivec3 AmbientOcclusion::faceNormal(int face)
{
    glm::ivec3 n(0);
    n[face / 2] = face % 2 == 0 ? 1 : -1;
    return n;
}

Index3 AmbientOcclusion::Face::voxel() const
{
    const auto compact = [](std::uint64_t x) {
        x &= 0x1249249249249249ull;
        x = (x ^ (x >> 2)) & 0x10C30C30C30C30C3ull;
        x = (x ^ (x >> 4)) & 0x100F00F00F00F00Full;
        x = (x ^ (x >> 8)) & 0x1F0000FF0000FFull;
        x = (x ^ (x >> 16)) & 0x1F00000000FFFFull;
        x = (x ^ (x >> 32)) & 0x1FFFFFull;
        return std::int64_t(x);
    };
    return {compact(key), compact(key >> 1), compact(key >> 2)};
}

AmbientOcclusion::AmbientOcclusion(const AoSettings& settings) : mSettings(settings)
{
    mSettings.validate();
}

std::int64_t AmbientOcclusion::influenceRadius() const
{
    if (!std::isfinite(mSettings.distance) || mSettings.distance > double(nodeSize(kMaxLevels)))
        return std::numeric_limits<std::int64_t>::max();
    // A ray starts within a voxel of its face's voxel (the face centre, or
    // the neighbour's centre for the sky) and reads voxels it enters within
    // D. A cone sample p within D interpolates between the nodes whose
    // centres are within one node size s of p, which reach 1.5 s from it.
    const auto d = std::int64_t(std::ceil(mSettings.distance));
    const std::int64_t node = mSettings.mode == AoMode::Cones ? nodeSize(AoKernel::maxConeLevel(mSettings)) : 0;
    return d + 2 * node + 2;
}

void AmbientOcclusion::computeFaces(const Octree& tree, const OctreeSnapshot& snapshot, std::vector<Face>& faces,
                                    const ProgressFn& progress) const
{
    const AoKernel kernel(tree, snapshot, mSettings);
    const unsigned threads =
        std::max(1u, std::min<unsigned>(mSettings.threads ? mSettings.threads : std::thread::hardware_concurrency(),
                                        unsigned(faces.size() / 64 + 1)));
    constexpr std::size_t kChunk = 256;
    std::atomic<std::size_t> next{0}, done{0};
    std::atomic<bool> stop{false};
    std::exception_ptr failure;
    std::mutex failureMutex;
    const auto work = [&](bool reports) {
        try {
            AoKernel::Scratch scratch;
            for (;;) {
                if (stop.load(std::memory_order_relaxed))
                    return;
                const std::size_t begin = next.fetch_add(kChunk);
                if (begin >= faces.size())
                    return;
                const std::size_t end = std::min(faces.size(), begin + kChunk);
                for (std::size_t i = begin; i < end; ++i)
                    faces[i].value = kernel.evaluate(faces[i].voxel(), faces[i].face, scratch);
                const std::size_t total = done.fetch_add(end - begin) + (end - begin);
                if (reports && progress && !progress(double(total) / double(faces.size())))
                    stop = true;
            }
        } catch (...) {
            const std::lock_guard<std::mutex> lock(failureMutex);
            if (!failure)
                failure = std::current_exception();
            stop = true;
        }
    };
    std::vector<std::thread> pool;
    try {
        for (unsigned t = 1; t < threads; ++t)
            pool.emplace_back(work, false);
    } catch (const std::system_error&) {
        // Fewer threads than asked for: the ones we have do all the work.
    }
    work(true);
    for (std::thread& t : pool)
        t.join();
    if (failure)
        std::rethrow_exception(failure);
    if (stop)
        throw Error(Error::Kind::Cancelled, "ambient occlusion cancelled; the previous values are kept");
    if (progress && !progress(1.0))
        throw Error(Error::Kind::Cancelled, "ambient occlusion cancelled; the previous values are kept");
}

void AmbientOcclusion::compute(const Octree& tree, const ProgressFn& progress)
{
    const OctreeSnapshot snapshot(tree);
    std::vector<Face> faces;
    const Box all = tree.bounds();
    FaceCollector(tree, snapshot, {&all, 1}, faces).run();
    VOXTREE_ASSERT(std::is_sorted(faces.begin(), faces.end(), faceLess));
    computeFaces(tree, snapshot, faces, progress);
    mFaces = std::move(faces);
    mLevels = tree.levels();
}

void AmbientOcclusion::update(const Octree& tree, std::span<const Box> edited, const ProgressFn& progress)
{
    apply(recompute(mSettings, mLevels, tree, edited, progress));
}

AmbientOcclusion::Update AmbientOcclusion::recompute(const AoSettings& settings, int levels, const Octree& tree,
                                                     std::span<const Box> edited, const ProgressFn& progress)
{
    if (levels != 0 && levels != tree.levels())
        throw Error(Error::Kind::InvalidArgument, "ambient occlusion: the values were computed for a tree of " +
                                                      std::to_string(levels) + " levels, not " +
                                                      std::to_string(tree.levels()) + "; compute them again");
    const AmbientOcclusion basis(settings); // validates; its values stay empty
    Update u;
    u.settings = settings;
    u.levels = tree.levels();
    const std::int64_t r = basis.influenceRadius();
    if (levels == 0 || r == std::numeric_limits<std::int64_t>::max()) {
        u.whole = true;
        u.region = {tree.bounds()};
        u.hull = tree.bounds();
    } else {
        // The region whose faces may change, clipped to the grid.
        u.hull = {{tree.size(), tree.size(), tree.size()}, {-1, -1, -1}};
        for (const Box& e : edited) {
            if (e.empty())
                continue;
            const Box grown = intersect(
                tree.bounds(), {{e.min.x - r, e.min.y - r, e.min.z - r}, {e.max.x + r, e.max.y + r, e.max.z + r}});
            if (grown.empty())
                continue;
            u.region.push_back(grown);
            u.hull = {{std::min(u.hull.min.x, grown.min.x), std::min(u.hull.min.y, grown.min.y),
                       std::min(u.hull.min.z, grown.min.z)},
                      {std::max(u.hull.max.x, grown.max.x), std::max(u.hull.max.y, grown.max.y),
                       std::max(u.hull.max.z, grown.max.z)}};
        }
        if (u.region.empty()) {
            if (progress && !progress(1.0))
                throw Error(Error::Kind::Cancelled, "ambient occlusion cancelled; the previous values are kept");
            return u;
        }
    }
    const OctreeSnapshot snapshot(tree);
    FaceCollector(tree, snapshot, u.region, u.faces).run();
    VOXTREE_ASSERT(std::is_sorted(u.faces.begin(), u.faces.end(), faceLess));
    basis.computeFaces(tree, snapshot, u.faces, progress);
    return u;
}

void AmbientOcclusion::apply(Update u)
{
    AoSettings how = u.settings; // the thread count changes no value
    how.threads = mSettings.threads;
    if (!(how == mSettings))
        throw Error(Error::Kind::InvalidArgument,
                    "ambient occlusion: the update was computed with other settings than the values'");
    if (u.whole) {
        mFaces = std::move(u.faces);
        mLevels = u.levels;
        return;
    }
    if (mLevels == 0)
        throw Error(Error::Kind::InvalidArgument,
                    "ambient occlusion: a partial update of values never computed; compute them first");
    if (u.levels != mLevels)
        throw Error(Error::Kind::InvalidArgument, "ambient occlusion: the update is for a tree of " +
                                                      std::to_string(u.levels) + " levels, the values for " +
                                                      std::to_string(mLevels));
    if (u.region.empty())
        return;
    // Only faces whose keys lie in the hull's key ranges can be in the
    // region; the rest stay where they are. The span from the first range
    // to the last is rebuilt beside and put back in place (one move of
    // what follows it), so a small edit costs a few binary searches and
    // that span, not a pass over every face.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
    keyRanges(u.hull, 3, ranges);
    VOXTREE_ASSERT(std::is_sorted(ranges.begin(), ranges.end()));
    const auto keyBelow = [](const Face& f, std::uint64_t k) { return f.key < k; };
    const auto keyAbove = [](std::uint64_t k, const Face& f) { return k < f.key; };
    const auto first = std::lower_bound(mFaces.begin(), mFaces.end(), ranges.front().first, keyBelow);
    std::vector<Face> middle;
    middle.reserve(u.faces.size() + 64);
    auto pos = first;
    auto fresh = u.faces.cbegin();
    for (const auto& [lo, hi] : ranges) {
        const auto a = std::lower_bound(pos, mFaces.end(), lo, keyBelow);
        middle.insert(middle.end(), pos, a); // between two ranges: outside the hull
        const auto b = std::upper_bound(a, mFaces.end(), hi, keyAbove);
        for (auto it = a; it != b; ++it) {
            const Index3 v = it->voxel();
            if (u.hull.contains(v) && inAny(u.region, v))
                continue; // recomputed (or gone)
            for (; fresh != u.faces.cend() && faceLess(*fresh, *it); ++fresh)
                middle.push_back(*fresh);
            middle.push_back(*it);
        }
        for (; fresh != u.faces.cend() && fresh->key <= hi; ++fresh)
            middle.push_back(*fresh);
        pos = b;
    }
    VOXTREE_ASSERT(fresh == u.faces.cend()); // every region voxel's key is in a range
    const auto begin = std::size_t(first - mFaces.begin()), end = std::size_t(pos - mFaces.begin());
    if (middle.size() > end - begin)
        mFaces.insert(mFaces.begin() + std::ptrdiff_t(end), middle.size() - (end - begin), Face{});
    else
        mFaces.erase(mFaces.begin() + std::ptrdiff_t(begin + middle.size()), mFaces.begin() + std::ptrdiff_t(end));
    std::copy(middle.begin(), middle.end(), mFaces.begin() + std::ptrdiff_t(begin));
    VOXTREE_ASSERT(std::is_sorted(mFaces.begin(), mFaces.end(), faceLess));
}

std::optional<float> AmbientOcclusion::value(Index3 v, int face) const
{
    if (v.x < 0 || v.y < 0 || v.z < 0 || v.x >= nodeSize(kMaxLevels) || v.y >= nodeSize(kMaxLevels) ||
        v.z >= nodeSize(kMaxLevels) || face < 0 || face >= kFaces)
        return std::nullopt;
    const Face probe{mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z)), std::uint8_t(face), 0};
    const auto it = std::lower_bound(mFaces.begin(), mFaces.end(), probe, faceLess);
    if (it == mFaces.end() || it->key != probe.key || it->face != probe.face)
        return std::nullopt;
    return it->value;
}

double AmbientOcclusion::meanValue() const
{
    if (mFaces.empty())
        return 1.0;
    double sum = 0.0;
    for (const Face& f : mFaces)
        sum += f.value;
    return sum / double(mFaces.size());
}

bool AmbientOcclusion::matches(const Octree& tree) const
{
    if (mLevels != tree.levels())
        return false;
    const OctreeSnapshot snapshot(tree);
    std::vector<Face> faces;
    faces.reserve(mFaces.size() + 1);
    const Box all = tree.bounds();
    FaceCollector collector(tree, snapshot, {&all, 1}, faces, mFaces.size());
    collector.run();
    return !collector.overflowed() &&
           std::equal(faces.begin(), faces.end(), mFaces.begin(), mFaces.end(),
                      [](const Face& a, const Face& b) { return a.key == b.key && a.face == b.face; });
}

// ------------------------------------------------------------- section
//
// AOCC section layout (all little-endian), version 2 (version 1 has the
// same layout; its cone values are stale, see isCurrent()):
//    0  u32  version (2)
//    4  u8   mode (0 sky, 1 rays, 2 cones), then 3 zero bytes
//    8  u32  rays K
//   12  u32  cones C
//   16  f64  distance D in voxels (+inf allowed)
//   24  f64  up x, y, z
//   48  u64  seed
//   56  u32  levels of the tree the values belong to
//   60  u32  0
//   64  u64  face count N
//   72  f32  N values, in canonical face order: the tree's exposed faces
//            sorted by the Morton key of their voxel, then face index
//            (0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z)
// The faces themselves are not stored: they are a function of the voxels.

std::vector<std::uint8_t> AmbientOcclusion::encode() const
{
    std::vector<std::uint8_t> out;
    out.reserve(kSectionHeader + 4 * mFaces.size());
    put32(out, kSectionVersion);
    out.push_back(std::uint8_t(mSettings.mode));
    out.insert(out.end(), 3, 0);
    put32(out, std::uint32_t(mSettings.rays));
    put32(out, std::uint32_t(mSettings.cones));
    putF64(out, mSettings.distance);
    putF64(out, mSettings.up.x);
    putF64(out, mSettings.up.y);
    putF64(out, mSettings.up.z);
    put64(out, mSettings.seed);
    put32(out, std::uint32_t(mLevels));
    put32(out, 0);
    put64(out, mFaces.size());
    for (const Face& f : mFaces)
        put32(out, std::bit_cast<std::uint32_t>(f.value));
    return out;
}

bool AmbientOcclusion::isCurrent(std::span<const std::uint8_t> b)
{
    return b.size() < kSectionHeader || get32(b, 0) != 1 || b[4] != std::uint8_t(AoMode::Cones);
}

AmbientOcclusion AmbientOcclusion::decode(std::span<const std::uint8_t> b, const Octree& tree)
{
    if (b.size() < kSectionHeader)
        badSection("it is " + std::to_string(b.size()) + " bytes, shorter than its " + std::to_string(kSectionHeader) +
                   "-byte header");
    if (get32(b, 0) != kSectionVersion && get32(b, 0) != 1)
        badSection("version " + std::to_string(get32(b, 0)) + " is not supported (this build reads versions 1 and " +
                   std::to_string(kSectionVersion) + ")");
    if (!isCurrent(b))
        badSection("its cone values were computed by an older algorithm (version 1); compute the ambient occlusion "
                   "again");
    if (b[5] != 0 || b[6] != 0 || b[7] != 0 || get32(b, 60) != 0)
        badSection("reserved bytes are not zero");
    if (b[4] > std::uint8_t(AoMode::Cones))
        badSection("unknown mode " + std::to_string(b[4]));
    AoSettings s;
    s.mode = AoMode(b[4]);
    s.rays = int(std::min<std::uint32_t>(get32(b, 8), AoSettings::kMaxRays + 1));
    s.cones = int(std::min<std::uint32_t>(get32(b, 12), AoSettings::kMaxCones + 1));
    s.distance = std::bit_cast<double>(get64(b, 16));
    s.up = {std::bit_cast<double>(get64(b, 24)), std::bit_cast<double>(get64(b, 32)),
            std::bit_cast<double>(get64(b, 40))};
    s.seed = get64(b, 48);
    try {
        s.validate();
    } catch (const Error& e) {
        badSection(std::string("bad settings: ") + e.what());
    }
    if (get32(b, 56) != std::uint32_t(tree.levels()))
        badSection("it belongs to a tree of " + std::to_string(get32(b, 56)) + " levels, not " +
                   std::to_string(tree.levels()));
    const std::uint64_t n = get64(b, 64);
    if (n > (b.size() - kSectionHeader) / 4 || kSectionHeader + 4 * n != b.size())
        badSection("it is " + std::to_string(b.size()) + " bytes, which does not fit its face count " +
                   std::to_string(n));
    AmbientOcclusion ao(s);
    ao.mLevels = tree.levels();
    const OctreeSnapshot snapshot(tree);
    const Box all = tree.bounds();
    ao.mFaces.reserve(std::size_t(n) + 1); // n is bounded by the section's size
    FaceCollector collector(tree, snapshot, {&all, 1}, ao.mFaces, std::size_t(n));
    collector.run();
    if (collector.overflowed())
        badSection("it holds " + std::to_string(n) +
                   " face values but the voxels have more exposed faces; compute the ambient occlusion again");
    if (ao.mFaces.size() != n)
        badSection("it holds " + std::to_string(n) + " face values but the voxels have " +
                   std::to_string(ao.mFaces.size()) + " exposed faces; compute the ambient occlusion again");
    for (std::size_t i = 0; i < ao.mFaces.size(); ++i) {
        const float v = std::bit_cast<float>(get32(b, kSectionHeader + 4 * i));
        if (!(v >= 0.0f && v <= 1.0f))
            badSection("face value " + std::to_string(i) + " is not in [0, 1]");
        ao.mFaces[i].value = v;
    }
    return ao;
}

} // namespace voxtree
