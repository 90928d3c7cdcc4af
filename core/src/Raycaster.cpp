#include <voxtree/Error.h>
#include <voxtree/Octree.h>
#include <voxtree/Raycaster.h>
#include <voxtree/VoxelGrid.h>

#include <algorithm>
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
    // The ray's per-axis data in locals; cross() is LocalRay::crossing()'s
    // formula operation for operation, so every time below is bitwise the
    // one LocalRay (and the brute-force tests) compute.
    double o[3], d[3], inv[3];
    int step[3];
    for (int a = 0; a < 3; ++a) {
        o[a] = ray.origin()[a];
        d[a] = ray.direction()[a];
        inv[a] = ray.inverse(a);
        step[a] = ray.step(a);
    }
    const auto cross = [&](int a, std::int64_t b) { return (double(b) - o[a]) * inv[a]; };
    std::uint64_t visited = 0;
    const auto done = [&](std::optional<LocalRayHit> r) {
        if (steps)
            *steps = visited;
        return r;
    };

    // Clip to the grid: the ray is inside during [tEnter, tExit).
    double tEnter = -kInf, tExit = kInf;
    for (int a = 0; a < 3; ++a) {
        if (step[a] == 0) {
            if (!(o[a] >= 0.0 && o[a] < double(size)))
                return done(std::nullopt);
            continue;
        }
        const double t0 = cross(a, 0), t1 = cross(a, size);
        tEnter = std::max(tEnter, step[a] > 0 ? t0 : t1);
        tExit = std::min(tExit, step[a] > 0 ? t1 : t0);
    }
    double t = std::max(tEnter, 0.0);
    if (!(t < tExit) || t > maxT)
        return done(std::nullopt);

    std::int64_t v[3];
    for (int a = 0; a < 3; ++a)
        v[a] = ray.voxelAfter(a, t, 0, size - 1);

    for (;;) {
        ++visited;
        const auto p = snap.probe(cursor, std::uint32_t(v[0]), std::uint32_t(v[1]), std::uint32_t(v[2]));
        if (p.solid) {
            LocalRayHit hit{{v[0], v[1], v[2]}, glm::ivec3(0), t};
            if (t > 0.0) {
                // The face entered: the smallest axis whose entry time is t.
                for (int a = 0; a < 3; ++a)
                    if (step[a] != 0 && cross(a, step[a] > 0 ? v[a] : v[a] + 1) == t) {
                        hit.normal[a] = -step[a];
                        break;
                    }
                VOXTREE_ASSERT(hit.normal != glm::ivec3(0));
            }
            return done(hit);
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

/// The traversal on a snapshot's ray index (OctreeSnapshot::WideNode): a
/// hierarchical DDA that keeps, per level of the path, the current cell and
/// the times at which the ray leaves it on each axis, so a step is one
/// comparison of three times, one crossing and one bit test, and a cell
/// keeps its position on the axes it did not step along. Every time is
/// LocalRay::crossing()'s formula and every decision a comparison of such
/// times with the voxelAfter() rule, so the hit is the one the generic
/// traversal (and the brute-force tests) give, bit for bit:
/// - stepping: the axes whose exit time is the earliest step, ties together
///   (through an edge or a corner diagonally);
/// - a cell that steps out of its node steps its parent cell out along the
///   same axes: the node's exit plane is the cell's, so its time is equal,
///   and planes closer than it have smaller times (crossing() is monotonic
///   and distinct planes give distinct times, see LocalRay::kMaxOrigin);
/// - entering an occupied cell: the child cell on each axis is the one
///   whose [entry, exit) holds t, found from the position and corrected with
///   crossing times as voxelAfter() does.
std::optional<LocalRayHit> traverseWide(const OctreeSnapshot& snap, const LocalRay& ray, double maxT,
                                        std::uint64_t* steps)
{
    VOXTREE_ASSERT(maxT >= 0.0);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const std::int64_t size = snap.size();
    double o[3], d[3], inv[3];
    int step[3];
    for (int a = 0; a < 3; ++a) {
        o[a] = ray.origin()[a];
        d[a] = ray.direction()[a];
        inv[a] = ray.inverse(a);
        step[a] = ray.step(a);
    }
    const auto cross = [&](int a, std::int64_t b) { return (double(b) - o[a]) * inv[a]; };
    std::uint64_t visited = 0;
    const auto done = [&](std::optional<LocalRayHit> r) {
        if (steps)
            *steps = visited;
        return r;
    };

    double tEnter = -kInf, tExit = kInf;
    for (int a = 0; a < 3; ++a) {
        if (step[a] == 0) {
            if (!(o[a] >= 0.0 && o[a] < double(size)))
                return done(std::nullopt);
            continue;
        }
        const double t0 = cross(a, 0), t1 = cross(a, size);
        tEnter = std::max(tEnter, step[a] > 0 ? t0 : t1);
        tExit = std::min(tExit, step[a] > 0 ? t1 : t0);
    }
    double t = std::max(tEnter, 0.0);
    if (!(t < tExit) || t > maxT)
        return done(std::nullopt);
    std::int64_t v[3]; // the voxel at t while no step has been taken
    for (int a = 0; a < 3; ++a)
        v[a] = ray.voxelAfter(a, t, 0, size - 1);
    bool moved = false;

    // The hit in the solid cell [cell, cell + s) per axis, entered at t.
    const auto hitIn = [&](const std::int64_t* cell, std::int64_t s) {
        LocalRayHit hit{{v[0], v[1], v[2]}, glm::ivec3(0), t};
        std::int64_t w[3] = {v[0], v[1], v[2]};
        if (moved)
            for (int a = 0; a < 3; ++a)
                w[a] = s == 1 ? cell[a] : ray.voxelAfter(a, t, cell[a], cell[a] + s - 1);
        hit.voxel = {w[0], w[1], w[2]};
        if (t > 0.0) {
            for (int a = 0; a < 3; ++a)
                if (step[a] != 0 && cross(a, step[a] > 0 ? w[a] : w[a] + 1) == t) {
                    hit.normal[a] = -step[a];
                    break;
                }
            VOXTREE_ASSERT(hit.normal != glm::ivec3(0));
        }
        return done(hit);
    };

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
    const int top = snap.wideTopLevel();
    const std::span<const std::uint64_t> bricks = snap.bricks();
    std::uint64_t brick = 0;
    int k = 0, level = top; // the current frame and its node's level
    const auto enter = [&](Frame& f, int nodeLevel, const std::int64_t* parentCell) {
        // The cell of the node at nodeLevel (min corner parentCell) that holds t.
        const int cellBits = nodeLevel - 2;
        const std::int64_t s = nodeSize(cellBits);
        for (int a = 0; a < 3; ++a) {
            std::int64_t c;
            if (!moved || step[a] == 0) {
                c = v[a] & ~(s - 1);
            } else {
                const std::int64_t lo = parentCell[a];
                const double guess = std::floor(o[a] + t * d[a]);
                const double hiEdge = double(lo + 4 * s - 1);
                std::int64_t g = !(guess > double(lo)) ? 0
                                 : guess >= hiEdge     ? 3
                                                       : (std::int64_t(guess) - lo) >> cellBits;
                if (step[a] > 0) {
                    while (g < 3 && cross(a, lo + (g + 1) * s) <= t)
                        ++g;
                    while (g > 0 && cross(a, lo + g * s) > t)
                        --g;
                } else {
                    while (g < 3 && cross(a, lo + (g + 1) * s) > t)
                        ++g;
                    while (g > 0 && cross(a, lo + g * s) <= t)
                        --g;
                }
                c = lo + g * s;
            }
            f.cell[a] = c;
            f.tMax[a] = step[a] == 0 ? kInf : cross(a, step[a] > 0 ? c + s : c);
        }
    };
    {
        const std::int64_t zero[3] = {0, 0, 0};
        path[0].node = &snap.wideNodes(top)[0];
        enter(path[0], top, zero);
    }
    for (;;) {
        Frame& f = path[k];
        const int cellBits = level - 2;
        bool occupied;
        if (level > OctreeSnapshot::kBrickLevel) {
            const unsigned m = OctreeSnapshot::wideCell(
                unsigned(f.cell[0] >> cellBits), unsigned(f.cell[1] >> cellBits), unsigned(f.cell[2] >> cellBits));
            const std::uint64_t bit = std::uint64_t{1} << m;
            occupied = f.node->occupied & bit;
            if (occupied) {
                if (f.node->full & bit)
                    return hitIn(f.cell, nodeSize(cellBits));
                const std::uint64_t partial = f.node->occupied & ~f.node->full;
                const std::uint32_t slot = f.node->first + popcount64(partial & (bit - 1));
                Frame& child = path[k + 1];
                if (level - 2 > OctreeSnapshot::kBrickLevel)
                    child.node = &snap.wideNodes(level - 2)[slot];
                else
                    brick = bricks[slot];
                enter(child, level - 2, f.cell);
                ++k;
                level -= 2;
                continue;
            }
        } else {
            occupied =
                (brick >> brickBit(std::uint32_t(f.cell[0]), std::uint32_t(f.cell[1]), std::uint32_t(f.cell[2]))) & 1u;
            if (occupied)
                return hitIn(f.cell, 1);
        }
        // An empty cell: leave it at the earliest exit time, the tied axes
        // together, and leave every node it steps out of the same way.
        ++visited;
        const double tNext = std::min({f.tMax[0], f.tMax[1], f.tMax[2]});
        if (!(tNext < tExit) || tNext > maxT)
            return done(std::nullopt);
        t = tNext;
        moved = true;
        for (;;) {
            Frame& g = path[k];
            const std::int64_t s = nodeSize(level - 2);
            bool out = false;
            for (int a = 0; a < 3; ++a)
                if (g.tMax[a] == t) {
                    g.cell[a] += step[a] * s;
                    g.tMax[a] = cross(a, step[a] > 0 ? g.cell[a] + s : g.cell[a]);
                    out |= ((g.cell[a] ^ (g.cell[a] - step[a] * s)) >> level) != 0;
                }
            if (!out)
                break;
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
    return traverseWide(snapshot, ray, maxT, steps);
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
