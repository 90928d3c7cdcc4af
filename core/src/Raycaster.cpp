#include <voxtree/Error.h>
#include <voxtree/Octree.h>
#include <voxtree/Raycaster.h>
#include <voxtree/VoxelGrid.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <span>
#include <string>

namespace voxtree {

namespace {

void checkMaxDistance(double maxDistance)
{
    if (!(maxDistance >= 0.0))
        throw Error(Error::Kind::InvalidArgument,
                    "ray max distance " + std::to_string(maxDistance) + " must be zero or positive");
}

/// The hit in voxel w entered at time t, with the face it entered through:
/// the smallest axis whose entry time is t (the documented tie rule); no
/// normal when the ray starts inside (t = 0). `cross(a, b)` is the time the
/// ray crosses plane b of axis a.
template <class Cross> LocalRayHit enteredHit(const std::int64_t w[3], const int step[3], double t, const Cross& cross)
{
    LocalRayHit hit{{w[0], w[1], w[2]}, glm::ivec3(0), t};
    if (t > 0.0) {
        for (int a = 0; a < 3; ++a)
            if (step[a] != 0 && cross(a, step[a] > 0 ? w[a] : w[a] + 1) == t) {
                hit.normal[a] = -step[a];
                break;
            }
        VOXTREE_ASSERT(hit.normal != glm::ivec3(0));
    }
    return hit;
}

/// The ray's per-axis data in locals, shared by both traversals: cross() is
/// LocalRay::crossing()'s formula operation for operation, so every time
/// below is bitwise the one LocalRay (and the brute-force tests) compute.
struct Axes {
    double o[3], d[3], inv[3];
    int step[3];
    /// 1 moving up, 0 otherwise (also parallel): lets the wide traversal
    /// avoid branching on the direction's signs, which change from ray to ray.
    std::int64_t up[3];
    /// The index of the voxel the ray occupies just after t = 0 on each
    /// axis (LocalRay::voxelAfter(a, 0, ...)): floor(origin), minus one when
    /// the origin lies on a plane the ray moves down from. Only meaningful
    /// when the ray is in the grid at t = 0 (clip() gave t == 0: then
    /// 0 <= origin <= size on the moving axes, 0 <= origin < size on the
    /// parallel ones, see clip()), where it is computed by truncation (no
    /// floor(): a call on baseline x86-64) and lies in [0, size). On a
    /// parallel axis it is the index the ray keeps (clip() requires the
    /// origin in [0, size) there), also for rays entering at t > 0.
    std::int64_t start[3];

    Axes() = default;
    explicit Axes(const LocalRay& ray)
    {
        for (int a = 0; a < 3; ++a) {
            o[a] = ray.origin()[a];
            d[a] = ray.direction()[a];
            inv[a] = ray.inverse(a);
            step[a] = ray.step(a);
            up[a] = step[a] > 0 ? 1 : 0;
            const auto whole = std::int64_t(o[a]); // |o| <= kMaxOrigin; floor(o) when o >= 0
            start[a] = whole - std::int64_t(step[a] < 0 && double(whole) == o[a]);
        }
    }
    double cross(int a, std::int64_t b) const { return (double(b) - o[a]) * inv[a]; }

