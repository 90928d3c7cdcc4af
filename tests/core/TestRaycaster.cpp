// Tests for voxtree/Raycaster.h: the hierarchical DDA against a brute-force
// reference (every solid voxel's box against the ray, slab method, with the
// tie rule of voxtree/LocalRay.h) on random scenes at several depths, and
// every edge case the header defines, one test each.
#include "LevelRows.h"

#include <voxtree/Error.h>
#include <voxtree/Octree.h>
#include <voxtree/Raycaster.h>
#include <voxtree/VoxelGrid.h>

#include <QTest>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <span>
#include <tuple>
#include <vector>

using namespace voxtree;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The first solid voxel along the ray by testing every solid voxel's box:
/// the ray is inside box w during [max near, min far) (LocalRay's entry and
/// exit times per axis; a parallel axis must hold floor(origin)); the hit is
/// the box with the earliest start max(near, 0) of a non-empty interval, its
/// face the axis of the largest near time, the smallest index on a tie.
std::optional<LocalRayHit> bruteForce(const std::vector<Index3>& solid, const LocalRay& ray, double maxT)
{
    std::optional<LocalRayHit> best;
    for (const Index3& w : solid) {
        const std::int64_t c[3] = {w.x, w.y, w.z};
        double tNear = -kInf, tFar = kInf;
        int axis = -1;
        bool missed = false;
        for (int a = 0; a < 3 && !missed; ++a) {
            if (ray.parallel(a)) {
                missed = std::floor(ray.origin()[a]) != double(c[a]);
                continue;
            }
            const double n = ray.entryTime(a, c[a]);
            if (n > tNear) {
                tNear = n;
                axis = a;
            }
            tFar = std::min(tFar, ray.exitTime(a, c[a]));
        }
        if (missed)
            continue;
        const double start = std::max(tNear, 0.0);
        if (!(start < tFar) || start > maxT || (best && start >= best->t))
            continue;
        LocalRayHit h{w, glm::ivec3(0), start};
        if (start > 0.0)
            h.normal[axis] = -ray.step(axis);
        best = h;
    }
    return best;
}

/// The same reference over the tree's leaves (full nodes) instead of its
/// voxels, for scenes too big to test voxel by voxel: the ray enters leaf
/// box B at start = max(near, 0) as above; the voxel it enters is, on each
/// axis, the one whose [entry, exit) interval holds start (searched by
/// bisection), and the face is that voxel's: the smallest axis whose entry
/// time equals start.
std::optional<LocalRayHit> bruteForceLeaves(const std::vector<Box>& leaves, const LocalRay& ray, double maxT)
{
    std::optional<LocalRayHit> best;
    for (const Box& b : leaves) {
        const std::int64_t lo[3] = {b.min.x, b.min.y, b.min.z}, hi[3] = {b.max.x, b.max.y, b.max.z};
        double tNear = -kInf, tFar = kInf;
        bool missed = false;
        for (int a = 0; a < 3 && !missed; ++a) {
            if (ray.parallel(a)) {
                const double f = std::floor(ray.origin()[a]);
                missed = f < double(lo[a]) || f > double(hi[a]);
                continue;
            }
            tNear = std::max(tNear, ray.step(a) > 0 ? ray.entryTime(a, lo[a]) : ray.entryTime(a, hi[a]));
            tFar = std::min(tFar, ray.step(a) > 0 ? ray.exitTime(a, hi[a]) : ray.exitTime(a, lo[a]));
        }
        if (missed)
            continue;
        const double start = std::max(tNear, 0.0);
        if (!(start < tFar) || start > maxT || (best && start >= best->t))
            continue;
        std::int64_t v[3];
        for (int a = 0; a < 3; ++a) {
            if (ray.parallel(a)) {
                v[a] = std::int64_t(std::floor(ray.origin()[a]));
                continue;
            }
            // Moving up, entry times grow with the index: the last voxel
            // entered by `start`; moving down, they shrink: the first one.
            std::int64_t l = lo[a], h = hi[a];
            while (l < h) {
                if (ray.step(a) > 0) {
                    const std::int64_t m = l + (h - l + 1) / 2;
                    if (ray.entryTime(a, m) <= start)
                        l = m;
                    else
                        h = m - 1;
                } else {
                    const std::int64_t m = l + (h - l) / 2;
                    if (ray.entryTime(a, m) <= start)
                        h = m;
                    else
                        l = m + 1;
                }
            }
            v[a] = l;
        }
        LocalRayHit h{{v[0], v[1], v[2]}, glm::ivec3(0), start};
        if (start > 0.0)
            for (int a = 0; a < 3; ++a)
                if (!ray.parallel(a) && ray.entryTime(a, v[a]) == start) {
                    h.normal[a] = -ray.step(a);
                    break;
                }
        best = h;
    }
    return best;
}

std::vector<Box> leafBoxes(const Octree& t)
{
    std::vector<Box> v;
    t.forEachLeaf([&](const Octree::Node& n) { v.push_back(n.bounds); });
    return v;
}

std::vector<Index3> solidVoxels(const Octree& t)
{
    std::vector<Index3> v;
    t.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) { v.push_back({x, y, z}); });
    return v;
}

/// A scene mixing boxes (full nodes at several levels), sparse voxels and holes.
Octree randomScene(int levels, std::mt19937_64& rng)
{
    Octree t(levels);
    const std::int64_t n = t.size();
    std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
    const int boxes = int(std::uniform_int_distribution<int>(levels >= 7 ? 1 : 0, 4)(rng));
    for (int b = 0; b < boxes; ++b) {
        const int divisor = std::uniform_int_distribution<int>(2, levels >= 7 ? 3 : 8)(rng);
        const std::int64_t side = std::max<std::int64_t>(1, n / divisor);
        Index3 lo{coord(rng), coord(rng), coord(rng)};
        Index3 hi{std::min(n - 1, lo.x + side), std::min(n - 1, lo.y + side), std::min(n - 1, lo.z + side)};
        t.fillBox({lo, hi}, true);
    }
    const std::int64_t sparse = std::clamp<std::int64_t>(n * n * n / 200, 1, 3000);
    for (std::int64_t i = 0; i < sparse; ++i)
        t.setSolid(coord(rng), coord(rng), coord(rng), true);
    for (std::int64_t i = 0; i < (levels >= 7 ? sparse / 8 : sparse); ++i) // holes, also in the boxes
        t.setSolid(coord(rng), coord(rng), coord(rng), false);
    return t;
}

/// Random rays, two thirds of them degenerate on purpose: origins on the
/// integer or half-integer lattice (so they start on faces and cross edges
/// and corners exactly) with axis-aligned, face-diagonal or space-diagonal
/// directions, some components exactly zero. The others start anywhere
/// around the grid and mostly aim into it.
LocalRay randomRay(std::int64_t n, std::mt19937_64& rng)
{
    std::uniform_real_distribution<double> pos(-0.5 * double(n), 1.5 * double(n));
    std::uniform_real_distribution<double> inside(0.0, double(n));
    std::normal_distribution<double> gauss;
    const int kind = int(rng() % 3);
    if (kind == 0) {
        const glm::dvec3 o{pos(rng), pos(rng), pos(rng)};
        if (rng() % 4 == 0)
            return LocalRay(o, {gauss(rng), gauss(rng), gauss(rng)});
        return LocalRay(o, glm::dvec3{inside(rng), inside(rng), inside(rng)} - o);
    }
    std::uniform_int_distribution<std::int64_t> lattice(-2, 2 * n + 2);
    glm::dvec3 o;
    for (int a = 0; a < 3; ++a)
        o[a] = double(lattice(rng)) * 0.5;
    if (kind == 2)
        o = glm::floor(o);
    glm::dvec3 d;
    do {
        for (int a = 0; a < 3; ++a)
            d[a] = double(int(rng() % 3) - 1) * (rng() % 4 == 0 ? 2.0 : 1.0);
    } while (d == glm::dvec3(0.0));
    return LocalRay(o, d);
}

QString describe(const std::optional<LocalRayHit>& h)
{
    if (!h)
        return "miss";
    return QStringLiteral("voxel (%1 %2 %3) normal (%4 %5 %6) t %7")
        .arg(h->voxel.x)
        .arg(h->voxel.y)
        .arg(h->voxel.z)
        .arg(h->normal.x)
        .arg(h->normal.y)
        .arg(h->normal.z)
        .arg(h->t, 0, 'g', 17);
}

bool same(const std::optional<LocalRayHit>& a, const std::optional<LocalRayHit>& b)
{
    if (!a || !b)
        return !a && !b;
    return a->voxel == b->voxel && a->normal == b->normal && a->t == b->t;
}

std::optional<LocalRayHit> cast(const OctreeSnapshot& s, const LocalRay& r, double maxT = kInf)
{
    OctreeSnapshot::Cursor c;
    return Raycaster::castLocal(s, r, maxT, c);
}

