#include "CpuFeatures.h"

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
    /// 3 << 2a for every axis a the ray moves down: a wide walk counts a
    /// cell's local coordinates along the ray (WideFrame::ahead), and
    /// `ahead ^ flip` is the cell's own x | y << 2 | z << 4.
    std::uint32_t flip;

    Axes() = default;
    explicit Axes(const LocalRay& ray)
    {
        flip = 0;
        for (int a = 0; a < 3; ++a) {
            o[a] = ray.origin()[a];
            d[a] = ray.direction()[a];
            inv[a] = ray.inverse(a);
            step[a] = ray.step(a);
            up[a] = std::int64_t(step[a] > 0);
            const auto whole = std::int64_t(o[a]); // |o| <= kMaxOrigin; floor(o) when o >= 0
            // (& rather than &&: no branch on the signs, which vary from ray to ray)
            start[a] = whole - std::int64_t(int(step[a] < 0) & int(double(whole) == o[a]));
            flip |= std::uint32_t(step[a] < 0) * (3u << (2 * a));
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

/// The longest segment whose box segmentBox() clips to the grid: segments of up to
/// 2^(coarseLevel + 1) - 6 voxels have boxes of at most 2^(coarseLevel + 1) - 1
/// voxels a side (4 for the margins, 1 for the floors), which meet at most 3
/// coarse cubes per axis.
inline double clipLimitOf(const OctreeSnapshot& snap)
{
    return double(nodeSize(snap.coarseLevel() + 1) - 6);
}

/// segmentBox()'s answer for a box that reaches outside the grid: lo, hi
/// hold it clipped to the grid, for the coarse map's test only.
constexpr int kClippedBox = 0;

/// The box of the ray's segment [0, maxT] (its end computed as
/// origin + maxT * direction): the voxels within 2 of it on each axis,
/// floor(min(o, e) - 2) to floor(max(o, e) + 2) (inclusive), o and e the
/// segment's ends. Every voxel the walk can hit at a time <= maxT lies in
/// it: the ray occupies, just after a time t in [0, maxT], a voxel that
/// holds a point of the segment on each axis or, at t = maxT or on a start
/// plane it moves down from, its neighbour (it starts in floor(o) or
/// floor(o) - 1, Axes::start, and enters a voxel at a time <= maxT only
/// through a plane between the ends: moving up, plane v <= e; moving down,
/// plane v + 1 >= e); the rounding of a crossing time or of the end point
/// is a tiny fraction of a voxel for origins within LocalRay::kMaxOrigin
/// (< 2^-6 voxel), and the box reaches 1 voxel beyond that. The same holds
/// for a ray entering the grid at t > 0 (clip(): it enters at a point of the
/// segment).
/// Returns, when the box lies in the grid (2 voxels or more inside it on
/// every axis), the smallest even level >= 4 whose node holds the box: then
/// clip() would give t = 0 and a tExit above maxT, and the walk never
/// leaves that node (it would step through one of the node's planes,
/// outside the box). When the box reaches outside the grid but meets it,
/// kClippedBox, with lo, hi the box clipped to the grid (the voxels the walk
/// can hit lie there still; the walk itself clips the ray), when maxT <=
/// clipLimitOf(snap) (then the box spans at most 3 cubes of the
/// coarse map per axis; a longer one would cost more rows than it could
/// save). Otherwise -1 (also for an infinite maxT; a box that misses the
/// grid is left to clip()), lo and hi unset. With kClip false (a caller
/// that does not ask the maps: the clipped box serves nothing else) a box
/// reaching outside the grid is -1 too.
template <bool kClip>
inline int segmentBox(const LocalRay& ray, const OctreeSnapshot& snap, double maxT, std::int64_t* lo, std::int64_t* hi)
{
    const std::int64_t size = snap.size();
    std::uint64_t spread = 0;
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin()[a];
        const double e = o + maxT * ray.direction()[a]; // NaN for 0 * infinity: -1
        const double l = std::min(o, e) - 2.0, h = std::max(o, e) + 2.0;
        if (!(l >= 0.0 && h < double(size))) [[unlikely]] {
            // Near a face of the grid (or outside it): the box clipped, for
            // a segment no longer than clipLimitOf() (also false for NaN).
            if (!kClip || !(maxT <= clipLimitOf(snap)))
                return -1;
            for (int b = 0; b < 3; ++b) {
                const double ob = ray.origin()[b], eb = ob + maxT * ray.direction()[b];
                const double lb = std::min(ob, eb) - 2.0, hb = std::max(ob, eb) + 2.0;
                // (NaN and infinity fail here; so does a box beside the grid.)
                if (!(lb < double(size) && hb >= 0.0 && std::abs(eb) <= LocalRay::kMaxOrigin * 2.0))
                    return -1;
                lo[b] = lb >= 0.0 ? std::int64_t(lb) : 0;
                hi[b] = hb < double(size) ? std::int64_t(hb) : size - 1;
            }
            return kClippedBox;
        }
        // Both in [0, size): truncation is floor, and no unsigned conversion.
        lo[a] = std::int64_t(l);
        hi[a] = std::int64_t(h);
        spread |= std::uint64_t(lo[a] ^ hi[a]);
    }
    const int bits = spread == 0 ? 0 : 64 - __builtin_clzll(spread);
    return std::max(4, bits + (bits & 1));
}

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

/// Bits set in a 64-bit word without the popcnt instruction (baseline
/// x86-64, where std::popcount is a library call). GCC recognises this
/// sequence: in the walks compiled for the bit instructions (VOXTREE_BIT_TARGET
/// below) it is one popcnt.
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

/// The bit of a node's cell with local coordinates x | y << 2 | z << 4:
/// entry c for a wide node (OctreeSnapshot::wideCell()), 64 + c for a
/// brick (brickBit(): c itself), so that one look-up serves both levels.
constexpr std::array<std::uint8_t, 128> kCellBit = [] {
    std::array<std::uint8_t, 128> t{};
    for (unsigned i = 0; i < 64; ++i) {
        t[i] = kWideCell[i];
        t[64 + i] = std::uint8_t(i);
    }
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
/// comparison of three times, one crossing and one bit test, and entering a
/// cell costs three crossings per axis (one on the axis it is entered
/// through), with no search and no data-dependent loop.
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
/// Frame k of a walk's path: the node of level top - 2k (the last one a
/// brick, whose cells are voxels), its current cell's min corner, the times
/// the ray leaves that cell, and the cell's local coordinates in the node
/// (0..3, x | y << 2 | z << 4) counted along the ray (3 - c on an axis it
/// moves down; Axes::flip turns them back), so that a step on axis a adds
/// 1 << 2a and leaves the node exactly when the coordinate there was 3.
struct WideFrame {
    const OctreeSnapshot::WideNode* node;
    std::int64_t cell[3];
    double tMax[3];
    std::uint32_t ahead;
};

constexpr int kMaxWideFrames = (kMaxLevels + 2) / 2 + 1;

/// Axis a of entering the node with min corner `base` (cells 2^cellBits wide),
/// which the ray leaves at nodeExit[a], with the ray inside it at t.
inline void enterAxis(const Axes& ax, double t, WideFrame& f, int cellBits, const std::int64_t* base,
                      const double* nodeExit, int a)
{
    const std::int64_t s = nodeSize(cellBits);
    if (ax.step[a] == 0) {
        f.cell[a] = ax.start[a] & ~(s - 1);
        f.tMax[a] = std::numeric_limits<double>::infinity();
        f.ahead |= (std::uint32_t(ax.start[a] >> cellBits) & 3u) << (2 * a); // not flipped
        return;
    }
    const double c1 = ax.cross(a, base[a] + s), c2 = ax.cross(a, base[a] + 2 * s), c3 = ax.cross(a, base[a] + 3 * s);
    const int crossed = int(c1 <= t) + int(c2 <= t) + int(c3 <= t);
    const double exits[4] = {nodeExit[a], c1, c2, c3};
    // Moving up the planes come in the order c1, c2, c3; moving down
    // c3, c2, c1, and cell g exits at its min plane.
    // (3 - crossed == crossed ^ 3 for crossed in 0..3.)
    const std::int64_t g = crossed ^ (3 - 3 * ax.up[a]);
    f.cell[a] = base[a] + g * s;
    f.tMax[a] = exits[(g + ax.up[a]) & 3];
    f.ahead |= std::uint32_t(crossed) << (2 * a);
}

/// Into the node of nodeLevel with min corner `base`, which the ray leaves
/// at times nodeExit: the cell holding the ray at t. `through` is the axis
/// the ray entered the node through at t (the crossing of its near plane on
/// that axis is t), or -1 when unknown: on that axis no inner plane is
/// crossed yet (their crossings are later: farther planes), so the cell is
/// the near one and its exit the first inner plane's crossing, which is
/// enterAxis()'s result for one crossing instead of three.
inline void enterNode(const Axes& ax, double t, WideFrame& f, int nodeLevel, const std::int64_t* base,
                      const double* nodeExit, int through)
{
    const int cellBits = nodeLevel - 2;
    f.ahead = 0;
    if (through < 0) {
        for (int a = 0; a < 3; ++a)
            enterAxis(ax, t, f, cellBits, base, nodeExit, a);
        return;
    }
    const int a = through;
    const std::int64_t s = nodeSize(cellBits);
    f.cell[a] = base[a] + (3 - 3 * ax.up[a]) * s;              // enterAxis()'s g for crossed = 0
    f.tMax[a] = ax.cross(a, base[a] + (3 - 2 * ax.up[a]) * s); // c1 moving up, c3 moving down
    enterAxis(ax, t, f, cellBits, base, nodeExit, int(a == 0));
    enterAxis(ax, t, f, cellBits, base, nodeExit, 2 - int(a == 2));
}

/// enterNode() at t = 0 with the ray in the grid: the cell is the one
/// holding Axes::start (the voxel the ray occupies just after t = 0, which
/// is what enterAxis()'s count of crossed planes finds), and its exit time
/// is the crossing of its exit plane, the same plane and formula as
/// enterAxis()'s, so the frame is bitwise enterNode()'s, for one crossing per
/// axis instead of three and no comparison.
inline void enterAtStart(const Axes& ax, WideFrame& f, int nodeLevel)
{
    const int cellBits = nodeLevel - 2;
    const std::int64_t s = nodeSize(cellBits);
    std::uint32_t local = 0;
    for (int a = 0; a < 3; ++a) {
        f.cell[a] = ax.start[a] & ~(s - 1);
        f.tMax[a] = ax.step[a] == 0 ? std::numeric_limits<double>::infinity() : ax.cross(a, f.cell[a] + ax.up[a] * s);
        local |= (std::uint32_t(ax.start[a] >> cellBits) & 3u) << (2 * a);
    }
    f.ahead = local ^ ax.flip;
}

/// Steps frame g's cell along axis a (not parallel), one cell of 2^cellBits voxels.
inline void advance(const Axes& ax, WideFrame& g, int cellBits, int a)
{
    g.ahead += 1u << (2 * a);
    g.cell[a] += ax.step[a] * nodeSize(cellBits);
    g.tMax[a] = ax.cross(a, g.cell[a] + ax.up[a] * nodeSize(cellBits));
}

/// The step out of frame g's cell at t = g.tMax[A], the earliest of its
/// exit times: false, the cell stepped along A and any axis tied with it
/// (through an edge or a corner diagonally), or true, one of them leaves
/// the node (g untouched). A is a constant, so that each axis has its own
/// code (no index to compute, well predicted branches).
template <int A> inline bool leavesNode(const Axes& ax, WideFrame& g, int cellBits, double t, bool& tied)
{
    constexpr int B = A == 0 ? 1 : 0, C = A == 2 ? 1 : 2;
    constexpr std::uint32_t kLast = 3u << (2 * A); // coordinate 3 along the ray: the node's last cell
    const double* m = g.tMax;
    if (std::min(m[B], m[C]) == t) { // a tie (rare)
        tied = true;
        const bool tieB = m[B] == t, tieC = m[C] == t;
        const auto last = [&](int a) { return ((g.ahead >> (2 * a)) & 3u) == 3u; };
        if ((g.ahead & kLast) == kLast || (tieB && last(B)) || (tieC && last(C)))
            return true;
        advance(ax, g, cellBits, A);
        if (tieB)
            advance(ax, g, cellBits, B);
        if (tieC)
            advance(ax, g, cellBits, C);
        return false;
    }
    if ((g.ahead & kLast) == kLast)
        return true;
    advance(ax, g, cellBits, A);
    return false;
}

/// Leaves the current (empty) cell of frame k at t, the earliest of its exit
/// times: the axes whose exit time is t step together; when one of them
/// leaves the frame's node, the parent frame steps instead (see above), and
/// so on up. Returns the first axis stepped: one the next cell is entered
/// through. `reusable` receives the last frame that the step left along that
/// axis alone (no tie on the way), or k when there is none: such a frame
/// still holds, on the two other axes, the cell and exit time the ray has
/// just after t (it crossed no plane of theirs at t), and its next node
/// (the same parent's next cell, or below it) has the same planes on those
/// axes, so re-entering it needs only the entry axis (enterNext()).
inline int stepOut(const Axes& ax, WideFrame* path, int& k, int& level, double t, int& reusable)
{
    const int from = k;
    bool tied = false;
    for (;;) {
        WideFrame& g = path[k];
        const double* m = g.tMax;
        const int cellBits = level - 2;
        int first;
        bool out;
        if (m[1] < m[0]) {
            if (m[2] < m[1])
                first = 2, out = leavesNode<2>(ax, g, cellBits, t, tied);
            else
                first = 1, out = leavesNode<1>(ax, g, cellBits, t, tied);
        } else if (m[2] < m[0]) {
            first = 2, out = leavesNode<2>(ax, g, cellBits, t, tied);
        } else {
            first = 0, out = leavesNode<0>(ax, g, cellBits, t, tied);
        }
        if (!out) {
            reusable = tied ? k : from;
            return first;
        }
        VOXTREE_ASSERT(k > 0); // the node is left: its parent cell steps
        --k;
        level += 2;
    }
}

/// Into the node of nodeLevel with min corner `base`, entered at t through
/// axis a, in a frame that stepOut() left reusable: enterNode()'s frame,
/// bitwise (axis a as there; the other two kept, see stepOut()).
inline void enterNext(const Axes& ax, WideFrame& f, int nodeLevel, const std::int64_t* base, int a)
{
    const std::int64_t s = nodeSize(nodeLevel - 2);
    f.cell[a] = base[a] + (3 - 3 * ax.up[a]) * s;
    f.tMax[a] = ax.cross(a, base[a] + (3 - 2 * ax.up[a]) * s);
    f.ahead &= ~(3u << (2 * a));
}

/// Prefetches the first bricks of a level-4 wide node `n` just entered: its
/// partial cells' bricks are contiguous from n.first (Morton order), and
/// 3 cache lines hold 24 of them, more than most nodes have (the shell's
/// level-4 nodes have 18 on average). The walk's descent into one of them,
/// a likely miss on big scenes (their bricks exceed the L2 cache), then
/// overlaps the steps taken before it. A prefetch does not fault, so lines
/// past the array's end are harmless (the addresses are computed as
/// integers: no pointer beyond the array is formed).
inline void prefetchBricks(const OctreeSnapshot& snap, const OctreeSnapshot::WideNode& n)
{
    const std::uintptr_t b = reinterpret_cast<std::uintptr_t>(snap.bricks().data()) + std::uintptr_t{n.first} * 8u;
    __builtin_prefetch(reinterpret_cast<const void*>(b));
    __builtin_prefetch(reinterpret_cast<const void*>(b + 64));
    __builtin_prefetch(reinterpret_cast<const void*>(b + 128));
}

/// The bit of frame f's current cell in the masks of its node, of `level`
/// (a brick's voxels, at kBrickLevel, in brickBit order: kCellBit's upper half).
inline std::uint64_t cellBitOf(const WideFrame& f, const Axes& ax, int level)
{
    const std::uint32_t cell = (f.ahead ^ ax.flip) | (std::uint32_t(level == OctreeSnapshot::kBrickLevel) << 6);
    return std::uint64_t{1} << kCellBit[cell];
}

/// The stored child of n's partial cell `bit`: index n.first + the partial
/// cells before it, in the snapshot's wide nodes or bricks of its level.
inline std::uint32_t childSlot(const OctreeSnapshot::WideNode& n, std::uint64_t bit)
{
    return n.first + popcount64((n.occupied & ~n.full) & (bit - 1));
}

/// castLocal's descent into n's partial cell `bit` (cells of cellBits): the
/// child's node, a wide node (a level-4 one's bricks prefetched, see
/// prefetchBricks()), or the brick written into `brick` as a node whose
/// cells (voxels) are full or empty.
inline const OctreeSnapshot::WideNode* descendInto(const OctreeSnapshot& snap, const OctreeSnapshot::WideNode& n,
                                                   std::uint64_t bit, int cellBits, OctreeSnapshot::WideNode& brick)
{
    const std::uint32_t slot = childSlot(n, bit);
    if (cellBits > OctreeSnapshot::kBrickLevel) {
        const OctreeSnapshot::WideNode* child = &snap.wideNodes(cellBits)[slot];
        if (cellBits == 4)
            prefetchBricks(snap, *child);
        return child;
    }
    brick.occupied = brick.full = snap.bricks()[slot];
    return &brick;
}

/// Nodes of a level taking more bytes than this on a snapshot are likely
/// cache misses (this machine's L2 cache is 1 MiB per core: 1M random
/// voxels in 1024^3 have 6 MB of level-4 wide nodes and 8 MB of bricks, the
/// 2M-voxel shell 0.2 MB and 1.6 MB): castMany pauses a walk after a
/// descent into one (WideWalk).
constexpr std::size_t kColdBytes = std::size_t{1} << 19;

/// Whether the nodes of `level` (2: the bricks; even levels >= 4: wide
/// nodes) exceed kColdBytes on this snapshot.
inline bool coldLevel(const OctreeSnapshot& snap, int level)
{
    return (level == OctreeSnapshot::kBrickLevel ? snap.bricks().size_bytes() : snap.wideNodes(level).size_bytes()) >
           kColdBytes;
}

/// True when no cube of an occupancy map of the snapshot (OctreeSnapshot::
/// coarseRows(), fineRows(): cubes of 2^cube voxels, 2^sideBits per axis)
/// that the box [lo, hi] (voxel indices in the grid, inclusive) overlaps
/// holds a solid voxel: then none lies in the box.
inline bool mapEmpty(const std::uint64_t* rows, int cube, int sideBits, const LocalRay& ray, const std::int64_t* lo,
                     const std::int64_t* hi)
{
    const std::uint64_t row = (~std::uint64_t{0} << (lo[0] >> cube)) & (~std::uint64_t{0} >> (63 - (hi[0] >> cube)));
    const std::int64_t y0 = lo[1] >> cube, y1 = hi[1] >> cube, z0 = lo[2] >> cube, z1 = hi[2] >> cube;
    if (((y1 - y0) | (z1 - z0)) <= 1) {
        // At most 2 x 2 rows (a short segment's box in cubes wider than
        // it): the four together, a row twice when a span is one cube, no
        // branch on the box's shape.
        const std::int64_t r0 = z0 << sideBits, r1 = z1 << sideBits;
        return ((rows[r0 | y0] | rows[r0 | y1] | rows[r1 | y0] | rows[r1 | y1]) & row) == 0;
    }
    // The origin's row first (clamped to the box: the origin may lie
    // outside the grid): a ray starting next to a solid voxel (ambient
    // occlusion's, from a face) fails there at once.
    const std::int64_t oy = std::clamp(std::int64_t(ray.origin()[1]), lo[1], hi[1]) >> cube;
    const std::int64_t oz = std::clamp(std::int64_t(ray.origin()[2]), lo[2], hi[2]) >> cube;
    if ((rows[(oz << sideBits) | oy] & row) != 0)
        return false;
    for (std::int64_t z = z0; z <= z1; ++z)
        for (std::int64_t y = y0; y <= y1; ++y)
            if ((rows[(z << sideBits) | y] & row) != 0)
                return false;
    return true;
}

/// True when the snapshot's occupancy maps rule out a solid voxel in the
/// box [lo, hi] (in the grid): the coarse map, then, where the snapshot has
/// one and the box spans at most 2 coarse cubes on every axis (a short
/// segment's box: the case the fine map is for; a longer one, ambient
/// occlusion's rays from a solid face among them, would rarely pass it and
/// pay its rows), the fine map.
inline bool boxEmpty(const OctreeSnapshot& snap, const LocalRay& ray, const std::int64_t* lo, const std::int64_t* hi)
{
    const int cube = snap.coarseLevel();
    if (mapEmpty(snap.coarseRows().data(), cube, snap.coarseSideBits(), ray, lo, hi))
        return true;
    const bool small = (((hi[0] >> cube) - (lo[0] >> cube)) | ((hi[1] >> cube) - (lo[1] >> cube)) |
                        ((hi[2] >> cube) - (lo[2] >> cube))) <= 1;
    return small && !snap.fineRows().empty() &&
           mapEmpty(snap.fineRows().data(), snap.fineLevel(), snap.fineSideBits(), ray, lo, hi);
}

/// The leap through empty space before a walk from the root (a ray the
/// walk clips to the grid: a whole-grid or infinite one, or one from
/// outside), on snapshots with fine cube distances
/// (OctreeSnapshot::fineDistances()): from t, the ray in the grid, while
/// the fine cube holding its point at t lies at a distance D >= 2 from any
/// solid one, t moves to where the ray leaves the cubes within D - 1 of that
/// one (all empty), each such leap counted as one cell visited. The ray
/// occupies, just after t, a voxel within one voxel of the point (rounding
/// is a tiny fraction of one, see segmentBox()), so in that box of cubes,
/// which it then leaves only through one of the box's far planes, at a
/// crossing time: until then it passes no solid voxel, and the walk started
/// at the leap's end (enterNode() from the root, as for a ray entering the
/// grid there) finds the same first hit, bit for bit (its entry time is a
/// crossing of that voxel's own near plane, as without the leap). A far
/// plane lies at least a cube (2^fineLevel() voxels) beyond the point, so
/// each leap moves forward. Returns the time reached (t itself when the
/// first cube is too near); at or past `limit` (stepLimit()) the ray misses.
inline double leapThroughEmptySpace(const OctreeSnapshot& snap, const Axes& ax, double t, double limit,
                                    std::uint64_t& visited)
{
    if (snap.fineDistances().empty())
        return t;
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const int cube = snap.fineLevel();
    const std::int64_t last = (std::int64_t{1} << snap.fineSideBits()) - 1;
    while (t < limit) {
        std::int64_t c[3];
        for (int a = 0; a < 3; ++a) {
            const double p = ax.o[a] + t * ax.d[a]; // in the grid, up to rounding
            c[a] = std::clamp(p > 0.0 ? std::int64_t(p) >> cube : 0, std::int64_t{0}, last);
        }
        const unsigned d = snap.fineDistance(std::uint32_t(c[0]), std::uint32_t(c[1]), std::uint32_t(c[2]));
        if (d < 2)
            break;
        const std::int64_t r = std::int64_t(d) - 1;
        double next = kInf;
        for (int a = 0; a < 3; ++a)
            if (ax.step[a] != 0) // the far plane: moving up c + r + 1, moving down c - r (in cubes)
                next = std::min(next, ax.cross(a, (c[a] - r + ax.up[a] * (2 * r + 1)) * nodeSize(cube)));
        t = next;
        ++visited;
    }
    return t;
}

/// Where a walk starts, found before anything else of the ray is set up.
/// For a ray with a finite segment whose box meets the grid (segmentBox()
/// >= 0): the box is looked up in the snapshot's occupancy maps
/// (mapsRuleOut()); then, when it lies inside the grid, the path is
/// followed down the cells holding the box (which hold the start voxel: the
/// box lies in one cell of each level above `inside`) to the node of level
/// `inside`; a box clipped by the grid walks from the root.
struct SegmentStart {
    enum class Kind { Walk, Miss, Full };
    Kind kind = Kind::Walk;
    /// segmentBox()'s level, or -1: the walk clips the ray to the grid.
    int inside = -1;
    /// Kind::Walk: the node to start in, of `level` (the root when inside
    /// is -1; above `inside` when the descent stopped before a pause level);
    /// Kind::Full: the node whose cell holding the start voxel is full.
    const OctreeSnapshot::WideNode* node = nullptr;
    int level = 0;
};

/// The occupancy maps' test of a segment's box (lo, hi: segmentBox() gave
/// a level or kClippedBox): true when they rule out a solid voxel in it. (Not
/// worth a look when 3/4 of the coarse map's cubes or more hold voxels:
/// boxes are then rarely empty, and the test would fail at a cost.)
[[gnu::always_inline]] inline bool mapsRuleOut(const OctreeSnapshot& snap, const LocalRay& ray, const std::int64_t* lo,
                                               const std::int64_t* hi)
{
    const std::uint64_t cubes = std::uint64_t{1} << (3 * snap.coarseSideBits());
    if (!(snap.coarseSolidCubes() * 4 < cubes * 3))
        return false;
    return boxEmpty(snap, ray, lo, hi);
}

/// A segment's box: segmentBox()'s level (or kClippedBox, or -1) and box.
struct SegmentBox {
    int inside = -1;
    std::int64_t lo[3], hi[3];
};

/// The start after the maps' test (when the box lies in the grid, the
/// descent down the cells holding it): Kind::Miss when the start voxel lies
/// in an empty cell of a level above `inside` (one cell visited, as the
/// walk counts it). The descent stops above a level of pauseLevels
/// (castMany's: run() reads that node after prefetching it).
[[gnu::always_inline]] inline SegmentStart segmentDescent(const OctreeSnapshot& snap, const SegmentBox& box,
                                                          std::uint32_t pauseLevels)
{
    SegmentStart s;
    s.level = snap.wideTopLevel();
    s.node = &snap.wideNodes(s.level)[0];
    if (box.inside < 4)
        return s; // no box, or one clipped by the grid: the walk from the root, clipping (inside = -1)
    s.inside = box.inside;
    for (; s.level > s.inside && !((pauseLevels >> (s.level - 2)) & 1u); s.level -= 2) {
        const int cellBits = s.level - 2;
        const std::uint64_t bit = cellBit(box.lo, cellBits);
        const OctreeSnapshot::WideNode& n = *s.node;
        if (!(n.occupied & bit)) {
            s.kind = SegmentStart::Kind::Miss;
            return s;
        }
        if (n.full & bit) {
            s.kind = SegmentStart::Kind::Full;
            return s;
        }
        s.node = &snap.wideNodes(cellBits)[childSlot(n, bit)];
    }
    return s;
}

/// Kind::Miss also when the maps rule out a solid voxel in the box (counted
/// as one cell visited). With kMaps false they are not asked (a ray
/// starting beside a solid voxel: its box holds that voxel, so they never
/// rule it out; for any ray the walk then finds the same hit, as the maps
/// rule out only boxes holding nothing the walk could hit).
template <bool kMaps>
[[gnu::always_inline]] inline SegmentStart segmentStart(const OctreeSnapshot& snap, const LocalRay& ray, double maxT,
                                                        std::uint32_t pauseLevels)
{
    SegmentBox box;
    box.inside = segmentBox<kMaps>(ray, snap, maxT, box.lo, box.hi);
    if (kMaps && box.inside >= 0 && mapsRuleOut(snap, ray, box.lo, box.hi)) {
        SegmentStart s;
        s.kind = SegmentStart::Kind::Miss;
        return s;
    }
    return segmentDescent(snap, box, pauseLevels);
}

/// One walk is one ray's whole state, so that castMany() can advance several
/// in turn: run() stops after each descent into a child node (having
/// prefetched it), so the next ray's work overlaps that cache miss; the
/// decisions do not depend on where the walk stopped, so a hit is the same
/// bit for bit as traverseWideSingle()'s, which makes the same decisions
/// without stopping.
class WideWalk {
public:
    /// Clips the ray and enters the root; false when it is already done
    /// (missed the grid, starts after maxT, or ends in its first cell).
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
    bool hitIn(const std::int64_t* cell, std::int64_t s);

    const OctreeSnapshot* mSnap = nullptr;
    const LocalRay* mRay = nullptr;
    Axes mAx;
    double mT = 0.0, mLimit = 0.0;         ///< the time reached, stepLimit()
    int mK = 0, mLevel = 0;                ///< the current frame and its node's level
    int mThrough = -1;                     ///< the axis the current cell was entered through, or -1
    int mReusable = 0;                     ///< see stepOut()
    const std::uint64_t* mBrick = nullptr; ///< the brick of the last frame, at level 2
    /// That brick as the frame's node: its voxels are full or empty cells.
    OctreeSnapshot::WideNode mBrickNode;
    std::uint32_t mPauseLevels = 0;
    const void* mNext = nullptr; ///< the node the walk reads first when it resumes
    std::uint64_t mVisited = 0;
    std::optional<LocalRayHit> mResult;
    WideFrame mPath[kMaxWideFrames];
};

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
    std::uint32_t levels = 0;
    if (coldLevel(snap, OctreeSnapshot::kBrickLevel))
        levels |= 1u << OctreeSnapshot::kBrickLevel;
    for (int level = 4; level < snap.wideTopLevel(); level += 2)
        if (coldLevel(snap, level))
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
    mVisited = 0;
    mResult.reset();
    mT = 0.0;
    mThrough = -1;
    mReusable = 0;
    // As traverseWideSingle(), but the descent to the segment's node stops
    // above a pause level when the segment is not tested (its node may miss
    // the cache: run() reads it after the prefetch).
    const SegmentStart start = segmentStart<true>(snap, ray, maxT, pauseLevels);
    if (start.kind == SegmentStart::Kind::Miss) {
        ++mVisited;
        return false; // no hit
    }
    mAx = Axes(ray);
    const OctreeSnapshot::WideNode* node = start.node;
    const int level = start.level;
    if (start.kind == SegmentStart::Kind::Full) {
        const std::int64_t s = nodeSize(level - 2);
        const std::int64_t cell[3] = {mAx.start[0] & ~(s - 1), mAx.start[1] & ~(s - 1), mAx.start[2] & ~(s - 1)};
        hitIn(cell, s);
        return false;
    }
    if (start.inside >= 0) {
        mLimit = stepLimit(kInf, maxT);
        mPath[0].node = node;
        enterAtStart(mAx, mPath[0], level);
    } else {
        double tExit = 0.0;
        if (!mAx.clip(snap.size(), maxT, mT, tExit))
            return false;
        mLimit = stepLimit(tExit, maxT);
        mT = leapThroughEmptySpace(snap, mAx, mT, mLimit, mVisited);
        if (!(mT < mLimit))
            return false;
        mPath[0].node = node;
        if (mT == 0.0) {
            enterAtStart(mAx, mPath[0], level);
        } else {
            const std::int64_t zero[3] = {0, 0, 0};
            double rootExit[3];
            for (int a = 0; a < 3; ++a)
                rootExit[a] = mAx.step[a] == 0 ? kInf : mAx.cross(a, mAx.step[a] > 0 ? nodeSize(level) : 0);
            enterNode(mAx, mT, mPath[0], level, zero, rootExit, -1);
        }
    }
    mNext = node;
    mK = 0;
    mLevel = level;
    return true;
}

inline bool WideWalk::run()
{
    // The hot state in locals (written back when the walk stops).
    int k = mK, level = mLevel, through = mThrough, reusable = mReusable;
    const std::uint64_t* brick = mBrick;
    if (level == OctreeSnapshot::kBrickLevel) {
        // A walk in a brick resumes just after descending (and may have
        // been copied to another lane since: point the frame at this one).
        mBrickNode.occupied = mBrickNode.full = *brick;
        mPath[k].node = &mBrickNode;
    }
    double t = mT;
    const double limit = mLimit;
    std::uint64_t visited = mVisited;
    // A copy: the compiler then knows the path's stores cannot change it.
    const Axes& __restrict ax = mAx;
    const auto stop = [&] {
        mK = k;
        mLevel = level;
        mThrough = through;
        mReusable = reusable;
        mBrick = brick;
        mT = t;
        mVisited = visited;
    };
    for (;;) {
        WideFrame& f = mPath[k];
        const std::uint64_t bit = cellBitOf(f, ax, level);
        const OctreeSnapshot::WideNode& n = *f.node;
        if (n.occupied & bit) {
            const int cellBits = level - 2;
            if (n.full & bit) { // (every solid voxel of a brick)
                stop();
                return hitIn(f.cell, nodeSize(cellBits));
            }
            {
                const std::uint32_t slot = childSlot(n, bit);
                WideFrame& child = mPath[k + 1];
                const bool pause = (mPauseLevels >> cellBits) & 1u;
                if (cellBits > OctreeSnapshot::kBrickLevel) {
                    child.node = &mSnap->wideNodes(cellBits)[slot];
                    mNext = child.node;
                } else {
                    brick = &mSnap->bricks()[slot];
                    mNext = brick;
                    child.node = &mBrickNode;
                }
                if (t == 0.0) // only before the first step (see enterAtStart)
                    enterAtStart(ax, child, cellBits);
                else if (k + 1 <= reusable)
                    enterNext(ax, child, cellBits, f.cell, through);
                else
                    enterNode(ax, t, child, cellBits, f.cell, f.tMax, through);
                ++k;
                level = cellBits;
                if (pause) {
                    stop();
                    return false;
                }
                if (level == OctreeSnapshot::kBrickLevel)
                    mBrickNode.occupied = mBrickNode.full = *brick;
                continue;
            }
        }
        // An empty cell: leave it at the earliest exit time.
        ++visited;
        const double tNext = std::min(f.tMax[0], std::min(f.tMax[1], f.tMax[2]));
        if (!(tNext < limit)) {
            stop();
            return true; // no hit
        }
        t = tNext;
        through = stepOut(ax, mPath, k, level, t, reusable);
    }
}

/// One ray, start to end: WideWalk's steps with the whole state in locals
/// (measured 10-25% faster on whole-grid rays than WideWalk run to the end,
/// so the single-ray path keeps its own loop; TestRaycaster checks that
/// both give the brute force's hits).
/// kMaps false: no occupancy-map test (segmentStart()), the same hit.
template <bool kMaps>
[[gnu::flatten]] std::optional<LocalRayHit> traverseWideSingle(const OctreeSnapshot& snap, const LocalRay& ray,
                                                               double maxT, std::uint64_t* steps)
{
    VOXTREE_ASSERT(maxT >= 0.0);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::uint64_t visited = 0;
    const auto done = [&](std::optional<LocalRayHit> r) {
        if (steps)
            *steps = visited;
        return r;
    };
    // A finite segment whose surroundings the occupancy maps rule out ends
    // here; one inside the grid goes down the cells holding it
    // (segmentStart()), before the rest of the ray is set up.
    const SegmentStart start = segmentStart<kMaps>(snap, ray, maxT, 0u);
    if (start.kind == SegmentStart::Kind::Miss) {
        ++visited;
        return done(std::nullopt);
    }
    const std::int64_t size = snap.size();
    const Axes ax(ray);
    const int* step = ax.step;
    const auto cross = [&](int a, std::int64_t b) { return ax.cross(a, b); };
    double t = 0.0;
    // The hit in the solid cell [cell, cell + s) per axis, entered at t.
    const auto hitIn = [&](const std::int64_t* cell, std::int64_t s) {
        std::int64_t w[3];
        for (int a = 0; a < 3; ++a)
            w[a] = s == 1 ? cell[a] : step[a] == 0 ? ax.start[a] : ray.voxelAfter(a, t, cell[a], cell[a] + s - 1);
        return done(enteredHit(w, step, t, cross));
    };

    WideFrame path[kMaxWideFrames];
    int level = start.level; // of frame k's node
    if (start.kind == SegmentStart::Kind::Full) {
        const std::int64_t s = nodeSize(level - 2);
        const std::int64_t cell[3] = {ax.start[0] & ~(s - 1), ax.start[1] & ~(s - 1), ax.start[2] & ~(s - 1)};
        return hitIn(cell, s);
    }
    double limit = 0.0;
    path[0].node = start.node;
    if (start.inside >= 0) {
        // The nodes of the levels above hold the whole segment: the walk
        // would never leave their start cells (see segmentBox()), so they
        // get no frame and no exit times.
        limit = stepLimit(kInf, maxT); // tExit > maxT
        enterAtStart(ax, path[0], level);
    } else {
        double tExit = kInf;
        if (!ax.clip(size, maxT, t, tExit))
            return done(std::nullopt);
        limit = stepLimit(tExit, maxT);
        t = leapThroughEmptySpace(snap, ax, t, limit, visited);
        if (!(t < limit))
            return done(std::nullopt);
        if (t == 0.0) {
            enterAtStart(ax, path[0], level);
        } else {
            const std::int64_t zero[3] = {0, 0, 0};
            double rootExit[3];
            for (int a = 0; a < 3; ++a)
                rootExit[a] = step[a] == 0 ? kInf : cross(a, step[a] > 0 ? nodeSize(level) : 0);
            enterNode(ax, t, path[0], level, zero, rootExit, -1);
        }
    }
    OctreeSnapshot::WideNode brick; // the last frame's brick as its node: voxels are full or empty cells
    int k = 0, through = -1;        // the current frame, the axis its cell was entered through
    int reusable = 0;               // see stepOut()
    if (t == 0.0) {
        // Down the start cells (before the first step, enterAtStart()), so
        // that the loop below has no test of t == 0 in its descents.
        for (;;) {
            const WideFrame& f = path[k];
            const std::uint64_t bit = cellBitOf(f, ax, level);
            const OctreeSnapshot::WideNode& n = *f.node;
            if (!(n.occupied & bit))
                break; // the loop below tests it again and steps out of it
            const int cellBits = level - 2;
            if (n.full & bit)
                return hitIn(f.cell, nodeSize(cellBits));
            WideFrame& child = path[k + 1];
            child.node = descendInto(snap, n, bit, cellBits, brick);
            enterAtStart(ax, child, cellBits);
            ++k;
            level = cellBits;
        }
    }
    for (;;) {
        WideFrame& f = path[k];
        const std::uint64_t bit = cellBitOf(f, ax, level);
        const OctreeSnapshot::WideNode& n = *f.node;
        if (n.occupied & bit) {
            const int cellBits = level - 2;
            if (n.full & bit) // (every solid voxel of a brick)
                return hitIn(f.cell, nodeSize(cellBits));
            WideFrame& child = path[k + 1];
            child.node = descendInto(snap, n, bit, cellBits, brick);
            if (k + 1 <= reusable) // t > 0 (see above)
                enterNext(ax, child, cellBits, f.cell, through);
            else
                enterNode(ax, t, child, cellBits, f.cell, f.tMax, through);
            ++k;
            level = cellBits;
            continue;
        }
        // An empty cell: leave it at the earliest exit time.
        ++visited;
        const double tNext = std::min(f.tMax[0], std::min(f.tMax[1], f.tMax[2]));
        if (!(tNext < limit))
            return done(std::nullopt);
        t = tNext;
        through = stepOut(ax, path, k, level, t, reusable);
    }
}

/// castMany()'s walks: the rays in turn, a few (kLanes) interleaved.
[[gnu::always_inline]] inline void castWalks(const OctreeSnapshot& snapshot, std::span<const LocalRay> rays,
                                             std::span<const double> maxT, std::span<std::optional<LocalRayHit>> hits,
                                             std::uint64_t* steps)
{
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

/// The walks compiled twice: as plain x86-64, and a second time for the
/// bit instructions (VOXTREE_BIT_TARGET: popcnt, lzcnt, BMI1, BMI2; no FMA, no
/// AVX, so that every time is rounded as in the first, bit for bit), taken
/// where the CPU has them (CpuFeatures::bitInstructions()). flatten inlines
/// the whole walk into each, so the second's child slots are one popcnt
/// (GCC turns popcount64()'s shifts and masks into it where the target
/// has it), segmentBox()'s count of leading zeros one lzcnt, and its
/// shifts BMI2's.
#if defined(__x86_64__) && defined(__GNUC__)
#define VOXTREE_BIT_TARGET __attribute__((target("popcnt,lzcnt,bmi,bmi2"), flatten))
constexpr bool kHaveBitTarget = true;
#else
#define VOXTREE_BIT_TARGET [[gnu::flatten]]
constexpr bool kHaveBitTarget = false;
#endif

/// Whether castLocal() and castMany() take the bit instructions' walks. (A ray cast by another file's static
/// initializer before this one runs sees false, the plain walks: the same hits.)
const bool gBitWalks = kHaveBitTarget && CpuFeatures::bitInstructions();

VOXTREE_BIT_TARGET std::optional<LocalRayHit> traverseWideSingleBits(const OctreeSnapshot& snap, const LocalRay& ray,
                                                                     double maxT, std::uint64_t* steps)
{
    return traverseWideSingle<true>(snap, ray, maxT, steps);
}

VOXTREE_BIT_TARGET void castWalksBits(const OctreeSnapshot& snapshot, std::span<const LocalRay> rays,
                                      std::span<const double> maxT, std::span<std::optional<LocalRayHit>> hits,
                                      std::uint64_t* steps)
{
    castWalks(snapshot, rays, maxT, hits, steps);
}

[[gnu::flatten]] void castWalksPlain(const OctreeSnapshot& snapshot, std::span<const LocalRay> rays,
                                     std::span<const double> maxT, std::span<std::optional<LocalRayHit>> hits,
                                     std::uint64_t* steps)
{
    castWalks(snapshot, rays, maxT, hits, steps);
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
    if (gBitWalks)
        return traverseWideSingleBits(snapshot, ray, maxT, steps);
    return traverseWideSingle<true>(snapshot, ray, maxT, steps);
}

std::optional<LocalRayHit> Raycaster::castLocalBesideSolid(const OctreeSnapshot& snapshot, const LocalRay& ray,
                                                           double maxT, std::uint64_t* steps)
{
    // Always the plain walk: ambient occlusion's rays (its only caller)
    // ran 3-5% slower on the popcnt one in voxtree-bench-ao, for 2.8% fewer
    // instructions (tests/bench/README.md, rays10).
    return traverseWideSingle<false>(snapshot, ray, maxT, steps);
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
    if (gBitWalks)
        castWalksBits(snapshot, rays, maxT, hits, steps);
    else
        castWalksPlain(snapshot, rays, maxT, hits, steps);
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