    /// Clips the ray to the grid [0, size)^3: it is inside during
    /// [t, tExit) from t = max(entry, 0). False when that is empty or
    /// starts after maxT (no hit).
    bool clip(std::int64_t size, double maxT, double& t, double& tExit) const
    {
        constexpr double kInf = std::numeric_limits<double>::infinity();
        double tEnter = -kInf;
        tExit = kInf;
        for (int a = 0; a < 3; ++a) {
            if (step[a] == 0) {
                if (!(o[a] >= 0.0 && o[a] < double(size)))
                    return false;
                continue;
            }
            const double t0 = cross(a, 0), t1 = cross(a, size);
            // Times grow along the ray: the smaller of the two is the entry.
            tEnter = std::max(tEnter, std::min(t0, t1));
            tExit = std::min(tExit, std::max(t0, t1));
        }
        t = std::max(tEnter, 0.0);
        return t < tExit && t <= maxT;
    }
};

/// The traversal, on anything that answers probe(cursor, x, y, z) with
/// {solid, level} (OctreeSnapshot, Octree). The hit depends only on which
/// voxels are solid (every step is exact), so both give bitwise the same
/// hits; the nodes skipped on the way may differ.
template <class Source, class Cursor>
std::optional<LocalRayHit> traverse(const Source& snap, const LocalRay& ray, double maxT, Cursor& cursor,
                                    std::uint64_t* steps)
{
    VOXTREE_ASSERT(maxT >= 0.0);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::int64_t size = snap.size();
    const Axes ax(ray);
    const double* o = ax.o;
    const double* d = ax.d;
    const int* step = ax.step;
    const auto cross = [&](int a, std::int64_t b) { return ax.cross(a, b); };
    std::uint64_t visited = 0;
    const auto done = [&](std::optional<LocalRayHit> r) {
        if (steps)
            *steps = visited;
        return r;
    };

    double t = 0.0, tExit = kInf;
    if (!ax.clip(size, maxT, t, tExit))
        return done(std::nullopt);

    std::int64_t v[3];
    for (int a = 0; a < 3; ++a)
        v[a] = ray.voxelAfter(a, t, 0, size - 1);

    for (;;) {
        ++visited;
        const auto p = snap.probe(cursor, std::uint32_t(v[0]), std::uint32_t(v[1]), std::uint32_t(v[2]));
        if (p.solid) {
            return done(enteredHit(v, step, t, cross));
        }
        // Leave the empty node of level p.level containing v, at the
        // earliest of its exit planes; the tied axes step out of it.
        const std::int64_t s = nodeSize(p.level);
        std::int64_t base[3], exitPlane[3];
        double exitAt[3];
        double tNext = kInf;
        for (int a = 0; a < 3; ++a) {
            base[a] = v[a] & ~(s - 1);
            exitPlane[a] = step[a] > 0 ? base[a] + s : base[a];
            exitAt[a] = step[a] != 0 ? cross(a, exitPlane[a]) : kInf;
            tNext = std::min(tNext, exitAt[a]);
        }
        if (!(tNext < tExit) || tNext > maxT)
            return done(std::nullopt);
        for (int a = 0; a < 3; ++a) {
            if (exitAt[a] == tNext) {
                v[a] = step[a] > 0 ? exitPlane[a] : exitPlane[a] - 1;
            } else if (s > 1 && step[a] != 0) {
                // Still inside the node on this axis: the voxel whose
                // [entry, exit) holds tNext, guessed from the position and
                // corrected with the crossing times (LocalRay::voxelAfter).
                const std::int64_t lo = base[a], hi = base[a] + s - 1;
                const double guess = std::floor(o[a] + tNext * d[a]);
                std::int64_t g = !(guess > double(lo)) ? lo : guess >= double(hi) ? hi : std::int64_t(guess);
                if (step[a] > 0) {
                    while (g < hi && cross(a, g + 1) <= tNext)
                        ++g;
                    while (g > lo && cross(a, g) > tNext)
                        --g;
                } else {
                    while (g < hi && cross(a, g + 1) > tNext)
                        ++g;
                    while (g > lo && cross(a, g) <= tNext)
                        --g;
                }
                v[a] = g;
            }
        }
        t = tNext;
    }
}

/// Bits set in a 64-bit word without the popcnt instruction (baseline x86-64).
inline unsigned popcount64(std::uint64_t v)
{
    v = v - ((v >> 1) & 0x5555555555555555ull);
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    v = (v + (v >> 4)) & 0x0F0F0F0F0F0F0F0Full;
    return unsigned((v * 0x0101010101010101ull) >> 56);
}

/// OctreeSnapshot::wideCell() of the cell with 2-bit coordinates x | y << 2 | z << 4.
constexpr std::array<std::uint8_t, 64> kWideCell = [] {
    std::array<std::uint8_t, 64> t{};
    for (unsigned i = 0; i < 64; ++i)
        t[i] = std::uint8_t(OctreeSnapshot::wideCell(i & 3u, (i >> 2) & 3u, (i >> 4) & 3u));
    return t;
}();

/// The bit of the cell with min corner `cell` in a wide node whose cells
/// are 2^cellBits voxels wide.
inline std::uint64_t cellBit(const std::int64_t* cell, int cellBits)
{
    const auto c = [&](int a) { return unsigned(cell[a] >> cellBits) & 3u; };
    return std::uint64_t{1} << kWideCell[c(0) | (c(1) << 2) | (c(2) << 4)];
}

/// The smallest time a step may not reach: a step to tNext ends the walk
/// when tNext >= tExit (the ray leaves the grid) or tNext > maxT, i.e.
/// !(tNext < stepLimit(tExit, maxT)), as maxT's successor is the smallest
/// double above it (maxT >= 0; +0.0 turns -0 into +0; infinity stays).
inline double stepLimit(double tExit, double maxT)
{
    const double m = maxT + 0.0;
    const double above =
        m == std::numeric_limits<double>::infinity() ? m : std::bit_cast<double>(std::bit_cast<std::uint64_t>(m) + 1);
    return std::min(tExit, above);
}

/// The traversal on a snapshot's ray index (OctreeSnapshot::WideNode): a
/// hierarchical DDA that keeps, per level of the path, the current cell and
/// the times at which the ray leaves it on each axis, so a step is one
/// comparison of three times and one bit test, and entering a cell costs
/// three crossings per axis, with no search and no data-dependent loop.
/// Every time is LocalRay::crossing()'s formula and every decision a
/// comparison of such times with the voxelAfter() rule, so the hit is the
/// one the generic traversal (and the brute-force tests) give, bit for bit:
/// - stepping: the axes whose exit time is the earliest step, ties together
///   (through an edge or a corner diagonally);
/// - a cell that steps out of its node steps its parent cell out along the
///   same axes: the node's exit plane is the cell's, so its time is equal,
///   and planes closer than it have smaller times (crossing() is monotonic
///   and distinct planes give distinct times, see LocalRay::kMaxOrigin);
/// - entering a node (4 cells per axis, the ray inside it at t): on a
///   moving axis the cell is given by how many of the 3 inner planes the
///   ray has crossed by t (crossing <= t: it is past the plane, the
///   voxelAfter() rule), and its exit time is one of those crossings or the
///   node's own; on a parallel axis the cell holds floor(origin).
///
/// One walk is one ray's whole state, so that castMany() can advance several
/// in turn: run() stops after each descent into a child node (having
/// prefetched it), so the next ray's work overlaps that cache miss; the
/// decisions do not depend on where the walk stopped, so a hit is the same
/// bit for bit as traverseWideSingle()'s, which makes the same decisions
/// without stopping.
class WideWalk {
public:
    /// Clips the ray and enters the root; false when it is already done
    /// (missed the grid or starts after maxT: no hit).
    /// Bit L of pauseLevels set: the walk pauses after each descent into a
    /// node of level L (wide nodes, or 2 for bricks), having prefetched it.
    bool begin(const OctreeSnapshot& snap, const LocalRay& ray, double maxT, std::uint32_t pauseLevels);
    /// The levels worth pausing at on this snapshot: those whose nodes take
    /// more than kPauseBytes (likely cache misses); pausing costs a save and
    /// a restore of the walk's state, more than a hit in the L2 cache.
    static std::uint32_t pauseLevels(const OctreeSnapshot& snap);
    /// Advances the walk: false after a descent into a child node of a
    /// pause level (the child prefetched), true once it is done (result()).
    bool run();