/// Raycaster.h's box of the segment [0, maxT] (the voxels within 2 of it,
/// floor(min(o, e) - 2) to floor(max(o, e) + 2) per axis) clipped to the
/// grid [0, n)^3, or nothing when it misses the grid or maxT is infinite;
/// `clipped` says whether it reached outside.
std::optional<Box> segmentBoxInGrid(const LocalRay& ray, double maxT, std::int64_t n, bool& clipped)
{
    clipped = false;
    if (!std::isfinite(maxT))
        return std::nullopt;
    std::int64_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        const double o = ray.origin()[a], e = o + maxT * ray.direction()[a];
        const double l = std::floor(std::min(o, e) - 2.0), h = std::floor(std::max(o, e) + 2.0);
        clipped = clipped || l < 0.0 || h >= double(n);
        if (h < 0.0 || l >= double(n))
            return std::nullopt;
        lo[a] = std::max<std::int64_t>(0, std::int64_t(l));
        hi[a] = std::min<std::int64_t>(n - 1, std::int64_t(h));
    }
    return Box{{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
}

/// Whether every cube of an occupancy map (rows as OctreeSnapshot's maps:
/// cube (x, y, z) is bit x of rows[z << sideBits | y], cubes of 2^cube
/// voxels) that the box overlaps is empty.
bool mapCubesEmpty(std::span<const std::uint64_t> rows, int cube, int sideBits, const Box& b)
{
    for (std::int64_t z = b.min.z >> cube; z <= b.max.z >> cube; ++z)
        for (std::int64_t y = b.min.y >> cube; y <= b.max.y >> cube; ++y)
            for (std::int64_t x = b.min.x >> cube; x <= b.max.x >> cube; ++x)
                if ((rows[std::size_t((z << sideBits) | y)] >> x) & 1u)
                    return false;
    return true;
}

/// The box's span in coarse cubes, the largest of the three axes: 0 when it lies in one cube.
std::int64_t coarseSpan(const OctreeSnapshot& snap, const Box& b)
{
    const int c = snap.coarseLevel();
    return std::max(
        {(b.max.x >> c) - (b.min.x >> c), (b.max.y >> c) - (b.min.y >> c), (b.max.z >> c) - (b.min.z >> c)});
}

bool anyLeafIn(const std::vector<Box>& leaves, const Box& box)
{
    return std::any_of(leaves.begin(), leaves.end(), [&](const Box& b) {
        return b.min.x <= box.max.x && b.max.x >= box.min.x && b.min.y <= box.max.y && b.max.y >= box.min.y &&
               b.min.z <= box.max.z && b.max.z >= box.min.z;
    });
}

/// A model of Raycaster's leap through empty space (see
/// OctreeSnapshot::fineDistances()) for a ray with an infinite maxT: the
/// ray clipped to the grid, then, while the fine cube holding its point
/// lies 2 cubes or more from a solid one (distance D), moved to where it
/// leaves the cubes within D - 1 of it. Returns the leaps; `through` says
/// whether they took the ray out of the grid (a miss decided by them).
int leapsOf(const OctreeSnapshot& s, const LocalRay& ray, bool& through)
{
    through = false;
    const double size = double(s.size());
    double t = 0.0, tExit = kInf;
    for (int a = 0; a < 3; ++a) {
        if (ray.parallel(a)) {
            if (!(ray.origin()[a] >= 0.0 && ray.origin()[a] < size))
                return 0;
            continue;
        }
        const double t0 = ray.crossing(a, 0), t1 = ray.crossing(a, s.size());
        t = std::max(t, std::min(t0, t1));
        tExit = std::min(tExit, std::max(t0, t1));
    }
    if (!(t < tExit) || s.fineDistances().empty())
        return 0;
    const int cube = s.fineLevel();
    int leaps = 0;
    while (t < tExit) {
        std::int64_t c[3];
        for (int a = 0; a < 3; ++a) {
            const double p = ray.origin()[a] + t * ray.direction()[a];
            c[a] = std::clamp<std::int64_t>(std::int64_t(std::floor(std::max(p, 0.0))) >> cube, 0, 63);
        }
        const int d = int(s.fineDistance(std::uint32_t(c[0]), std::uint32_t(c[1]), std::uint32_t(c[2])));
        if (d < 2)
            return leaps;
        double next = kInf;
        for (int a = 0; a < 3; ++a)
            if (!ray.parallel(a))
                next = std::min(next, ray.crossing(a, (ray.step(a) > 0 ? c[a] + d : c[a] - d + 1) << cube));
        t = next;
        ++leaps;
    }
    through = true;
    return leaps;
}

/// The check most tests here end with: every ray cast by castMany and by
/// castLocal (one cursor for all of them, as a caller would), both answers
/// bit for bit the brute force's, and both taking the same number of steps.
struct CastCheck {
    std::vector<std::optional<LocalRayHit>> expected; ///< the brute force's answer, per ray
    std::vector<std::uint64_t> steps;                 ///< castLocal's steps, per ray
    QString failure;                                  ///< the first disagreement; empty when there is none
};

CastCheck castBothAgainstBruteForce(const OctreeSnapshot& snap, const std::vector<Box>& leaves,
                                    const std::vector<LocalRay>& rays, const std::vector<double>& maxT)
{
    CastCheck c;
    std::vector<std::optional<LocalRayHit>> many(rays.size());
    std::uint64_t manySteps = 0, singleSteps = 0;
    Raycaster::castMany(snap, rays, maxT, many, &manySteps);
    OctreeSnapshot::Cursor cursor;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        std::uint64_t st = 0;
        const auto single = Raycaster::castLocal(snap, rays[i], maxT[i], cursor, &st);
        const auto expected = bruteForceLeaves(leaves, rays[i], maxT[i]);
        const auto check = [&](const char* name, const std::optional<LocalRayHit>& got) {
            if (c.failure.isEmpty() && !same(got, expected))
                c.failure = QStringLiteral("ray %1 (maxT %2): %3 %4, expected %5")
                                .arg(i)
                                .arg(maxT[i], 0, 'g', 17)
                                .arg(QString::fromLatin1(name), describe(got), describe(expected));
        };
        check("castLocal", single);
        check("castMany", many[i]);
        singleSteps += st;
        c.expected.push_back(expected);
        c.steps.push_back(st);
    }
    if (c.failure.isEmpty() && manySteps != singleSteps)
        c.failure = QStringLiteral("castMany took %1 steps, castLocal %2").arg(manySteps).arg(singleSteps);
    return c;
}

} // namespace

