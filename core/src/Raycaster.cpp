#include <voxtree/Error.h>
#include <voxtree/Octree.h>
#include <voxtree/Raycaster.h>
#include <voxtree/VoxelGrid.h>

#include <cmath>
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
                                                OctreeSnapshot::Cursor& cursor, std::uint64_t* steps)
{
    return traverse(snapshot, ray, maxT, cursor, steps);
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