    /// What the walk reads first when it resumes (to prefetch).
    const void* next() const { return mNext; }
    const std::optional<LocalRayHit>& result() const { return mResult; }
    /// Empty cells skipped (plus the voxel hit, counted in result()).
    std::uint64_t visited() const { return mVisited; }

private:
    static constexpr int kMaxFrames = (kMaxLevels + 2) / 2 + 1;
    /// Frame k of the path: the node of level top - 2k (the last one a
    /// brick, whose cells are voxels), its current cell's min corner and
    /// the times the ray leaves that cell.
    struct Frame {
        const OctreeSnapshot::WideNode* node;
        std::int64_t cell[3];
        double tMax[3];
    };

    static void enter(const Axes& ax, double t, Frame& f, int nodeLevel, const std::int64_t* base,
                      const double* nodeExit);
    static void enterAtStart(const Axes& ax, Frame& f, int nodeLevel);
    bool hitIn(const std::int64_t* cell, std::int64_t s);

    const OctreeSnapshot* mSnap = nullptr;
    const LocalRay* mRay = nullptr;
    Axes mAx;
    double mT = 0.0, mLimit = 0.0;         ///< the time reached, stepLimit()
    int mK = 0, mLevel = 0;                ///< the current frame and its node's level
    const std::uint64_t* mBrick = nullptr; ///< the brick of the last frame, at level 2
    std::uint32_t mPauseLevels = 0;
    const void* mNext = nullptr; ///< the node the walk reads first when it resumes
    std::uint64_t mVisited = 0;
    std::optional<LocalRayHit> mResult;
    Frame mPath[kMaxFrames];
};

/// Into the node of nodeLevel with min corner `base`, which the ray leaves
/// at times nodeExit: the cell holding the ray at t.
inline void WideWalk::enter(const Axes& ax, double t, Frame& f, int nodeLevel, const std::int64_t* base,
                            const double* nodeExit)
{
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::int64_t s = nodeSize(nodeLevel - 2);
    for (int a = 0; a < 3; ++a) {
        if (ax.step[a] == 0) {
            f.cell[a] = ax.start[a] & ~(s - 1);
            f.tMax[a] = kInf;
            continue;
        }
        const double c1 = ax.cross(a, base[a] + s), c2 = ax.cross(a, base[a] + 2 * s),
                     c3 = ax.cross(a, base[a] + 3 * s);
        const int crossed = int(c1 <= t) + int(c2 <= t) + int(c3 <= t);
        const double exits[4] = {nodeExit[a], c1, c2, c3};
        // Moving up the planes come in the order c1, c2, c3; moving down
        // c3, c2, c1, and cell g exits at its min plane.
        // (3 - crossed == crossed ^ 3 for crossed in 0..3.)
        const std::int64_t g = crossed ^ (3 - 3 * ax.up[a]);
        f.cell[a] = base[a] + g * s;
        f.tMax[a] = exits[(g + ax.up[a]) & 3];
    }
}

/// enter() at t = 0 with the ray in the grid: the cell is the one holding
/// Axes::start (the voxel the ray occupies just after t = 0, which is what
/// enter()'s count of crossed planes finds), and its exit time is the
/// crossing of its exit plane, the same plane and formula as enter()'s, so
/// the frame is bitwise enter()'s, for one crossing per axis instead of three
/// and no comparison.
inline void WideWalk::enterAtStart(const Axes& ax, Frame& f, int nodeLevel)
{
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::int64_t s = nodeSize(nodeLevel - 2);
    for (int a = 0; a < 3; ++a) {
        f.cell[a] = ax.start[a] & ~(s - 1);
        f.tMax[a] = ax.step[a] == 0 ? kInf : ax.cross(a, f.cell[a] + ax.up[a] * s);
    }
}

/// The hit in the solid cell [cell, cell + s) per axis, entered at mT.
inline bool WideWalk::hitIn(const std::int64_t* cell, std::int64_t s)
{
    std::int64_t w[3];
    for (int a = 0; a < 3; ++a)
        w[a] = s == 1 ? cell[a] : mAx.step[a] == 0 ? mAx.start[a] : mRay->voxelAfter(a, mT, cell[a], cell[a] + s - 1);
    const Axes& ax = mAx;
    mResult = enteredHit(w, mAx.step, mT, [&](int a, std::int64_t b) { return ax.cross(a, b); });
    return true;
}

std::uint32_t WideWalk::pauseLevels(const OctreeSnapshot& snap)
{
    // Above it the nodes of a level stop fitting this machine's L2 cache
    // (1 MiB per core): 1M random voxels in 1024^3 have 6 MB of level-4
    // wide nodes and 8 MB of bricks, the 2M-voxel shell 0.2 MB and 1.6 MB.
    constexpr std::size_t kPauseBytes = std::size_t{1} << 19;
    std::uint32_t levels = 0;
    if (snap.bricks().size_bytes() > kPauseBytes)
        levels |= 1u << OctreeSnapshot::kBrickLevel;
    for (int level = 4; level < snap.wideTopLevel(); level += 2)
        if (snap.wideNodes(level).size_bytes() > kPauseBytes)
            levels |= 1u << level;
    return levels;
}

inline bool WideWalk::begin(const OctreeSnapshot& snap, const LocalRay& ray, double maxT, std::uint32_t pauseLevels)
{
    VOXTREE_ASSERT(maxT >= 0.0);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    mSnap = &snap;
    mPauseLevels = pauseLevels;
    mRay = &ray;
    mAx = Axes(ray);
    mVisited = 0;
    mResult.reset();
    double tExit = 0.0;
    if (!mAx.clip(snap.size(), maxT, mT, tExit))
        return false;
    mLimit = stepLimit(tExit, maxT);
    const int top = snap.wideTopLevel();
    mPath[0].node = &snap.wideNodes(top)[0];
    mNext = mPath[0].node;
    if (mT == 0.0) {
        enterAtStart(mAx, mPath[0], top);
    } else {
        const std::int64_t zero[3] = {0, 0, 0};
        double rootExit[3];
        for (int a = 0; a < 3; ++a)
            rootExit[a] = mAx.step[a] == 0 ? kInf : mAx.cross(a, mAx.step[a] > 0 ? nodeSize(top) : 0);
        enter(mAx, mT, mPath[0], top, zero, rootExit);
    }
    mK = 0;
    mLevel = top;
    return true;
}

inline bool WideWalk::run()
{
    // The hot state in locals (written back when the walk stops).
    int k = mK, level = mLevel;
    const std::uint64_t* brick = mBrick;
    // The brick's bits: a walk in a brick resumes just after descending.
    std::uint64_t bits = level == OctreeSnapshot::kBrickLevel ? *brick : 0;
    double t = mT;
    const double limit = mLimit;
    std::uint64_t visited = mVisited;
    // A copy: the compiler then knows the path's stores cannot change it.
    const Axes ax = mAx;
    const auto stop = [&] {
        mK = k;
        mLevel = level;
        mBrick = brick;
        mT = t;
        mVisited = visited;
    };
    for (;;) {
        Frame& f = mPath[k];
        if (level > OctreeSnapshot::kBrickLevel) {
            const int cellBits = level - 2;
            const std::uint64_t bit = cellBit(f.cell, cellBits);
            const OctreeSnapshot::WideNode& n = *f.node;
            if (n.occupied & bit) {
                if (n.full & bit) {
                    stop();
                    return hitIn(f.cell, nodeSize(cellBits));
                }
                const std::uint32_t slot = n.first + popcount64((n.occupied & ~n.full) & (bit - 1));
                Frame& child = mPath[k + 1];
                const bool pause = (mPauseLevels >> cellBits) & 1u;
                if (cellBits > OctreeSnapshot::kBrickLevel) {
                    child.node = &mSnap->wideNodes(cellBits)[slot];
                    mNext = child.node;
                } else {
                    brick = &mSnap->bricks()[slot];
                    mNext = brick;
                }
                if (t == 0.0) // only before the first step (see enterAtStart)
                    enterAtStart(ax, child, cellBits);
                else
                    enter(ax, t, child, cellBits, f.cell, f.tMax);
                ++k;
                level = cellBits;
                if (pause) {
                    stop();
                    return false;
                }
                if (level == OctreeSnapshot::kBrickLevel)
                    bits = *brick;
                continue;
            }
        } else if ((bits >> brickBit(std::uint32_t(f.cell[0]), std::uint32_t(f.cell[1]), std::uint32_t(f.cell[2]))) &
                   1u) {
            stop();
            return hitIn(f.cell, 1);
        }
        // An empty cell: leave it at the earliest exit time, the tied axes
        // together, and leave every node it steps out of the same way.
        ++visited;
        const double tNext = std::min(f.tMax[0], std::min(f.tMax[1], f.tMax[2]));
        if (!(tNext < limit)) {
            stop();
            return true; // no hit
        }
        t = tNext;
        for (;;) {
            Frame& g = mPath[k];
            const std::int64_t s = nodeSize(level - 2);
            const auto leave = [&](int a) {
                const std::int64_t before = g.cell[a], after = before + ax.step[a] * s;
                g.cell[a] = after;
                g.tMax[a] = ax.cross(a, after + ax.up[a] * s);
                return before ^ after;
            };
            // The first axis to leave, then any tied with it (rare, so
            // tested once for both and well predicted).
            const double* m = g.tMax;
            const int first = m[1] < m[0] ? (m[2] < m[1] ? 2 : 1) : (m[2] < m[0] ? 2 : 0);
            const int other1 = int(first == 0), other2 = 2 - int(first == 2);
            std::int64_t moved = leave(first);
            if (std::min(g.tMax[other1], g.tMax[other2]) == t) { // a tie
                if (g.tMax[other1] == t)
                    moved |= leave(other1);
                if (g.tMax[other2] == t)
                    moved |= leave(other2);
            }
            if ((moved >> level) == 0)
                break; // still inside the node
            VOXTREE_ASSERT(k > 0);
            --k;
            level += 2;
        }
    }
}

/// One ray, start to end: WideWalk's steps with the whole state in locals
/// (measured 10-25% faster on whole-grid rays than WideWalk run to the end,
/// so the single-ray path keeps its own loop; TestRaycaster checks that
/// both give the brute force's hits).
std::optional<LocalRayHit> traverseWideSingle(const OctreeSnapshot& snap, const LocalRay& ray, double maxT,
                                              std::uint64_t* steps)
{
    VOXTREE_ASSERT(maxT >= 0.0);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::int64_t size = snap.size();
    const Axes ax(ray);
    const int* step = ax.step;
    const std::int64_t* up = ax.up;
    const std::int64_t* start = ax.start;
    const auto cross = [&](int a, std::int64_t b) { return ax.cross(a, b); };
    std::uint64_t visited = 0;
    const auto done = [&](std::optional<LocalRayHit> r) {
        if (steps)
            *steps = visited;
        return r;
    };

    double t = 0.0, tExit = kInf;
    if (!ax.clip(size, maxT, t, tExit))
        return done(std::nullopt);
    const double limit = stepLimit(tExit, maxT);
    const int top = snap.wideTopLevel();

    // The path: frame k is the node of level top - 2k (the last one a
    // brick, whose cells are voxels), its current cell's min corner and
    // the times the ray leaves that cell.
    struct Frame {
        const OctreeSnapshot::WideNode* node;
        std::int64_t cell[3];
        double tMax[3];
    };
    constexpr int kMaxFrames = (kMaxLevels + 2) / 2 + 1;
    Frame path[kMaxFrames];
    const std::span<const std::uint64_t> bricks = snap.bricks();
    std::uint64_t brick = 0;

    // Into the node of nodeLevel with min corner `base`, which the ray
    // leaves at times nodeExit: the cell holding the ray at t.
    const auto enter = [&](Frame& f, int nodeLevel, const std::int64_t* base, const double* nodeExit) {
        const std::int64_t s = nodeSize(nodeLevel - 2);
        for (int a = 0; a < 3; ++a) {
            if (step[a] == 0) {
                f.cell[a] = start[a] & ~(s - 1);
                f.tMax[a] = kInf;
                continue;
            }
            const double c1 = cross(a, base[a] + s), c2 = cross(a, base[a] + 2 * s), c3 = cross(a, base[a] + 3 * s);
            const int crossed = int(c1 <= t) + int(c2 <= t) + int(c3 <= t);
            const double exits[4] = {nodeExit[a], c1, c2, c3};
            // Moving up the planes come in the order c1, c2, c3; moving down
            // c3, c2, c1, and cell g exits at its min plane.
            // (3 - crossed == crossed ^ 3 for crossed in 0..3.)
            const std::int64_t g = crossed ^ (3 - 3 * up[a]);
            f.cell[a] = base[a] + g * s;
            f.tMax[a] = exits[(g + up[a]) & 3];
        }
    };
    // enter() at t = 0 (see WideWalk::enterAtStart).
    const auto enterAtStart = [&](Frame& f, int nodeLevel) {
        const std::int64_t s = nodeSize(nodeLevel - 2);
        for (int a = 0; a < 3; ++a) {
            f.cell[a] = start[a] & ~(s - 1);
            f.tMax[a] = step[a] == 0 ? kInf : cross(a, f.cell[a] + up[a] * s);
        }
    };
    // The hit in the solid cell [cell, cell + s) per axis, entered at t.
    const auto hitIn = [&](const std::int64_t* cell, std::int64_t s) {
        std::int64_t w[3];
        for (int a = 0; a < 3; ++a)
            w[a] = s == 1 ? cell[a] : step[a] == 0 ? start[a] : ray.voxelAfter(a, t, cell[a], cell[a] + s - 1);
        return done(enteredHit(w, step, t, cross));
    };

    path[0].node = &snap.wideNodes(top)[0];
    if (t == 0.0) {
        enterAtStart(path[0], top);
    } else {
        const std::int64_t zero[3] = {0, 0, 0};
        double rootExit[3];
        for (int a = 0; a < 3; ++a)
            rootExit[a] = step[a] == 0 ? kInf : cross(a, step[a] > 0 ? nodeSize(top) : 0);
        enter(path[0], top, zero, rootExit);
    }
    int k = 0, level = top; // the current frame and its node's level
    for (;;) {
        Frame& f = path[k];
        if (level > OctreeSnapshot::kBrickLevel) {
            const int cellBits = level - 2;
            const std::uint64_t bit = cellBit(f.cell, cellBits);
            const OctreeSnapshot::WideNode& n = *f.node;
            if (n.occupied & bit) {
                if (n.full & bit)
                    return hitIn(f.cell, nodeSize(cellBits));
                const std::uint32_t slot = n.first + popcount64((n.occupied & ~n.full) & (bit - 1));
                Frame& child = path[k + 1];
                if (cellBits > OctreeSnapshot::kBrickLevel)
                    child.node = &snap.wideNodes(cellBits)[slot];
                else
                    brick = bricks[slot];
                if (t == 0.0) // only before the first step
                    enterAtStart(child, cellBits);
                else
                    enter(child, cellBits, f.cell, f.tMax);
                ++k;
                level = cellBits;
                continue;
            }
        } else if ((brick >> brickBit(std::uint32_t(f.cell[0]), std::uint32_t(f.cell[1]), std::uint32_t(f.cell[2]))) &
                   1u) {
            return hitIn(f.cell, 1);
        }
        // An empty cell: leave it at the earliest exit time, the tied axes
        // together, and leave every node it steps out of the same way.
        ++visited;
        const double tNext = std::min(f.tMax[0], std::min(f.tMax[1], f.tMax[2]));
        if (!(tNext < limit))
            return done(std::nullopt);
        t = tNext;
        for (;;) {
            Frame& g = path[k];
            const std::int64_t s = nodeSize(level - 2);
            const auto leave = [&](int a) {
                const std::int64_t before = g.cell[a], after = before + step[a] * s;
                g.cell[a] = after;
                g.tMax[a] = cross(a, after + up[a] * s);
                return before ^ after;
            };
            // The first axis to leave, then any tied with it (rare, so
            // tested once for both and well predicted).
            const double* m = g.tMax;
            const int first = m[1] < m[0] ? (m[2] < m[1] ? 2 : 1) : (m[2] < m[0] ? 2 : 0);
            const int other1 = int(first == 0), other2 = 2 - int(first == 2);
            std::int64_t moved = leave(first);
            if (std::min(g.tMax[other1], g.tMax[other2]) == t) { // a tie
                if (g.tMax[other1] == t)
                    moved |= leave(other1);
                if (g.tMax[other2] == t)
                    moved |= leave(other2);
            }
            if ((moved >> level) == 0)
                break; // still inside the node
            VOXTREE_ASSERT(k > 0);
            --k;
            level += 2;
        }
    }
}

/// RayHit in world units from a local hit of `ray` (made from origin).
RayHit worldHit(const GridFrame& frame, const LocalRay& ray, const LocalRayHit& local, glm::dvec3 origin)
{
    const double s = frame.voxelSize();
    RayHit hit{local.voxel, local.normal, local.t * s, origin};
    if (local.t > 0.0) {
        hit.point = origin + ray.direction() * hit.distance;
        // Put the point exactly on the plane of the face entered.
        const Index3 g = frame.toGlobal(local.voxel);
        for (int a = 0; a < 3; ++a)
            if (local.normal[a] != 0) {
                const std::int64_t plane = (a == 0 ? g.x : a == 1 ? g.y : g.z) + (local.normal[a] > 0 ? 1 : 0);
                hit.point[a] = indexToWorldMin(plane, s);
            }
    }
    return hit;
}

} // namespace

Raycaster::Raycaster(const Octree& tree, const GridFrame& frame) : mSnapshot(tree), mFrame(frame) {}

Raycaster::Raycaster(const VoxelGrid& grid) : Raycaster(grid.tree(), grid.frame()) {}

std::optional<LocalRayHit> Raycaster::castLocal(const OctreeSnapshot& snapshot, const LocalRay& ray, double maxT,
                                                OctreeSnapshot::Cursor& /*cursor*/, std::uint64_t* steps)
{
    return traverseWideSingle(snapshot, ray, maxT, steps);
}

void Raycaster::castMany(const OctreeSnapshot& snapshot, std::span<const LocalRay> rays, std::span<const double> maxT,
                         std::span<std::optional<LocalRayHit>> hits, std::uint64_t* steps)
{
    if (hits.size() != rays.size())
        throw Error(Error::Kind::InvalidArgument, "castMany: " + std::to_string(rays.size()) + " rays but room for " +
                                                      std::to_string(hits.size()) + " hits");
    if (maxT.size() != 1 && maxT.size() != rays.size())
        throw Error(Error::Kind::InvalidArgument, "castMany: " + std::to_string(maxT.size()) + " max distances for " +
                                                      std::to_string(rays.size()) + " rays; give one, or one per ray");
    // Enough walks in flight to cover a miss to memory with the others' work
    // (measured on the random scene: 8, 16 and 32 within noise, 4 clearly
    // less; the random rows are mostly compute, see tests/bench/README.md).
    constexpr std::size_t kLanes = 8;
    WideWalk lanes[kLanes];
    const std::uint32_t pause = WideWalk::pauseLevels(snapshot);
    std::size_t rayOf[kLanes];
    std::size_t next = 0, active = 0;
    std::uint64_t visited = 0;
    const auto finish = [&](const WideWalk& w, std::size_t i) {
        hits[i] = w.result();
        visited += w.visited();
    };
    // Starts the next ray that does not end in its set-up in lane l.
    const auto start = [&](std::size_t l) {
        while (next < rays.size()) {
            const std::size_t i = next++;
            if (lanes[l].begin(snapshot, rays[i], maxT[maxT.size() == 1 ? 0 : i], pause)) {
                rayOf[l] = i;
                return true;
            }
            finish(lanes[l], i);
        }
        return false;
    };
    while (active < kLanes && start(active))
        ++active;
    while (active > 0) {
        for (std::size_t l = 0; l < active;) {
            if (!lanes[l].run()) {
                ++l;
                continue;
            }
            finish(lanes[l], rayOf[l]);
            if (start(l)) {
                ++l;
                continue;
            }
            // No rays left: the last lane takes this one's place.
            if (l != --active) {
                lanes[l] = lanes[active];
                rayOf[l] = rayOf[active];
            }
        }
        // The prefetches together: each holds up retirement until its
        // address is translated (a page walk, long in a VM), so issued one
        // per walk they overlap little; in a burst they all go at once.
        for (std::size_t l = 0; l < active; ++l)
            __builtin_prefetch(lanes[l].next());
    }
    if (steps)
        *steps = visited;
}

std::optional<LocalRayHit> Raycaster::castLocal(const Octree& tree, const LocalRay& ray, double maxT,
                                                Octree::Cursor& cursor, std::uint64_t* steps)
{
    return traverse(tree, ray, maxT, cursor, steps);
}

std::optional<RayHit> Raycaster::cast(glm::dvec3 origin, glm::dvec3 direction, double maxDistance) const
{
    checkMaxDistance(maxDistance);
    const LocalRay ray = LocalRay::fromWorld(mFrame, origin, direction);
    OctreeSnapshot::Cursor cursor;
    const auto local = castLocal(mSnapshot, ray, maxDistance / mFrame.voxelSize(), cursor);
    if (!local)
        return std::nullopt;
    return worldHit(mFrame, ray, *local, origin);
}

std::optional<RayHit> raycast(const Octree& tree, const GridFrame& frame, glm::dvec3 origin, glm::dvec3 direction,
                              double maxDistance)
{
    checkMaxDistance(maxDistance);
    const LocalRay ray = LocalRay::fromWorld(frame, origin, direction);
    Octree::Cursor cursor;
    const auto local = Raycaster::castLocal(tree, ray, maxDistance / frame.voxelSize(), cursor);
    if (!local)
        return std::nullopt;
    return worldHit(frame, ray, *local, origin);
}

std::optional<RayHit> raycast(const VoxelGrid& grid, glm::dvec3 origin, glm::dvec3 direction, double maxDistance)
{
    return raycast(grid.tree(), grid.frame(), origin, direction, maxDistance);
}

} // namespace voxtree