class TestRaycaster : public QObject {
    Q_OBJECT

private slots:
    void matchesBruteForce_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("scenes");
        QTest::addColumn<int>("rays");
        for (int levels : {1, 2, 3, 4, 5, 6})
            QTest::addRow("levels %d", levels) << levels << 12 << 600;
        for (int levels : {7, 8, 10})
            QTest::addRow("levels %d, by leaves", levels) << levels << 4 << 500;
    }
    void matchesBruteForce()
    {
        QFETCH(int, levels);
        QFETCH(int, scenes);
        QFETCH(int, rays);
        std::mt19937_64 rng(1000 + std::uint64_t(levels));
        int hits = 0, total = 0;
        for (int s = 0; s < scenes; ++s) {
            const Octree tree = randomScene(levels, rng);
            const OctreeSnapshot snap(tree);
            const bool byVoxel = levels <= 6;
            const std::vector<Index3> solid = byVoxel ? solidVoxels(tree) : std::vector<Index3>{};
            const std::vector<Box> leaves = leafBoxes(tree);
            OctreeSnapshot::Cursor cursor; // shared across rays, as a caller would
            Octree::Cursor liveCursor;
            for (int r = 0; r < rays; ++r) {
                const LocalRay ray = randomRay(tree.size(), rng);
                const double maxT = rng() % 4 == 0 ? double(rng() % (4 * std::uint64_t(tree.size()))) : kInf;
                const auto expected = byVoxel ? bruteForce(solid, ray, maxT) : bruteForceLeaves(leaves, ray, maxT);
                if (byVoxel && !same(bruteForceLeaves(leaves, ray, maxT), expected))
                    QFAIL("the two references disagree");
                std::uint64_t steps = 0, liveSteps = 0;
                const auto got = Raycaster::castLocal(snap, ray, maxT, cursor, &steps);
                // The live tree: the same hit. (It may visit more nodes: the
                // snapshot's dense top table names larger empty regions.)
                const auto live = Raycaster::castLocal(tree, ray, maxT, liveCursor, &liveSteps);
                if (!same(live, got))
                    QFAIL(qPrintable(QStringLiteral("scene %1 ray %2: live tree %3 in %4 steps, snapshot %5 in %6")
                                         .arg(s)
                                         .arg(r)
                                         .arg(describe(live))
                                         .arg(liveSteps)
                                         .arg(describe(got))
                                         .arg(steps)));
                if (!same(got, expected))
                    QFAIL(qPrintable(
                        QStringLiteral("scene %1 ray o (%2 %3 %4) d (%5 %6 %7) maxT %8: got %9, expected %10")
                            .arg(s)
                            .arg(ray.origin().x, 0, 'g', 17)
                            .arg(ray.origin().y, 0, 'g', 17)
                            .arg(ray.origin().z, 0, 'g', 17)
                            .arg(ray.direction().x, 0, 'g', 17)
                            .arg(ray.direction().y, 0, 'g', 17)
                            .arg(ray.direction().z, 0, 'g', 17)
                            .arg(maxT)
                            .arg(describe(got), describe(expected))));
                hits += expected.has_value();
                ++total;
            }
        }
        // The scenes must exercise both outcomes.
        QVERIFY2(hits > total / 10 && hits < total * 9 / 10, qPrintable(QString("%1 hits of %2").arg(hits).arg(total)));
    }

    void theLiveTreeSeesEveryEdit()
    {
        // One cursor across edits, as the editor's picking keeps: each cast
        // answers for the tree as it is now, like a fresh Raycaster.
        std::mt19937_64 rng(77);
        Octree tree = randomScene(6, rng);
        Octree::Cursor cursor;
        int changedAnswers = 0;
        for (int i = 0; i < 300; ++i) {
            const LocalRay ray = randomRay(tree.size(), rng);
            const auto before = Raycaster::castLocal(tree, ray, kInf, cursor);
            if (before && rng() % 2 == 0) {
                tree.setSolid(before->voxel.x, before->voxel.y, before->voxel.z, false); // dig the hit out
            } else {
                // A slab of 1 to 4 voxels across the grid, filled or cleared.
                const std::int64_t n = tree.size();
                const std::int64_t x0 = std::int64_t(rng() % std::uint64_t(n));
                const std::int64_t x1 = std::min(n - 1, x0 + std::int64_t(rng() % 4));
                tree.fillBox({{x0, 0, 0}, {x1, n - 1, n - 1}}, rng() % 2 == 0);
            }
            const auto after = Raycaster::castLocal(tree, ray, kInf, cursor);
            QVERIFY(same(after, cast(OctreeSnapshot(tree), ray)));
            changedAnswers += !same(after, before);
        }
        QVERIFY(changedAnswers > 30);
    }

    void axisParallelRaysInEveryDirection()
    {
        Octree t(4);
        t.setSolid(8, 8, 8, true);
        const OctreeSnapshot s(t);
        const glm::dvec3 c{8.5, 8.5, 8.5};
        for (int a = 0; a < 3; ++a)
            for (int sign : {-1, 1}) {
                glm::dvec3 o = c, d{0.0};
                o[a] -= sign * 5.25; // 4.75 voxels from the face
                d[a] = sign;
                const auto h = cast(s, LocalRay(o, d));
                QVERIFY(h);
                QCOMPARE(h->voxel, (Index3{8, 8, 8}));
                glm::ivec3 n(0);
                n[a] = -sign;
                QCOMPARE(h->normal, n);
                QCOMPARE(h->t, 4.75);
                QVERIFY(!cast(s, LocalRay(o, -d))); // pointing away
            }
    }

    void zeroComponentOnAFacePlaneBelongsToThePlusSide()
    {
        // The ray runs in the plane y = 3 between rows y = 2 and y = 3.
        Octree t(3);
        t.setSolid(5, 2, 1, true); // below the plane: only touched, never entered
        const OctreeSnapshot below(t);
        QVERIFY(!cast(below, LocalRay({0.5, 3.0, 1.5}, {1, 0, 0})));
        t.setSolid(6, 3, 1, true); // above: hit
        const OctreeSnapshot above(t);
        const auto h = cast(above, LocalRay({0.5, 3.0, 1.5}, {1, 0, 0}));
        QVERIFY(h);
        QCOMPARE(h->voxel, (Index3{6, 3, 1}));
        QCOMPARE(h->normal, glm::ivec3(-1, 0, 0));
        QCOMPARE(h->t, 5.5);
        // Moving -x along the same plane.
        const auto back = cast(above, LocalRay({7.5, 3.0, 1.5}, {-1, 0, 0}));
        QVERIFY(back);
        QCOMPARE(back->voxel, (Index3{6, 3, 1}));
        QCOMPARE(back->normal, glm::ivec3(1, 0, 0));
        QCOMPARE(back->t, 0.5);
    }

    void edgeCrossingStepsDiagonallyInEveryOctant()
    {
        // In every octant of the xy plane: from the centre of voxel c the ray
        // runs at 45 degrees through an edge of c. The two voxels that only
        // touch the ray at that edge are solid but must not be hit; the
        // diagonal voxel is, through the x face (smallest axis on a tie).
        for (int sx : {-1, 1})
            for (int sy : {-1, 1}) {
                Octree t(3);
                const Index3 c{3, 3, 3};
                t.setSolid(c.x + sx, c.y, c.z, true);
                t.setSolid(c.x, c.y + sy, c.z, true);
                const OctreeSnapshot touching(t);
                const LocalRay ray({3.5, 3.5, 3.5}, {sx, sy, 0});
                QVERIFY2(!cast(touching, ray), qPrintable(QString("octant %1 %2").arg(sx).arg(sy)));
                t.setSolid(c.x + sx, c.y + sy, c.z, true);
                const auto h = cast(OctreeSnapshot(t), ray);
                QVERIFY(h);
                QCOMPARE(h->voxel, (Index3{c.x + sx, c.y + sy, c.z}));
                QCOMPARE(h->normal, glm::ivec3(-sx, 0, 0));
                QCOMPARE(h->t, std::sqrt(0.5));
            }
    }

    void cornerCrossingStepsDiagonallyInEveryOctant()
    {
        for (int octant = 0; octant < 8; ++octant) {
            const int sx = octant & 1 ? 1 : -1, sy = octant & 2 ? 1 : -1, sz = octant & 4 ? 1 : -1;
            Octree t(3);
            const Index3 c{3, 3, 3};
            // All six voxels touching the corner but not its diagonal.
            for (int m = 1; m < 7; ++m)
                t.setSolid(c.x + (m & 1 ? sx : 0), c.y + (m & 2 ? sy : 0), c.z + (m & 4 ? sz : 0), true);
            const LocalRay ray({3.5, 3.5, 3.5}, {sx, sy, sz});
            QVERIFY2(!cast(OctreeSnapshot(t), ray), qPrintable(QString("octant %1").arg(octant)));
            t.setSolid(c.x + sx, c.y + sy, c.z + sz, true);
            const auto h = cast(OctreeSnapshot(t), ray);
            QVERIFY(h);
            QCOMPARE(h->voxel, (Index3{c.x + sx, c.y + sy, c.z + sz}));
            QCOMPARE(h->normal, glm::ivec3(-sx, 0, 0));
        }
        // With no x component the tie goes to y.
        Octree t(3);
        t.setSolid(3, 4, 4, true);
        const auto h = cast(OctreeSnapshot(t), LocalRay({3.5, 3.5, 3.5}, {0, 1, 1}));
        QVERIFY(h);
        QCOMPARE(h->normal, glm::ivec3(0, -1, 0));
    }

    void originInsideASolidVoxel()
    {
        VoxelGrid g(4, GridFrame(0.5, {0, 0, 0}));
        g.tree().setSolid(2, 3, 4, true);
        const Raycaster rc(g);
        const glm::dvec3 o{1.2, 1.7, 2.2}; // inside voxel (2, 3, 4)
        const auto h = rc.cast(o, {0.3, -1, 2});
        QVERIFY(h);
        QCOMPARE(h->voxel, (Index3{2, 3, 4}));
        QCOMPARE(h->normal, glm::ivec3(0));
        QCOMPARE(h->distance, 0.0);
        QCOMPARE(h->point, o);
        // On its min x face, moving in: still the start voxel.
        const auto in = rc.cast({1.0, 1.7, 2.2}, {1, 0, 0});
        QVERIFY(in);
        QCOMPARE(in->distance, 0.0);
        QCOMPARE(in->normal, glm::ivec3(0));
        // On that face moving out: it starts in the empty neighbour and leaves.
        QVERIFY(!rc.cast({1.0, 1.7, 2.2}, {-1, 0, 0}));
        // Within Coord.h's 4-ulp tolerance of the face counts as on it.
        QVERIFY(!rc.cast({std::nextafter(1.0, 0.0), 1.7, 2.2}, {-1, 0, 0}));
        QVERIFY(rc.cast({std::nextafter(1.0, 0.0), 1.7, 2.2}, {1, 0, 0})->distance == 0.0);
    }

    void originsOutsideEnterTheGrid()
    {
        VoxelGrid g(3, GridFrame(2.0, {-4, 0, 0})); // x from -8 m to 8 m
        g.tree().setSolid(0, 1, 2, true);
        const Raycaster rc(g);
        const auto h = rc.cast({-20.0, 3.0, 5.0}, {1, 0, 0});
        QVERIFY(h);
        QCOMPARE(h->voxel, (Index3{0, 1, 2}));
        QCOMPARE(h->normal, glm::ivec3(-1, 0, 0));
        QCOMPARE(h->distance, 12.0);
        QCOMPARE(h->point, glm::dvec3(-8.0, 3.0, 5.0));
        // Diagonal entry: into voxel (0, 0, 2) through its x face, then up
        // into (0, 1, 2) through its y face.
        const auto d = rc.cast({-9.0, 0.5, 5.0}, {1, 1, 0});
        QVERIFY(d);
        QCOMPARE(d->voxel, (Index3{0, 1, 2}));
        QCOMPARE(d->normal, glm::ivec3(0, -1, 0));
        QCOMPARE(d->point.y, 2.0);
        // Aimed exactly at the voxel's min corner in xy: it steps diagonally
        // into it, and the tie gives the x face.
        const auto corner = rc.cast({-9.0, 1.0, 5.0}, {1, 1, 0});
        QVERIFY(corner);
        QCOMPARE(corner->voxel, (Index3{0, 1, 2}));
        QCOMPARE(corner->normal, glm::ivec3(-1, 0, 0));
        QCOMPARE(corner->point, glm::dvec3(-8.0, 2.0, 5.0));
        // Entering straight into a solid voxel at the grid boundary: its face.
        g.tree().setSolid(0, 0, 0, true);
        const auto e = Raycaster(g).cast({-10.0, 1.0, 1.0}, {1, 0, 0});
        QCOMPARE(e->voxel, (Index3{0, 0, 0}));
        QCOMPARE(e->normal, glm::ivec3(-1, 0, 0));
        QCOMPARE(e->distance, 2.0);
    }

    void raysThatMissOrLeave()
    {
        Octree t(5);
        t.fillBox({{10, 10, 10}, {12, 12, 12}});
        const OctreeSnapshot s(t);
        QVERIFY(!cast(s, LocalRay({-1, -1, -1}, {-1, 0, 0})));      // away from the grid
        QVERIFY(!cast(s, LocalRay({-1, 40, 5}, {1, 0, 0})));        // parallel, outside
        QVERIFY(!cast(s, LocalRay({5.5, 5.5, 5.5}, {-1, -2, -3}))); // leaves through a corner region
        QVERIFY(!cast(s, LocalRay({32.0, 11.5, 11.5}, {1, 0, 0}))); // on the far face, moving out
        QVERIFY(cast(s, LocalRay({32.0, 11.5, 11.5}, {-1, 0, 0}))); // on the far face, moving in
        QVERIFY(!cast(s, LocalRay({0.5, 0.5, 0.5}, {1, 1, 1e-9}))); // passes the box
    }

    void maxDistanceIsInclusive()
    {
        Octree t(4);
        t.setSolid(10, 0, 0, true);
        const OctreeSnapshot s(t);
        const LocalRay r({0.5, 0.5, 0.5}, {1, 0, 0});
        QCOMPARE(cast(s, r, 9.5)->t, 9.5);
        QVERIFY(!cast(s, r, std::nextafter(9.5, 0.0)));
        QVERIFY(!cast(s, r, 0.0));
        VoxelGrid g(4, GridFrame(0.25, {0, 0, 0}));
        g.tree().setSolid(10, 0, 0, true);
        QVERIFY(Raycaster(g).cast({0.125, 0.125, 0.125}, {1, 0, 0}, 2.375));
        QVERIFY(!Raycaster(g).cast({0.125, 0.125, 0.125}, {1, 0, 0}, 2.37));
    }

    void badRaysAreErrors()
    {
        VoxelGrid g(4, GridFrame(1.0, {0, 0, 0}));
        const Raycaster rc(g);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1, 1, 1}, {0, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1, 1, 1}, {nan, 1, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1, 1, 1}, {kInf, 1, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({nan, 1, 1}, {1, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1, -kInf, 1}, {1, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1, 1, 1}, {1, 0, 0}, -1.0));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1, 1, 1}, {1, 0, 0}, nan));
        QVERIFY_THROWS_EXCEPTION(Error, rc.cast({1e300, 1, 1}, {1, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, raycast(g, {1, 1, 1}, {0, -0.0, 0}));
        try {
            rc.cast({1, 1, 1}, {0, 0, 0});
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::InvalidArgument);
            QVERIFY(QString(e.what()).contains("zero"));
        }
        // Tiny and huge components are fine: the direction is normalised safely.
        g.tree().setSolid(5, 1, 1, true);
        QCOMPARE(Raycaster(g).cast({0.5, 1.5, 1.5}, {1e-310, 0, 0})->distance, 4.5);
        QCOMPARE(Raycaster(g).cast({0.5, 1.5, 1.5}, {1e300, 1e-300, 0})->voxel, (Index3{5, 1, 1}));
    }

    void farFromTheWorldOrigin()
    {
        // 1 mm voxels, the grid a million metres out on every axis.
        const double s = 0.001;
        const std::int64_t o = 1'000'000'000;
        VoxelGrid g(8, GridFrame(s, {o, o, o}));
        g.tree().setSolid(100, 37, 200, true);
        g.tree().setSolid(101, 37, 200, true);
        const Raycaster rc(g);
        const glm::dvec3 centre = g.frame().voxelCentre({100, 37, 200});
        // Straight down the x axis from 5 mm before the voxel's min face.
        const glm::dvec3 from{indexToWorldMin(o + 100, s) - 0.005, centre.y, centre.z};
        const auto h = rc.cast(from, {1, 0, 0});
        QVERIFY(h);
        QCOMPARE(h->voxel, (Index3{100, 37, 200}));
        QCOMPARE(h->normal, glm::ivec3(-1, 0, 0));
        QVERIFY(std::abs(h->distance - 0.005) < 1e-9);
        QCOMPARE(h->point.x, indexToWorldMin(o + 100, s));
        // An oblique ray from the world origin's side, 1.7e6 m away: it must
        // find the voxel whose centre it aims at.
        const glm::dvec3 start{0.0, 0.0, 0.0};
        const auto far = rc.cast(start, centre - start);
        QVERIFY(far);
        QCOMPARE(far->voxel, (Index3{100, 37, 200}));
        QVERIFY(std::abs(far->distance - glm::length(centre - start)) < 0.001);
        // From inside, a voxel away, in every axis direction.
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 p = centre, d(0.0);
            p[a] += 0.003;
            d[a] = -1;
            const auto back = rc.cast(p, d);
            QVERIFY(back);
            QCOMPARE(back->voxel, (Index3{a == 0 ? 101 : 100, 37, 200}));
            if (a == 0)
                QVERIFY(std::abs(back->distance - 0.0015) < 1e-9);
        }
    }

    void skipsEmptyNodesAtEveryLevel()
    {
        // Across an empty 2^21 grid: a handful of steps, not millions.
        Octree big(kMaxLevels);
        big.setSolid(big.size() - 1, 5, 5, true);
        const OctreeSnapshot s(big);
        OctreeSnapshot::Cursor c;
        std::uint64_t steps = 0;
        const auto h = Raycaster::castLocal(s, LocalRay({0.5, 5.5, 5.5}, {1, 0, 0}), kInf, c, &steps);
        QVERIFY(h);
        QCOMPARE(h->voxel, (Index3{big.size() - 1, 5, 5}));
        QVERIFY2(steps <= 2 * std::uint64_t(kMaxLevels) + 2, qPrintable(QString::number(steps)));
        // A diagonal across an empty grid, and one that misses everything.
        Raycaster::castLocal(s, LocalRay({0.5, 0.25, 0.75}, {1, 1, 1}), kInf, c, &steps);
        QVERIFY2(steps <= 64 * std::uint64_t(kMaxLevels), qPrintable(QString::number(steps)));
        QVERIFY(!Raycaster::castLocal(s, LocalRay({0.5, 0.25, 0.75}, {1, 0.7, 0.3}), kInf, c, &steps));
        QVERIFY2(steps <= 64 * std::uint64_t(kMaxLevels), qPrintable(QString::number(steps)));
        // A full grid: the hit is immediate.
        Octree full(6);
        full.fillBox(full.bounds());
        QCOMPARE(cast(OctreeSnapshot(full), LocalRay({-3, 10.5, 10.5}, {1, 0, 0}))->t, 3.0);
    }

    void fullNodesOfEveryLevelAreEnteredExactly()
    {
        // Full nodes of odd levels lie between the ray index's (even)
        // levels, as 2x2x2 full cells; full nodes of even levels are one
        // cell; a full brick sits beside partial ones. Rays into each one
        // from all six sides, through its faces, edges and corners, and
        // grazing its faces: the snapshot, the live tree and the brute force
        // agree, for trees of odd and even depth.
        std::mt19937_64 rng(4242);
        for (int levels : {7, 8, 9}) {
            Octree t(levels);
            const std::int64_t n = t.size();
            std::vector<Box> boxes;
            for (int level = 0; level <= 5; ++level) {
                const std::int64_t side = nodeSize(level);
                const std::int64_t at = std::int64_t(rng() % std::uint64_t(n / side)) * side;
                const Index3 lo{at, std::int64_t(rng() % std::uint64_t(n / side)) * side, side * level % (n - side)};
                const Box b{lo, {lo.x + side - 1, lo.y + side - 1, lo.z + side - 1}};
                t.fillBox(b);
                boxes.push_back(b);
            }
            t.setSolid(1, 2, 3, true); // a partial brick somewhere else
            const OctreeSnapshot snap(t);
            const std::vector<Box> leaves = leafBoxes(t);
            OctreeSnapshot::Cursor cursor;
            Octree::Cursor live;
            int checked = 0, hits = 0;
            for (const Box& b : boxes) {
                const glm::dvec3 lo(double(b.min.x), double(b.min.y), double(b.min.z));
                const glm::dvec3 hi(double(b.max.x + 1), double(b.max.y + 1), double(b.max.z + 1));
                for (int r = 0; r < 200; ++r) {
                    // A target on the box's surface or corners, an origin 1-40 voxels away.
                    glm::dvec3 target;
                    for (int a = 0; a < 3; ++a)
                        target[a] = rng() % 2 ? (rng() % 2 ? lo[a] : hi[a]) : lo[a] + (hi[a] - lo[a]) * 0.5;
                    glm::dvec3 dir;
                    do {
                        for (int a = 0; a < 3; ++a)
                            dir[a] = double(int(rng() % 5) - 2);
                    } while (dir == glm::dvec3(0.0));
                    const glm::dvec3 origin = target - dir * double(1 + rng() % 40);
                    const LocalRay ray(origin, dir);
                    const auto expected = bruteForceLeaves(leaves, ray, kInf);
                    const auto got = Raycaster::castLocal(snap, ray, kInf, cursor);
                    QVERIFY2(same(got, expected), qPrintable(describe(got) + " expected " + describe(expected)));
                    QVERIFY(same(Raycaster::castLocal(t, ray, kInf, live), expected));
                    ++checked;
                    hits += expected.has_value();
                }
            }
            QVERIFY(hits > checked / 4);
        }
    }

    void castManyMatchesBruteForce_data()
    {
        QTest::addColumn<int>("levels");
        for (int levels : {1, 2, 3, 5, 6})
            QTest::addRow("levels %d", levels) << levels;
        for (int levels : {7, 8, 10})
            QTest::addRow("levels %d, by leaves", levels) << levels;
    }
    void castManyMatchesBruteForce()
    {
        // The interleaved walks give each ray the hit castLocal gives, which
        // is the brute force's, bit for bit, with each ray's own maxT; the
        // rays (randomRay: edges, corners, face planes, origins outside and
        // inside solids) mixed so that lanes finish and refill at every step.
        QFETCH(int, levels);
        std::mt19937_64 rng(5000 + std::uint64_t(levels));
        int hits = 0, total = 0;
        for (int s = 0; s < (levels <= 6 ? 12 : 4); ++s) {
            const Octree tree = randomScene(levels, rng);
            const OctreeSnapshot snap(tree);
            const bool byVoxel = levels <= 6;
            const std::vector<Index3> solid = byVoxel ? solidVoxels(tree) : std::vector<Index3>{};
            const std::vector<Box> leaves = leafBoxes(tree);
            std::vector<LocalRay> rays;
            std::vector<double> maxT;
            for (int r = 0; r < 400; ++r) {
                rays.push_back(randomRay(tree.size(), rng));
                maxT.push_back(rng() % 3 == 0 ? double(rng() % (4 * std::uint64_t(tree.size()))) : kInf);
            }
            std::vector<std::optional<LocalRayHit>> got(rays.size());
            std::uint64_t steps = 0, singleSteps = 0;
            Raycaster::castMany(snap, rays, maxT, got, &steps);
            OctreeSnapshot::Cursor cursor;
            for (std::size_t i = 0; i < rays.size(); ++i) {
                std::uint64_t st = 0;
                const auto single = Raycaster::castLocal(snap, rays[i], maxT[i], cursor, &st);
                singleSteps += st;
                const auto expected =
                    byVoxel ? bruteForce(solid, rays[i], maxT[i]) : bruteForceLeaves(leaves, rays[i], maxT[i]);
                QVERIFY2(same(single, expected), qPrintable(describe(single) + " expected " + describe(expected)));
                QVERIFY2(same(got[i], expected), qPrintable(QStringLiteral("scene %1 ray %2: castMany %3, expected %4")
                                                                .arg(s)
                                                                .arg(i)
                                                                .arg(describe(got[i]), describe(expected))));
                hits += expected.has_value();
                ++total;
            }
            QCOMPARE(steps, singleSteps); // the same walks, only interleaved
        }
        // Both outcomes, often (sparse small scenes hit less).
        QVERIFY2(hits > total / 20 && hits < total * 9 / 10, qPrintable(QString("%1 hits of %2").arg(hits).arg(total)));
    }

    void castManyTakesAnyNumberOfRays()
    {
        // Fewer rays than walks in flight, exactly as many, a few more, many
        // more; one maxT for all; rays that end in their set-up (missing the
        // grid, starting beyond maxT) between ones that walk.
        std::mt19937_64 rng(61);
        const Octree tree = randomScene(6, rng);
        const OctreeSnapshot snap(tree);
        const std::vector<Index3> solid = solidVoxels(tree);
        for (std::size_t n : {0, 1, 2, 7, 8, 9, 17, 1000}) {
            std::vector<LocalRay> rays;
            for (std::size_t i = 0; i < n; ++i)
                rays.push_back(i % 5 == 3 ? LocalRay({-10.0, -10.0, -10.0}, {-1.0, 0.0, 0.0}) // misses the grid
                                          : randomRay(tree.size(), rng));
            const double maxT = 30.0;
            std::vector<std::optional<LocalRayHit>> got(n, LocalRayHit{});
            Raycaster::castMany(snap, rays, std::span<const double>(&maxT, 1), got);
            for (std::size_t i = 0; i < n; ++i)
                QVERIFY2(same(got[i], bruteForce(solid, rays[i], maxT)),
                         qPrintable(QStringLiteral("%1 rays, ray %2: %3").arg(n).arg(i).arg(describe(got[i]))));
        }
    }

    void castManyAtTheExtremes()
    {
        // The deepest tree (2^21 voxels per axis) and the shallowest (2 per
        // axis), with origins far outside (up to 2^45 voxels away), inside
        // solid voxels (a hit at t = 0, no normal) and on the grid's faces.
        std::mt19937_64 rng(62);
        for (int levels : {kMaxLevels, 1}) {
            Octree t(levels);
            const std::int64_t n = t.size();
            std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
            for (int i = 0; i < 40; ++i)
                t.setSolid(coord(rng), coord(rng), coord(rng), true);
            if (levels > 1)
                t.fillBox({{n / 4, n / 4, n / 4}, {n / 4 + 63, n / 4 + 1023, n / 4 + 4}});
            const OctreeSnapshot snap(t);
            const std::vector<Box> leaves = leafBoxes(t);
            std::vector<Index3> solid;
            for (const Box& b : leaves)
                if (b.min == b.max)
                    solid.push_back(b.min);
            std::vector<LocalRay> rays;
            std::normal_distribution<double> g;
            for (int i = 0; i < 600; ++i) {
                const Index3 target = i % 2 && !solid.empty() ? solid[std::size_t(i) % solid.size()] : leaves[0].min;
                const glm::dvec3 aim{double(target.x) + 0.5, double(target.y) + 0.5, double(target.z) + 0.5};
                glm::dvec3 origin;
                switch (i % 4) {
                case 0: // far out: up to 2^43 voxels per unit normal deviate, aiming at a solid voxel
                    origin = aim + glm::dvec3(g(rng), g(rng), g(rng)) * std::ldexp(1.0, int(rng() % 44));
                    break;
                case 1: // inside a solid voxel
                    origin = aim + glm::dvec3(0.25, -0.125, 0.375);
                    break;
                case 2: // on a face of the grid
                    origin = {0.0, double(coord(rng)) + 0.5, double(coord(rng))};
                    break;
                default: // anywhere in the grid
                    origin = {double(coord(rng)) + 0.3, double(coord(rng)) + 0.6, double(coord(rng)) + 0.1};
                }
                const glm::dvec3 d = i % 4 == 1 || i % 4 == 3 ? glm::dvec3(g(rng), g(rng), g(rng)) : aim - origin;
                rays.emplace_back(origin, d == glm::dvec3(0.0) ? glm::dvec3(1.0, 0.0, 0.0) : d);
            }
            std::vector<std::optional<LocalRayHit>> got(rays.size());
            const double inf = kInf;
            Raycaster::castMany(snap, rays, std::span<const double>(&inf, 1), got);
            int hits = 0, inside = 0;
            for (std::size_t i = 0; i < rays.size(); ++i) {
                const auto expected = bruteForceLeaves(leaves, rays[i], kInf);
                QVERIFY2(same(got[i], expected), qPrintable(QStringLiteral("levels %1 ray %2: got %3, expected %4")
                                                                .arg(levels)
                                                                .arg(i)
                                                                .arg(describe(got[i]), describe(expected))));
                hits += expected.has_value();
                inside += expected && expected->t == 0.0 && expected->normal == glm::ivec3(0);
            }
            QVERIFY(hits > 300);
            QVERIFY(inside >= 150);
        }
    }

    void raysStartingOnNodeBoundaries_data() { addLevelRows({1, 2, 3, 4, 5, 8, 9, 12, kMaxLevels}); }
    void raysStartingOnNodeBoundaries()
    {
        // Rays that start in the grid (t = 0, where the traversals set up
        // their path from the start voxel directly) on the planes of nodes of
        // every level, at their corners and edges and on the grid's own faces
        // (min and max), moving away from them or along them (parallel
        // components), some inside solid voxels and full nodes: castLocal
        // and castMany give the brute force's hit, bit for bit.
        QFETCH(int, levels);
        std::mt19937_64 rng(7000 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        for (int i = 0; i < 300; ++i)
            t.setSolid(coord(rng), coord(rng), coord(rng), true);
        for (int b = 0; b < 3 && levels >= 3; ++b) { // full nodes of several levels
            const int l = int(rng() % std::uint64_t(std::min(levels - 1, 6)));
            const std::int64_t s = nodeSize(l);
            const Index3 lo{coord(rng) & ~(s - 1), coord(rng) & ~(s - 1), coord(rng) & ~(s - 1)};
            t.fillBox({lo, {lo.x + s - 1, lo.y + s - 1, lo.z + s - 1}});
        }
        const OctreeSnapshot snap(t);
        const std::vector<Box> leaves = leafBoxes(t);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        std::normal_distribution<double> g;
        for (int i = 0; i < 800; ++i) {
            // Near a leaf (full node or solid voxel) v, on each axis: a plane
            // of a node of a random level around v, v's own planes or its
            // middle, a face of the grid, or anywhere within 8 voxels.
            const Index3 v = leaves[std::size_t(rng() % leaves.size())].min;
            glm::dvec3 o;
            for (int a = 0; a < 3; ++a) {
                const int l = int(rng() % std::uint64_t(levels + 1));
                const std::int64_t s = nodeSize(l);
                const std::int64_t vc = a == 0 ? v.x : a == 1 ? v.y : v.z;
                switch (rng() % 4) {
                case 0:
                    o[a] = double(std::min(n, (vc & ~(s - 1)) + (rng() % 2 ? s : 0)));
                    break;
                case 1:
                    o[a] = double(vc) + (rng() % 2 ? 0.0 : 0.5);
                    break;
                case 2:
                    o[a] = double(rng() % 2 ? 0 : n);
                    break;
                default:
                    o[a] =
                        std::clamp(double(vc) + std::uniform_real_distribution<double>(-8.0, 8.0)(rng), 0.0, double(n));
                }
            }
            // Aimed at v's centre (exactly parallel where o is level with
            // it), or anywhere, with some components exactly zero.
            glm::dvec3 d = glm::dvec3(double(v.x), double(v.y), double(v.z)) + 0.5 - o;
            if (rng() % 2 || d == glm::dvec3(0.0))
                do {
                    for (int a = 0; a < 3; ++a)
                        d[a] = rng() % 3 == 0 ? double(int(rng() % 3) - 1) : g(rng);
                } while (d == glm::dvec3(0.0));
            rays.emplace_back(o, d);
            maxT.push_back(rng() % 4 == 0 ? double(rng() % 64) : kInf);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0, atStart = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            hits += expected.has_value();
            atStart += expected && expected->t == 0.0;
        }
        QVERIFY2(hits > 80 && atStart > 10, qPrintable(QStringLiteral("%1 hits, %2 at t = 0").arg(hits).arg(atStart)));
    }

    void castManyOnASnapshotLargerThanTheCaches()
    {
        // 150,000 random voxels in 1024^3: their bricks and level-4 wide
        // nodes exceed WideWalk's pause threshold (so castMany's walks pause
        // at those levels and run through the others); every hit is
        // castLocal's and the brute force's, and the visited cells agree.
        std::mt19937_64 rng(63);
        Octree t(10);
        std::vector<Index3> voxels;
        std::uniform_int_distribution<std::int64_t> coord(0, t.size() - 1);
        for (int i = 0; i < 150'000; ++i)
            voxels.push_back({coord(rng), coord(rng), coord(rng)});
        t.setSolid(voxels);
        t.fillBox({{100, 100, 100}, {163, 163, 227}}); // full wide-node cells too
        const OctreeSnapshot snap(t);
        QVERIFY(snap.bricks().size_bytes() > (std::size_t{1} << 19));
        const std::vector<Box> leaves = leafBoxes(t);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        std::uniform_real_distribution<double> inside(0.0, double(t.size()));
        for (int i = 0; i < 300; ++i) {
            // Half of them from inside the grid, aimed at a solid voxel.
            const Index3 v = voxels[std::size_t(i)];
            const glm::dvec3 o{inside(rng), inside(rng), inside(rng)};
            rays.push_back(i % 2 ? randomRay(t.size(), rng)
                                 : LocalRay(o, glm::dvec3(double(v.x), double(v.y), double(v.z)) + 0.5 - o));
            maxT.push_back(i % 4 == 1 ? 48.0 : kInf);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            hits += expected.has_value();
        }
        QVERIFY2(hits > 100 && hits < 270, qPrintable(QString::number(hits)));
    }

    void shortSegmentsInsideTheGrid_data() { addLevelRows({3, 4, 5, 6, 8, 10, kMaxLevels}); }
    void shortSegmentsInsideTheGrid()
    {
        // Segments [0, maxT] that stay 2 voxels or more inside the grid: the
        // walks give no exit times to the nodes above the one holding the
        // segment and do not clip the ray. Segments ending exactly on node
        // planes of every level (a voxel entered exactly at maxT is a hit),
        // one ulp before and after them, exactly 2 voxels from the grid's
        // faces and an ulp closer, from inside full nodes of the levels above
        // (a hit at 0) and in empty ones, through node edges and corners
        // (ties): castLocal and castMany give the brute force's hits, bit for
        // bit, and visit the same number of cells.
        QFETCH(int, levels);
        std::mt19937_64 rng(9100 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        const std::int64_t voxels = n > 1024 ? 400 : std::min<std::int64_t>(400, n * n * n / 8); // n^3 < 2^63
        for (std::int64_t i = 0; i < voxels; ++i)
            t.setSolid(coord(rng), coord(rng), coord(rng), true);
        for (int b = 0; b < 5; ++b) { // full nodes of several levels, up to 2^8
            const int l = 1 + int(rng() % std::uint64_t(std::min(levels - 2, 8)));
            const std::int64_t s = nodeSize(l);
            const Index3 lo{coord(rng) & ~(s - 1), coord(rng) & ~(s - 1), coord(rng) & ~(s - 1)};
            t.fillBox({lo, {lo.x + s - 1, lo.y + s - 1, lo.z + s - 1}});
        }
        const OctreeSnapshot snap(t);
        const std::vector<Box> leaves = leafBoxes(t);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        std::normal_distribution<double> g;
        const double lo = 2.0, hi = double(n) - 2.0; // origins 2 voxels inside
        int inside = 0;
        for (int i = 0; i < 1500; ++i) {
            const Box& leaf = leaves[std::size_t(rng() % leaves.size())];
            glm::dvec3 o;
            for (int a = 0; a < 3; ++a) {
                const std::int64_t vc = a == 0 ? leaf.min.x : a == 1 ? leaf.min.y : leaf.min.z;
                const std::int64_t s = nodeSize(int(rng() % std::uint64_t(levels + 1)));
                switch (rng() % 4) {
                case 0: // on a node plane near the leaf
                    o[a] = double((vc & ~(s - 1)) + (rng() % 2 ? s : 0));
                    break;
                case 1: // in the leaf (inside a full node: a hit at 0)
                    o[a] = double(vc) + 0.5;
                    break;
                case 2:
                    o[a] = std::uniform_real_distribution<double>(0.0, double(n))(rng);
                    break;
                default:
                    o[a] = double(vc) + std::uniform_real_distribution<double>(-20.0, 20.0)(rng);
                }
                o[a] = std::clamp(o[a], lo, hi);
            }
            glm::dvec3 d;
            do {
                const int kind = int(rng() % 4);
                for (int a = 0; a < 3; ++a)
                    d[a] = kind == 0   ? g(rng)
                           : kind == 1 ? double(int(rng() % 3) - 1) // axis and diagonal: ties at edges and corners
                           : kind == 2 ? double(int(rng() % 5) - 2) * (rng() % 2 ? 1.0 : 4.0)
                                       : double(a == 0   ? leaf.min.x
                                                : a == 1 ? leaf.min.y
                                                         : leaf.min.z) +
                                             0.5 - o[a];
            } while (d == glm::dvec3(0.0));
            const LocalRay ray(o, d);
            // The end: a node plane of a random level along a moving axis,
            // the plane 2 voxels from the grid's face there, or anywhere
            // within 70 voxels; exactly, or an ulp before or after.
            int a = int(rng() % 3);
            while (ray.parallel(a))
                a = (a + 1) % 3;
            const double along = std::uniform_real_distribution<double>(0.0, std::min(70.0, double(n) / 3.0))(rng);
            const std::int64_t s = nodeSize(int(rng() % std::uint64_t(std::min(levels, 8) + 1)));
            double end = 0.0;
            switch (rng() % 4) {
            case 3: { // where the ray enters its first solid voxel
                const auto first = bruteForceLeaves(leaves, ray, kInf);
                end = first ? first->t : along;
                break;
            }
            case 0: {
                const double p = o[a] + along * ray.direction()[a];
                end = ray.crossing(a, std::int64_t(std::floor(p / double(s))) * s + (ray.step(a) > 0 ? s : 0));
                break;
            }
            case 1:
                end = ray.crossing(a, ray.step(a) > 0 ? n - 2 : 2);
                break;
            default:
                end = along;
            }
            if (!(end >= 0.0))
                end = along;
            switch (rng() % 3) {
            case 0:
                end = std::nextafter(end, kInf);
                break;
            case 1:
                end = std::max(0.0, std::nextafter(end, 0.0));
                break;
            }
            rays.push_back(ray);
            maxT.push_back(end);
            bool in = true;
            for (int b = 0; b < 3; ++b) {
                const double e = o[b] + end * ray.direction()[b];
                in = in && std::min(o[b], e) >= 2.0 && std::max(o[b], e) < double(n) - 2.0;
            }
            inside += in;
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0, atStart = 0, atEnd = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            hits += expected.has_value();
            atStart += expected && expected->t == 0.0;
            atEnd += expected && expected->t == maxT[i] && maxT[i] > 0.0;
        }
        QVERIFY2(inside > (levels <= 4 ? 150 : 400) && hits > 150 && atStart > 20 && atEnd > 20,
                 qPrintable(QStringLiteral("%1 segments inside, %2 hits, %3 at t = 0, %4 at maxT")
                                .arg(inside)
                                .arg(hits)
                                .arg(atStart)
                                .arg(atEnd)));
    }

    void nextNodesAlongEdgesAndCorners_data() { addLevelRows({1, 2, 4, 7, 10, kMaxLevels}); }
    void nextNodesAlongEdgesAndCorners()
    {
        // Long rays through sparse voxels that step from node to node of
        // every level, along one axis (the next node keeps the other axes'
        // cells) and through the edges and corners of nodes (ties: one axis
        // leaves a node while another only leaves a cell), from lattice
        // points (on node planes, their edges and corners) in directions
        // with small integer components, from inside the grid and from
        // outside it: castLocal and castMany give the brute force's hits.
        QFETCH(int, levels);
        std::mt19937_64 rng(9200 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        const std::int64_t voxels =
            n > 1024 ? 250 : std::min<std::int64_t>(250, std::max<std::int64_t>(1, n * n * n / 16)); // n^3 < 2^63
        for (std::int64_t i = 0; i < voxels; ++i)
            t.setSolid(coord(rng), coord(rng), coord(rng), true);
        const OctreeSnapshot snap(t);
        const std::vector<Box> leaves = leafBoxes(t);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        for (int i = 0; i < 1200; ++i) {
            const std::int64_t s = nodeSize(int(rng() % std::uint64_t(std::max(levels - 1, 1) + 1)));
            glm::dvec3 d;
            do {
                for (int a = 0; a < 3; ++a)
                    d[a] = double(int(rng() % 7) - 3);
            } while (d == glm::dvec3(0.0));
            glm::dvec3 o;
            if (i % 2) {
                for (int a = 0; a < 3; ++a) // a corner of a node of level log2(s), in or just outside the grid
                    o[a] = double(std::clamp<std::int64_t>((coord(rng) & ~(s - 1)) + (rng() % 8 == 0 ? -s : 0), -s, n));
            } else { // a lattice point m steps back from a corner of a solid voxel: through that corner
                const Index3 v = leaves[std::size_t(rng() % leaves.size())].min;
                const double m = double(1 + rng() % std::uint64_t(std::min<std::int64_t>(n, 64)));
                o = glm::dvec3(double(v.x), double(v.y), double(v.z)) + double(rng() % 2) - m * d;
            }
            rays.emplace_back(o, d);
            maxT.push_back(rng() % 3 == 0 ? double(s) * double(1 + rng() % 8) : kInf);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            hits += expected.has_value();
        }
        QVERIFY2(hits > 20, qPrintable(QString::number(hits)));
    }

    void worldRaysFarOutWithTinyAndHugeVoxels()
    {
        // Raycaster::cast in world units on frames a million metres out (1 mm
        // voxels) and 2^40 voxels out (1 km voxels), short and long rays from
        // inside the grid: each hit is the brute force's on the same local
        // ray (LocalRay::fromWorld), distance = t * voxel size.
        std::mt19937_64 rng(9300);
        for (const auto& [size, origin, levels] :
             {std::tuple{0.001, std::int64_t{1'000'000'000}, 12}, std::tuple{1000.0, std::int64_t{1} << 40, 9},
              std::tuple{0.001, -(std::int64_t{1} << 40), kMaxLevels}}) {
            VoxelGrid grid(levels, GridFrame(size, {origin, -origin, origin / 2}));
            const std::int64_t n = grid.tree().size();
            std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
            for (int i = 0; i < 300; ++i)
                grid.tree().setSolid(coord(rng), coord(rng), coord(rng), true);
            grid.tree().fillBox({{n / 3, n / 3, n / 3}, {n / 3 + 40, n / 3 + 40, n / 3 + 40}});
            const Raycaster rc(grid);
            const std::vector<Box> leaves = leafBoxes(grid.tree());
            std::normal_distribution<double> g;
            int hits = 0;
            for (int i = 0; i < 300; ++i) {
                const Box& leaf = leaves[std::size_t(rng() % leaves.size())];
                const Index3 v{leaf.min.x + std::int64_t(rng() % 60) - 30, leaf.min.y + std::int64_t(rng() % 60) - 30,
                               leaf.min.z + std::int64_t(rng() % 60) - 30};
                const glm::dvec3 centre = grid.frame().voxelCentre(v);
                const glm::dvec3 d =
                    i % 2 ? glm::dvec3(g(rng), g(rng), g(rng)) : grid.frame().voxelCentre(leaf.min) - centre;
                const glm::dvec3 dir = d == glm::dvec3(0.0) ? glm::dvec3(0.0, 1.0, 0.0) : d;
                const double maxDistance = i % 3 ? size * 48.0 : kInf;
                const auto got = rc.cast(centre, dir, maxDistance);
                const LocalRay local = LocalRay::fromWorld(grid.frame(), centre, dir);
                const auto expected = bruteForceLeaves(leaves, local, maxDistance / size);
                QVERIFY2(got.has_value() == expected.has_value(),
                         qPrintable(QStringLiteral("ray %1: expected %2").arg(i).arg(describe(expected))));
                if (!got)
                    continue;
                ++hits;
                QCOMPARE(got->voxel, expected->voxel);
                QCOMPARE(got->normal, expected->normal);
                QCOMPARE(got->distance, expected->t * size);
            }
            QVERIFY2(hits > 100, qPrintable(QString::number(hits)));
        }
    }

    void segmentsEndingOrPassingNearSolidVoxels_data() { addLevelRows({1, 2, 3, 4, 5, 6, 7, 8, 10, 13, kMaxLevels}); }
    void segmentsEndingOrPassingNearSolidVoxels()
    {
        // Short segments inside the grid decided by the test of their box
        // (the voxels within 2 of them) before any walk: isolated voxels, a
        // thin plate (partial nodes of every level along it) and a full
        // node; segments that end 0 to 4 voxels short of a solid voxel (also
        // exactly at its entry and an ulp either side), pass 0 to 4 voxels
        // beside it, start on its faces or a few planes away on the lattice
        // (axis and diagonal directions: edges and corners), or lie in a
        // node plane, in trees of 1 to 21 levels. castLocal and castMany give
        // the brute force's hit bit for bit and visit the same number of
        // cells; a segment whose box meets only empty cubes of the coarse map
        // takes one step.
        QFETCH(int, levels);
        std::mt19937_64 rng(9400 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        for (int i = 0; i < 8; ++i)
            t.setSolid(coord(rng), coord(rng), coord(rng), true);
        if (levels >= 5) {
            const std::int64_t side = std::min<std::int64_t>(48, n / 2), x0 = coord(rng) % (n - side),
                               y0 = coord(rng) % (n - side), z = coord(rng);
            for (std::int64_t x = x0; x < x0 + side; ++x)
                for (std::int64_t y = y0; y < y0 + side; ++y)
                    if ((x * 7 + y * 3) % 5 != 0) // holes: partial nodes down to the bricks
                        t.setSolid(x, y, z, true);
        }
        if (levels >= 4) {
            const std::int64_t s = 8, lo = coord(rng) & ~(s - 1);
            t.fillBox({{lo, lo, lo}, {lo + s - 1, lo + s - 1, lo + s - 1}});
        }
        const OctreeSnapshot snap(t);
        const std::vector<Box> leaves = leafBoxes(t);
        const std::vector<Index3> solid = solidVoxels(t);
        std::normal_distribution<double> g;
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const double top = std::nextafter(double(n), 0.0);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        for (int i = 0; i < 1200; ++i) {
            const Index3 v = solid[std::size_t(rng() % solid.size())];
            const glm::dvec3 c = glm::dvec3(double(v.x), double(v.y), double(v.z)) + 0.5;
            glm::dvec3 o, d;
            double end = 0.0;
            const int kind = int(rng() % 4);
            if (kind == 0 || kind == 1) {
                // Near the voxel, aimed at it (ending short of it) or beside it.
                for (int a = 0; a < 3; ++a)
                    o[a] = c[a] + (unit(rng) * 2.0 - 1.0) * 14.0;
                d = c - o;
                if (kind == 1) {
                    const glm::dvec3 side{g(rng), g(rng), g(rng)};
                    d += side * (unit(rng) * 4.0 / std::max(1e-9, glm::length(side)));
                }
                end = unit(rng) * 24.0;
            } else if (kind == 2) {
                // On the lattice around the voxel: on its faces or up to 3
                // planes away, axis or diagonal directions.
                for (int a = 0; a < 3; ++a)
                    o[a] = double((a == 0   ? v.x
                                   : a == 1 ? v.y
                                            : v.z) +
                                  std::int64_t(rng() % 8) - 3) +
                           (rng() % 3 == 0 ? 0.5 : 0.0);
                do {
                    for (int a = 0; a < 3; ++a)
                        d[a] = double(int(rng() % 3) - 1);
                } while (d == glm::dvec3(0.0));
                end = double(rng() % 12) * 0.5;
            } else {
                // In a node plane near the voxel (a zero component), ending on
                // another node plane.
                const int a = int(rng() % 3);
                const std::int64_t s = nodeSize(int(rng() % std::uint64_t(std::min(levels, 8) + 1)));
                const std::int64_t va = a == 0 ? v.x : a == 1 ? v.y : v.z;
                o = c + glm::dvec3(g(rng), g(rng), g(rng)) * 3.0;
                o[a] = double((va & ~(s - 1)) + (rng() % 2 ? s : 0));
                d = glm::dvec3(g(rng), g(rng), g(rng));
                d[a] = 0.0;
                end = unit(rng) * 20.0;
            }
            for (int a = 0; a < 3; ++a)
                o[a] = std::clamp(o[a], 0.0, top);
            if (d == glm::dvec3(0.0))
                d = {0.0, 0.0, 1.0};
            const LocalRay ray(o, d);
            if (kind == 0 || rng() % 4 == 0) {
                // End 0 to 4 voxels before the first solid voxel (exactly at
                // its entry, or an ulp either side).
                const auto first = bruteForceLeaves(leaves, ray, kInf);
                if (first) {
                    const double back = double(rng() % 9) * 0.5;
                    end = std::max(0.0, first->t - back);
                    if (rng() % 2)
                        end = rng() % 2 ? std::nextafter(end, kInf) : std::max(0.0, std::nextafter(end, 0.0));
                }
            } else if (kind != 1 && rng() % 2) {
                // End on a node plane of a random level along a moving axis.
                int a = int(rng() % 3);
                while (ray.parallel(a))
                    a = (a + 1) % 3;
                const std::int64_t s = nodeSize(int(rng() % std::uint64_t(std::min(levels, 8) + 1)));
                const double p = o[a] + end * ray.direction()[a];
                const double plane =
                    ray.crossing(a, std::int64_t(std::floor(p / double(s))) * s + (ray.step(a) > 0 ? s : 0));
                end = plane >= 0.0 ? plane : end;
            }
            rays.push_back(ray);
            maxT.push_back(end);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        const bool mapUsed = snap.coarseSolidCubes() * 4 < (std::uint64_t{1} << (3 * snap.coarseSideBits())) * 3;
        int hits = 0, emptyBoxes = 0, oneStep = 0, nearMisses = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            const std::uint64_t st = check.steps[i];
            hits += expected.has_value();
            // The segment's box as Raycaster.h defines it, when it lies 2
            // voxels inside the grid: does a solid voxel lie in it? When its
            // cubes in the snapshot's coarse map are all empty, the segment is
            // decided in one step (unless 3/4 of the map holds voxels).
            bool clipped = false;
            const auto box = segmentBoxInGrid(rays[i], maxT[i], n, clipped);
            if (!box || clipped)
                continue;
            const bool occupied = anyLeafIn(leaves, *box);
            const bool coarseEmpty =
                !occupied && mapCubesEmpty(snap.coarseRows(), snap.coarseLevel(), snap.coarseSideBits(), *box);
            if (!occupied)
                ++emptyBoxes;
            else if (!expected)
                ++nearMisses; // a solid voxel near the segment, not hit: the walk decides
            if (coarseEmpty && mapUsed) {
                ++oneStep;
                QVERIFY2(st == 1, qPrintable(QStringLiteral("ray %1: %2 steps").arg(i).arg(st)));
            }
        }
        QVERIFY2(hits > (levels <= 3 ? 50 : 150), qPrintable(QString::number(hits)));
        if (levels >= 6) {
            // (Deeper trees have cubes of 2^8 voxels and more: the rays,
            // all within 14 voxels of a solid one, never meet only empty ones.)
            QVERIFY2(emptyBoxes > 100 && nearMisses > 100 && (levels > 10 || oneStep > 20),
                     qPrintable(QStringLiteral("%1 empty boxes (%2 decided by the coarse map), %3 near misses")
                                    .arg(emptyBoxes)
                                    .arg(oneStep)
                                    .arg(nearMisses)));
        }
    }

    void shortSegmentsNearTheGridFaces_data() { addLevelRows({1, 2, 3, 4, 5, 6, 7, 8, 10, 13, kMaxLevels}); }
    void shortSegmentsNearTheGridFaces()
    {
        // Segments whose box (the voxels within 2 of them) reaches outside
        // the grid: the occupancy maps test the box clipped to the grid.
        // Origins within 3 voxels of a face, edge or corner (on the face
        // planes 0 and size exactly, an ulp inside and outside, on the
        // lattice or anywhere) and up to 3 voxels outside, directions inward,
        // outward, along the face (zero components) and diagonal, segments
        // of 0 to 40 voxels, some ending exactly where the first solid voxel
        // is entered or an ulp either side; solid voxels on the faces, edges
        // and corners and just inside the margin (2 voxels from a face).
        // castLocal and castMany give the brute force's hits bit for bit and
        // visit the same cells, and a box whose clipped cubes are all empty
        // (for segments of at most 2^(coarse level + 1) - 6 voxels) takes one
        // step.
        QFETCH(int, levels);
        std::mt19937_64 rng(9700 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        const auto edgeCoord = [&] { // 0..3 voxels from either face
            const std::int64_t d = std::int64_t(rng() % std::uint64_t(std::min<std::int64_t>(4, n)));
            return rng() % 2 ? d : n - 1 - d;
        };
        for (int i = 0; i < 12; ++i) {
            Index3 v{coord(rng), coord(rng), coord(rng)};
            const int faces = 1 + int(rng() % 3); // on a face, an edge or a corner
            for (int f = 0; f < faces; ++f) {
                const std::int64_t e = edgeCoord();
                (f == 0 ? v.x : f == 1 ? v.y : v.z) = e;
            }
            t.setSolid(v.x, v.y, v.z, true);
        }
        if (levels >= 4)
            t.fillBox({{0, 0, n / 2}, {3, 3, n / 2 + 3}}); // a full node on an edge
        const OctreeSnapshot snap(t);
        const std::vector<Box> leaves = leafBoxes(t);
        const std::vector<Index3> solid = levels <= 8 ? solidVoxels(t) : std::vector<Index3>{};
        std::vector<Index3> seeds = solid;
        if (seeds.empty()) // deep trees: a voxel of each leaf
            for (const Box& b : leaves)
                seeds.push_back(b.min);
        std::normal_distribution<double> g;
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        for (int i = 0; i < 1500; ++i) {
            glm::dvec3 o;
            for (int a = 0; a < 3; ++a)
                o[a] = unit(rng) * double(n);
            const int near = 1 + int(rng() % 3); // a face, an edge or a corner
            for (int k = 0; k < near; ++k) {
                const int a = int((std::uint64_t(k) + rng()) % 3);
                const bool low = rng() % 2;
                double p = 0.0;
                switch (rng() % 5) {
                case 0:
                    p = 0.0; // on the face plane
                    break;
                case 1:
                    p = double(rng() % 4); // on the lattice, 0 to 3 planes in
                    break;
                case 2:
                    p = std::nextafter(0.0, 1.0) * double(1 + rng() % 3); // just inside
                    break;
                case 3:
                    p = -unit(rng) * 3.0; // outside, entering or not
                    break;
                default:
                    p = unit(rng) * 3.5;
                }
                o[a] = low ? p : double(n) - p;
                if (!low && rng() % 4 == 0)
                    o[a] = std::nextafter(double(n), 0.0); // an ulp inside the max face
            }
            glm::dvec3 d;
            const bool aimed = rng() % 2 == 0;
            if (aimed) {
                // From near a solid voxel (by a face, edge or corner) at it,
                // or, on the lattice, along an axis or a diagonal past it.
                const Index3 v = seeds[std::size_t(rng() % seeds.size())];
                const glm::dvec3 c = glm::dvec3(double(v.x), double(v.y), double(v.z)) + 0.5;
                for (int a = 0; a < 3; ++a) {
                    const double va = c[a] - 0.5;
                    if (va < 4.0 || va >= double(n) - 4.0)
                        continue; // keep the face position chosen above
                    o[a] = rng() % 2 ? std::floor(c[a]) + double(int(rng() % 7) - 3)
                                     : c[a] + (unit(rng) * 2.0 - 1.0) * 6.0;
                }
                d = c - o;
                if (rng() % 3 == 0)
                    for (int a = 0; a < 3; ++a)
                        d[a] = d[a] > 0.5 ? 1.0 : d[a] < -0.5 ? -1.0 : 0.0;
                if (d == glm::dvec3(0.0))
                    d = {0.0, 0.0, 1.0};
            } else if (rng() % 2) {
                do {
                    for (int a = 0; a < 3; ++a)
                        d[a] = double(int(rng() % 3) - 1);
                } while (d == glm::dvec3(0.0));
            } else {
                d = {g(rng), g(rng), g(rng)};
                if (rng() % 3 == 0)
                    d[rng() % 3] = 0.0; // along a face
                if (d == glm::dvec3(0.0))
                    d = {1.0, 0.0, 0.0};
            }
            const LocalRay ray(o, d);
            double end = aimed ? glm::length(d) + unit(rng) * 4.0 - 2.0 : unit(rng) * (rng() % 4 == 0 ? 40.0 : 10.0);
            end = std::max(0.0, end);
            if (rng() % 3 == 0) {
                const auto first = bruteForceLeaves(leaves, ray, kInf);
                if (first) {
                    end = first->t;
                    if (rng() % 2)
                        end = rng() % 2 ? std::nextafter(end, kInf) : std::max(0.0, std::nextafter(end, 0.0));
                }
            }
            rays.push_back(ray);
            maxT.push_back(end);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0, clippedBoxes = 0, oneStep = 0;
        const bool mapUsed = snap.coarseSolidCubes() * 4 < (std::uint64_t{1} << (3 * snap.coarseSideBits())) * 3;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            const std::uint64_t st = check.steps[i];
            hits += expected.has_value();
            bool clipped = false;
            const auto box = segmentBoxInGrid(rays[i], maxT[i], n, clipped);
            if (!box || !clipped)
                continue;
            ++clippedBoxes;
            const int cube = snap.coarseLevel();
            const bool budget = maxT[i] <= double(nodeSize(cube + 1) - 6); // a clipped box's limit
            const bool ruledOut = mapCubesEmpty(snap.coarseRows(), cube, snap.coarseSideBits(), *box) ||
                                  (!snap.fineRows().empty() && coarseSpan(snap, *box) <= 1 &&
                                   mapCubesEmpty(snap.fineRows(), snap.fineLevel(), snap.fineSideBits(), *box));
            if (ruledOut) // the maps are exact: nothing solid in the box, no hit
                QVERIFY2(!expected && !anyLeafIn(leaves, *box), qPrintable(QStringLiteral("ray %1").arg(i)));
            if (mapUsed && budget && ruledOut) {
                ++oneStep;
                QVERIFY2(st == 1, qPrintable(QStringLiteral("ray %1: %2 steps").arg(i).arg(st)));
            }
        }
        QVERIFY2(hits > 100 && clippedBoxes > 1000,
                 qPrintable(QStringLiteral("%1 hits, %2 clipped boxes").arg(hits).arg(clippedBoxes)));
        if (levels >= 6)
            QVERIFY2(oneStep > 100, qPrintable(QString::number(oneStep)));
    }

    void besideSolidGivesCastLocalsHits_data() { addLevelRows({1, 2, 3, 4, 5, 6, 8, 10, 13, kMaxLevels}); }
    void besideSolidGivesCastLocalsHits()
    {
        // Raycaster::castLocalBesideSolid (ambient occlusion's entry: no
        // occupancy-map test) against the brute force and castLocal, bit for
        // bit: rays from the centres of solid leaves' faces (AO's rays) and
        // of the voxels beside them (the sky mode's), outward in random
        // cosine-like directions, along the axes and diagonals, along the
        // face (a zero component) and inward; solid voxels and a full node
        // on the grid's faces, edges and corners (boxes clipped by the
        // grid); segments of 0 to 40 voxels, infinite, or ending exactly at
        // the first hit or an ulp either side; and, as any ray must give
        // castLocal's hit, rays from anywhere (randomRay()), some in empty
        // space that castLocal's maps decide in one step. The cells visited
        // are castLocal's except where its maps decided the segment.
        QFETCH(int, levels);
        std::mt19937_64 rng(9900 + std::uint64_t(levels));
        Octree t = levels <= 8 ? randomScene(levels, rng) : Octree(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        for (int i = 0; i < 40; ++i) {
            Index3 v{coord(rng), coord(rng), coord(rng)};
            for (int f = 0; f < int(rng() % 4); ++f) { // none, or on a face, an edge or a corner
                const std::int64_t d = std::int64_t(rng() % std::uint64_t(std::min<std::int64_t>(3, n)));
                (f == 0 ? v.x : f == 1 ? v.y : v.z) = rng() % 2 ? d : n - 1 - d;
            }
            t.setSolid(v.x, v.y, v.z, true);
        }
        if (levels >= 4)
            t.fillBox({{n - 4, 0, n / 2}, {n - 1, 3, n / 2 + 3}}); // a full node on an edge
        const OctreeSnapshot snap(t);
        const std::vector<Box> leaves = leafBoxes(t);
        std::normal_distribution<double> g;
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        for (int i = 0; i < 2000; ++i) {
            std::optional<LocalRay> ray;
            if (i % 4 == 3) {
                ray = randomRay(n, rng);
            } else {
                // A face of a leaf: a voxel on it, the face's centre (or,
                // one ray in four, the centre of the voxel beyond it).
                const Box& b = leaves[std::size_t(rng() % leaves.size())];
                const int axis = int(rng() % 3), sign = rng() % 2 ? 1 : -1;
                glm::dvec3 o;
                for (int a = 0; a < 3; ++a) {
                    const std::int64_t lo = a == 0 ? b.min.x : a == 1 ? b.min.y : b.min.z;
                    const std::int64_t hi = a == 0 ? b.max.x : a == 1 ? b.max.y : b.max.z;
                    o[a] = double(lo + std::int64_t(rng() % std::uint64_t(hi - lo + 1))) + 0.5;
                }
                const Index3 bmax = b.max, bmin = b.min;
                const double plane = sign > 0 ? double((axis == 0   ? bmax.x
                                                        : axis == 1 ? bmax.y
                                                                    : bmax.z) +
                                                       1)
                                              : double(axis == 0   ? bmin.x
                                                       : axis == 1 ? bmin.y
                                                                   : bmin.z);
                o[axis] = rng() % 4 == 0 ? plane + 0.5 * sign : plane;
                glm::dvec3 d;
                switch (rng() % 5) {
                case 0: // along the normal
                    d = {0.0, 0.0, 0.0};
                    d[axis] = sign;
                    break;
                case 1: // a lattice diagonal, outward
                    do {
                        for (int a = 0; a < 3; ++a)
                            d[a] = double(int(rng() % 3) - 1);
                        d[axis] = sign;
                    } while (d == glm::dvec3(0.0));
                    break;
                case 2: // along the face
                    d = {g(rng), g(rng), g(rng)};
                    d[axis] = 0.0;
                    if (d == glm::dvec3(0.0))
                        d[(axis + 1) % 3] = 1.0;
                    break;
                case 3: // inward
                    d = {g(rng), g(rng), g(rng)};
                    d[axis] = -sign * (std::abs(d[axis]) + 0.1);
                    break;
                default: // the hemisphere, as ambient occlusion casts
                    d = {g(rng), g(rng), g(rng)};
                    d[axis] = sign * (std::abs(d[axis]) + 1e-3);
                }
                ray = LocalRay(o, d);
            }
            double end = 32.0;
            switch (rng() % 4) {
            case 0:
                end = unit(rng) * 40.0;
                break;
            case 1:
                end = kInf;
                break;
            case 2:
                if (const auto first = bruteForceLeaves(leaves, *ray, kInf)) {
                    end = first->t;
                    if (rng() % 2)
                        end = rng() % 2 ? std::nextafter(end, kInf) : std::max(0.0, std::nextafter(end, 0.0));
                }
                break;
            default:
                break;
            }
            rays.push_back(*ray);
            maxT.push_back(end);
        }
        OctreeSnapshot::Cursor cursor;
        int hits = 0, misses = 0, sameSteps = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            std::uint64_t st = 0, stLocal = 0;
            const auto got = Raycaster::castLocalBesideSolid(snap, rays[i], maxT[i], &st);
            const auto local = Raycaster::castLocal(snap, rays[i], maxT[i], cursor, &stLocal);
            const auto expected = bruteForceLeaves(leaves, rays[i], maxT[i]);
            QVERIFY2(same(got, expected),
                     qPrintable(QStringLiteral("ray %1 (maxT %2): castLocalBesideSolid %3, expected %4")
                                    .arg(i)
                                    .arg(maxT[i], 0, 'g', 17)
                                    .arg(describe(got), describe(expected))));
            QVERIFY(same(local, expected));
            // The same walk, unless castLocal's maps decided the segment
            // (a miss counted as one cell).
            QVERIFY2(st == stLocal || (stLocal == 1 && !expected),
                     qPrintable(QStringLiteral("ray %1: %2 cells, castLocal %3").arg(i).arg(st).arg(stLocal)));
            sameSteps += st == stLocal;
            hits += expected.has_value();
            misses += !expected.has_value();
        }
        QVERIFY2(hits > 300 && misses > 300 && sameSteps > 1000,
                 qPrintable(QStringLiteral("%1 hits, %2 misses, %3 equal walks").arg(hits).arg(misses).arg(sameSteps)));
    }

    void fineMapRulesOutSegments_data() { addLevelRows({10, 12}); }
    void fineMapRulesOutSegments()
    {
        // A snapshot with a fine occupancy map (big and sparse: random
        // voxels in a slab, a thin plate with holes, a full node): short
        // segments near solid voxels, many of whose boxes the coarse map
        // cannot rule out and the fine one can; ending exactly at the first
        // solid voxel's entry or an ulp either side, on cube planes of the
        // fine map and an ulp either side, starting on them. castLocal and
        // castMany give the brute force's hits and visit the same cells, and
        // a box the fine map rules out takes one step.
        QFETCH(int, levels);
        std::mt19937_64 rng(9800 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1), slab(n / 4, n / 4 + n / 8);
        std::vector<Index3> batch;
        for (int i = 0; i < 25000; ++i)
            batch.push_back({coord(rng), coord(rng), slab(rng)});
        t.setSolid(batch);
        const std::int64_t z = n / 2 + 5;
        for (std::int64_t x = 40; x < 140; ++x)
            for (std::int64_t y = 300; y < 400; ++y)
                if ((x * 7 + y * 3) % 5 != 0)
                    t.setSolid(x, y, z, true);
        t.fillBox({{n - 64, n - 64, n - 64}, {n - 33, n - 33, n - 33}});
        const OctreeSnapshot snap(t);
        QVERIFY2(!snap.fineRows().empty(), qPrintable(QString::number(snap.bytes())));
        const std::vector<Box> leaves = leafBoxes(t);
        std::vector<Index3> seeds = {{90, 350, z}, {n - 40, n - 50, n - 60}};
        for (int i = 0; i < 30; ++i)
            seeds.push_back(batch[std::size_t(rng() % batch.size())]);
        const int fine = snap.fineLevel();
        std::normal_distribution<double> g;
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        for (int i = 0; i < 2000; ++i) {
            const Index3 v = seeds[std::size_t(rng() % seeds.size())];
            glm::dvec3 o = glm::dvec3(double(v.x), double(v.y), double(v.z)) + 0.5;
            for (int a = 0; a < 3; ++a)
                o[a] += (unit(rng) * 2.0 - 1.0) * 40.0;
            if (rng() % 3 == 0) { // on a fine cube plane
                const int a = int(rng() % 3);
                o[a] = double((std::int64_t(o[a]) >> fine) << fine);
            }
            for (int a = 0; a < 3; ++a)
                o[a] = std::clamp(o[a], 0.0, std::nextafter(double(n), 0.0));
            const glm::dvec3 c = glm::dvec3(double(v.x), double(v.y), double(v.z)) + 0.5;
            const bool aimed = rng() % 2 == 0;
            glm::dvec3 d = aimed ? c - o : glm::dvec3{g(rng), g(rng), g(rng)};
            if (rng() % 4 == 0)
                d[rng() % 3] = 0.0;
            if (d == glm::dvec3(0.0))
                d = {0.0, 1.0, 0.0};
            const LocalRay ray(o, d);
            double end = aimed ? std::max(0.0, glm::length(d) + unit(rng) * 4.0 - 2.0) : unit(rng) * 32.0;
            const int kind = int(rng() % 4);
            if (kind == 0) {
                const auto first = bruteForceLeaves(leaves, ray, kInf);
                if (first) {
                    end = first->t;
                    if (rng() % 2)
                        end = rng() % 2 ? std::nextafter(end, kInf) : std::max(0.0, std::nextafter(end, 0.0));
                }
            } else if (kind == 1) {
                // End on a fine cube plane (or 2 voxels short of one, where
                // the box's margin reaches it), an ulp either side.
                int a = int(rng() % 3);
                while (ray.parallel(a))
                    a = (a + 1) % 3;
                const std::int64_t s = nodeSize(fine);
                const double p = o[a] + end * ray.direction()[a];
                const std::int64_t plane = (std::int64_t(std::floor(p / double(s))) + (ray.step(a) > 0 ? 1 : 0)) * s -
                                           (rng() % 2 ? 2 * ray.step(a) : 0);
                const double c = ray.crossing(a, plane);
                if (c >= 0.0)
                    end = rng() % 3 == 0 ? c : std::max(0.0, std::nextafter(c, rng() % 2 ? kInf : 0.0));
            }
            rays.push_back(ray);
            maxT.push_back(end);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0, byFine = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            const auto& expected = check.expected[i];
            const std::uint64_t st = check.steps[i];
            hits += expected.has_value();
            bool clipped = false;
            const auto box = segmentBoxInGrid(rays[i], maxT[i], n, clipped);
            if (!box || clipped)
                continue;
            // (The fine map is asked for boxes of at most 2 coarse cubes per axis.)
            if (!mapCubesEmpty(snap.coarseRows(), snap.coarseLevel(), snap.coarseSideBits(), *box) &&
                coarseSpan(snap, *box) <= 1 && mapCubesEmpty(snap.fineRows(), fine, snap.fineSideBits(), *box)) {
                ++byFine;
                QVERIFY2(!expected && !anyLeafIn(leaves, *box), qPrintable(QStringLiteral("ray %1").arg(i)));
                QVERIFY2(st == 1, qPrintable(QStringLiteral("ray %1: %2 steps").arg(i).arg(st)));
            }
        }
        QVERIFY2(hits > 150 && byFine > 50,
                 qPrintable(QStringLiteral("%1 hits, %2 decided by the fine map").arg(hits).arg(byFine)));
    }

    void leapsThroughEmptySpace_data() { addLevelRows({10, 12, 16, kMaxLevels}); }
    void leapsThroughEmptySpace()
    {
        // A snapshot with fine cube distances (2 MiB and more: random voxels
        // in a slab) and empty space above it holding lone voxels and a full
        // node: rays from anywhere in the grid and from outside it, infinite
        // or to the grid's edge (the walks from the root, which leap), aimed
        // at the lone targets (their first entry, exactly or an ulp either
        // side, as the end of rays from outside), along lattice directions
        // and with zero components from fine cube planes. castLocal and
        // castMany give the brute force's hits and take the same steps; an
        // infinite ray takes at least the model's leaps (leapsOf()), exactly
        // those when they carry it out of the grid, and many rays leap.
        QFETCH(int, levels);
        std::mt19937_64 rng(4400 + std::uint64_t(levels));
        Octree t(levels);
        const std::int64_t n = t.size();
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1), slab(0, (n >> 3) - 1), upper(n / 2, n - 1);
        std::vector<Index3> batch;
        for (int i = 0; i < 120000; ++i)
            batch.push_back({coord(rng), coord(rng), slab(rng)});
        std::vector<Index3> targets = {{n - 1, n - 1, n - 1}, {0, n - 1, n - 1}, {n / 2, n / 2, n / 2}};
        for (int i = 0; i < 12; ++i)
            targets.push_back({coord(rng), coord(rng), upper(rng)});
        for (const Index3& v : targets)
            batch.push_back(v);
        t.setSolid(batch);
        const std::int64_t fullSide = std::int64_t{1} << (levels - 7); // a full node of half a fine cube
        const Index3 fullMin{n / 4 - n / 4 % fullSide, n / 2 + fullSide, 3 * n / 4};
        t.fillBox({fullMin, {fullMin.x + fullSide - 1, fullMin.y + fullSide - 1, fullMin.z + fullSide - 1}});
        targets.push_back(fullMin);
        const OctreeSnapshot snap(t);
        QVERIFY2(!snap.fineDistances().empty(), qPrintable(QString::number(snap.bytes())));
        const std::vector<Box> leaves = leafBoxes(t);
        const int fine = snap.fineLevel();
        const double size = double(n);
        std::normal_distribution<double> g;
        std::uniform_real_distribution<double> unit(0.0, 1.0);
        const auto inGrid = [&] { return glm::dvec3(unit(rng), unit(rng), unit(rng)) * size; };
        const auto outside = [&] {
            glm::dvec3 o = inGrid();
            const int a = int(rng() % 3);
            o[a] = rng() % 2 ? -unit(rng) * size : size + unit(rng) * size;
            return o;
        };
        const auto gridEnd = [&](const LocalRay& r) {
            double e = kInf;
            for (int a = 0; a < 3; ++a)
                if (!r.parallel(a))
                    e = std::min(e, r.crossing(a, r.step(a) > 0 ? n : 0));
            return e;
        };
        std::vector<LocalRay> rays;
        std::vector<double> maxT;
        for (int i = 0; i < 1000; ++i) {
            const int kind = int(rng() % 5);
            glm::dvec3 o = kind == 3 ? outside() : inGrid();
            glm::dvec3 d{g(rng), g(rng), g(rng)};
            double end = kInf;
            if (kind == 0 || kind == 3) { // aimed at a lone target
                const Index3 v = targets[std::size_t(rng() % targets.size())];
                d = glm::dvec3(double(v.x), double(v.y), double(v.z)) + glm::dvec3(unit(rng), unit(rng), unit(rng)) - o;
            } else if (kind == 1) { // a lattice direction or zero components, from a fine cube plane
                static constexpr int kDirs[][3] = {{1, 0, 0},  {0, -1, 0}, {0, 0, 1}, {1, 1, 0},
                                                   {1, -1, 1}, {-1, 1, 1}, {2, 1, 0}, {-1, -1, -1}};
                const auto& l = kDirs[rng() % 8];
                d = {double(l[0]), double(l[1]), double(l[2])};
                for (int a = 0; a < 3; ++a)
                    if (rng() % 2)
                        o[a] = double((std::int64_t(o[a]) >> fine) << fine);
            }
            if (d == glm::dvec3(0.0))
                d = {0.0, 0.0, 1.0};
            const LocalRay ray(o, d);
            if (kind == 2) {
                end = gridEnd(ray); // the bench's whole-grid rays
            } else if (kind == 3 && rng() % 2) {
                if (const auto first = bruteForceLeaves(leaves, ray, kInf)) {
                    end = first->t;
                    if (rng() % 2)
                        end = rng() % 2 ? std::nextafter(end, kInf) : std::nextafter(end, 0.0);
                }
            }
            rays.push_back(ray);
            maxT.push_back(end);
        }
        const auto check = castBothAgainstBruteForce(snap, leaves, rays, maxT);
        QVERIFY2(check.failure.isEmpty(), qPrintable(check.failure));
        int hits = 0, leaping = 0, leftByLeaps = 0;
        for (std::size_t i = 0; i < rays.size(); ++i) {
            hits += check.expected[i].has_value();
            if (maxT[i] != kInf)
                continue;
            bool through = false;
            const int leaps = leapsOf(snap, rays[i], through);
            leaping += leaps > 0;
            const QString what = QStringLiteral("ray %1: %2 steps, %3 leaps").arg(i).arg(check.steps[i]).arg(leaps);
            QVERIFY2(check.steps[i] >= std::uint64_t(leaps), qPrintable(what));
            if (through) {
                ++leftByLeaps;
                QVERIFY2(!check.expected[i] && check.steps[i] == std::uint64_t(leaps), qPrintable(what));
            }
        }
        QVERIFY2(hits > 100 && leaping > 200 && leftByLeaps > 50,
                 qPrintable(QStringLiteral("%1 hits, %2 rays leaping, %3 out of the grid by leaps")
                                .arg(hits)
                                .arg(leaping)
                                .arg(leftByLeaps)));
    }

    void castManyChecksItsSpans()
    {
        Octree t(4);
        const OctreeSnapshot snap(t);
        const std::vector<LocalRay> rays(3, LocalRay({0.5, 0.5, 0.5}, {1.0, 0.0, 0.0}));
        std::vector<std::optional<LocalRayHit>> two(2), three(3);
        const std::vector<double> maxT2(2, 1.0), maxT3(3, 1.0);
        QVERIFY_THROWS_EXCEPTION(Error, Raycaster::castMany(snap, rays, maxT3, two));
        QVERIFY_THROWS_EXCEPTION(Error, Raycaster::castMany(snap, rays, maxT2, three));
        QVERIFY_THROWS_EXCEPTION(Error, Raycaster::castMany(snap, rays, {}, three));
        Raycaster::castMany(snap, rays, maxT3, three);
        QVERIFY(!three[0] && !three[1] && !three[2]);
    }

    void snapshotDoesNotFollowEdits()
    {
        VoxelGrid g(4, GridFrame(1.0, {0, 0, 0}));
        const Raycaster before(g);
        g.tree().setSolid(3, 0, 0, true);
        QVERIFY(!before.cast({0.5, 0.5, 0.5}, {1, 0, 0}));
        QVERIFY(Raycaster(g).cast({0.5, 0.5, 0.5}, {1, 0, 0}));
        QVERIFY(raycast(g.tree(), g.frame(), {0.5, 0.5, 0.5}, {1, 0, 0}));
    }
};

QTEST_APPLESS_MAIN(TestRaycaster)
#include "TestRaycaster.moc"
