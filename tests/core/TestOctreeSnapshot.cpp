// Tests for voxtree/OctreeSnapshot.h: probes and densities against brute
// force over the source tree, at every level, for trees of every small depth
// (including the clipped 1- and 2-level ones), and canonical equality.
#include <voxtree/Octree.h>
#include <voxtree/OctreeSnapshot.h>

#include <QTest>

#include <functional>
#include <initializer_list>
#include <random>
#include <vector>

using namespace voxtree;

namespace {

Octree randomTree(int levels, std::mt19937_64& rng, double fill)
{
    Octree t(levels);
    const std::int64_t n = t.size();
    std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
    for (int b = 0; b < 3; ++b) {
        const Index3 lo{coord(rng), coord(rng), coord(rng)};
        const std::int64_t side = std::int64_t(rng() % std::uint64_t(n));
        t.fillBox({lo, {std::min(n - 1, lo.x + side), std::min(n - 1, lo.y + side), std::min(n - 1, lo.z + side)}});
    }
    for (std::int64_t i = 0; i < std::int64_t(fill * double(n * n * n)); ++i)
        t.setSolid(coord(rng), coord(rng), coord(rng), rng() % 3 != 0);
    return t;
}

/// Solid voxel counts of every node at every level, by brute force over
/// the voxels: counts[level][(x, y, z) >> level].
struct Counts {
    int levels;
    std::vector<std::vector<std::uint64_t>> perLevel;

    explicit Counts(const Octree& t) : levels(t.levels()), perLevel(std::size_t(t.levels()) + 1)
    {
        for (int l = 0; l <= levels; ++l)
            perLevel[std::size_t(l)].assign(std::size_t{1} << (3 * (levels - l)), 0);
        t.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
            for (int l = 0; l <= levels; ++l)
                ++perLevel[std::size_t(l)][index(x >> l, y >> l, z >> l, levels - l)];
        });
    }
    static std::size_t index(std::int64_t x, std::int64_t y, std::int64_t z, int bits)
    {
        return std::size_t(x | (y << bits) | (z << (2 * bits)));
    }
    std::uint64_t in(Index3 p, int level) const
    {
        return perLevel[std::size_t(level)][index(p.x >> level, p.y >> level, p.z >> level, levels - level)];
    }
};

/// The map tests' scenes: a tree of `levels` with `voxels` random voxels
/// in the slab z < size >> region (an rng seeded levels * seedScale +
/// voxels + region draws them), and the voxels `extra`.
Octree treeInSlab(int levels, int voxels, int region, std::uint64_t seedScale, std::initializer_list<Index3> extra)
{
    std::mt19937_64 rng(std::uint64_t(levels) * seedScale + std::uint64_t(voxels) + std::uint64_t(region));
    const std::int64_t n = nodeSize(levels);
    std::uniform_int_distribution<std::int64_t> coord(0, n - 1), zc(0, (n >> region) - 1);
    std::vector<Index3> batch;
    for (int i = 0; i < voxels; ++i)
        batch.push_back({coord(rng), coord(rng), zc(rng)});
    batch.insert(batch.end(), extra);
    Octree t(levels);
    t.setSolid(batch);
    return t;
}

/// The columns of the rows of treeInSlab() scenes.
void addSlabColumns()
{
    QTest::addColumn<int>("levels");
    QTest::addColumn<int>("voxels");
    QTest::addColumn<int>("region"); // the voxels' z range: [0, size >> region)
}

/// The snapshot's bytes besides its occupancy maps and cube distances: what
/// the rules of their sizes compare with.
std::size_t bytesBesideTheMaps(const OctreeSnapshot& s)
{
    return s.bytes() - (s.coarseRows().size() + s.fineRows().size()) * sizeof(std::uint64_t) - s.fineDistances().size();
}

} // namespace

class TestOctreeSnapshot : public QObject {
    Q_OBJECT

private slots:
    void probesAgreeWithTheTree_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<double>("fill");
        for (int levels = 1; levels <= 5; ++levels)
            for (double fill : {0.0, 0.05, 0.5})
                QTest::addRow("levels %d fill %g", levels, fill) << levels << fill;
    }
    void probesAgreeWithTheTree()
    {
        QFETCH(int, levels);
        QFETCH(double, fill);
        std::mt19937_64 rng(std::uint64_t(levels) * 100 + std::uint64_t(fill * 100));
        for (int rep = 0; rep < 4; ++rep) {
            const Octree t = randomTree(levels, rng, fill);
            const OctreeSnapshot s(t);
            QCOMPARE(s.levels(), levels);
            QCOMPARE(s.solidVoxelCount(), t.solidVoxelCount());
            OctreeSnapshot::Cursor c;
            const Counts counts(t);
            const std::int64_t n = t.size();
            for (std::int64_t z = 0; z < n; ++z)
                for (std::int64_t y = 0; y < n; ++y)
                    for (std::int64_t x = 0; x < n; ++x) {
                        const auto p = s.probe(c, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
                        QCOMPARE(p.solid, t.isSolid(x, y, z));
                        // The node answering is uniform, and (within the grid)
                        // its parent is not: the descent stopped where it must.
                        const int level = std::min(p.level, levels);
                        const std::uint64_t inNode = counts.in({x, y, z}, level);
                        QCOMPARE(inNode, p.solid ? std::uint64_t{1} << (3 * level) : 0);
                        if (p.level < levels) {
                            const std::uint64_t inParent = counts.in({x, y, z}, p.level + 1);
                            QVERIFY(inParent != 0 && inParent != std::uint64_t{1} << (3 * (p.level + 1)));
                        }
                    }
            // Outside the grid nothing is solid.
            QVERIFY(!s.isSolid(-1, 0, 0));
            QVERIFY(!s.isSolid(0, n, 0));
        }
    }

    void wideIndexMatchesTheVoxels_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<double>("fill");
        for (int levels = 1; levels <= 7; ++levels)
            for (double fill : {0.0, 0.002, 0.05, 0.5})
                QTest::addRow("levels %d fill %g", levels, fill) << levels << fill;
    }
    void wideIndexMatchesTheVoxels()
    {
        // Every wide node, walked from the root: a cell's occupied and full
        // bits against the voxels it covers inside the grid (none outside),
        // its partial children where `first` and the Morton rank say, every
        // brick's bits voxel by voxel, and each node reached exactly once.
        QFETCH(int, levels);
        QFETCH(double, fill);
        std::mt19937_64 rng(std::uint64_t(levels) * 31 + std::uint64_t(fill * 1000));
        for (int rep = 0; rep < (levels <= 5 ? 3 : 1); ++rep) {
            Octree t = randomTree(levels, rng, fill);
            if (rep == 2)
                t.fillBox(t.bounds()); // the full tree
            const OctreeSnapshot s(t);
            const std::int64_t n = t.size();
            const int top = s.wideTopLevel();
            QVERIFY(top >= 4 && top % 2 == 0 && top >= s.topLevel() && top <= s.topLevel() + 1);
            QCOMPARE(s.wideNodes(top).size(), std::size_t{1});
            const auto solidIn = [&](Index3 lo, std::int64_t side) {
                std::uint64_t count = 0;
                for (std::int64_t z = lo.z; z < std::min(n, lo.z + side); ++z)
                    for (std::int64_t y = lo.y; y < std::min(n, lo.y + side); ++y)
                        for (std::int64_t x = lo.x; x < std::min(n, lo.x + side); ++x)
                            count += t.isSolid(x, y, z);
                return count;
            };
            std::vector<std::size_t> reached(std::size_t(top) + 1, 0);
            std::size_t bricksReached = 0;
            const std::function<void(int, std::size_t, Index3)> walk = [&](int level, std::size_t idx, Index3 origin) {
                ++reached[std::size_t(level)];
                const OctreeSnapshot::WideNode& node = s.wideNodes(level)[idx];
                QVERIFY((node.full & ~node.occupied) == 0);
                const std::int64_t side = nodeSize(level - 2);
                std::uint32_t rank = 0;
                for (unsigned c = 0; c < 64; ++c) {
                    // Morton order: the rank of a partial cell counts the partial cells before it.
                    const unsigned i = (c & 1u) | ((c >> 2) & 2u), j = ((c >> 1) & 1u) | ((c >> 3) & 2u),
                                   k = ((c >> 2) & 1u) | ((c >> 4) & 2u);
                    QCOMPARE(OctreeSnapshot::wideCell(i, j, k), c);
                    const Index3 lo{origin.x + i * side, origin.y + j * side, origin.z + k * side};
                    const std::uint64_t count = solidIn(lo, side);
                    const bool inside = lo.x + side <= n && lo.y + side <= n && lo.z + side <= n;
                    const bool full = inside && count == std::uint64_t(side * side * side);
                    QCOMPARE(bool((node.occupied >> c) & 1u), count > 0);
                    QCOMPARE(bool((node.full >> c) & 1u), full);
                    if (count == 0 || full)
                        continue;
                    const std::size_t slot = node.first + rank++;
                    if (level - 2 > OctreeSnapshot::kBrickLevel) {
                        QVERIFY(slot < s.wideNodes(level - 2).size());
                        walk(level - 2, slot, lo);
                        continue;
                    }
                    QVERIFY(slot < s.bricks().size());
                    ++bricksReached;
                    std::uint64_t bits = 0;
                    for (unsigned b = 0; b < 64; ++b) {
                        const Index3 v = lo + brickBitOffset(b);
                        if (t.isSolid(v.x, v.y, v.z))
                            bits |= std::uint64_t{1} << b;
                    }
                    QCOMPARE(s.bricks()[slot], bits);
                }
            };
            walk(top, 0, {0, 0, 0});
            std::size_t bytes = 0;
            for (int level = 4; level <= top; level += 2) {
                QCOMPARE(reached[std::size_t(level)], s.wideNodes(level).size());
                bytes += s.wideNodes(level).size() * sizeof(OctreeSnapshot::WideNode);
            }
            QCOMPARE(bricksReached, s.bricks().size());
            QCOMPARE(s.wideBytes(), bytes);
            QVERIFY(s.bytes() >= s.wideBytes() + s.bricks().size() * sizeof(std::uint64_t));
        }
    }

    void densitiesAreSolidFractions()
    {
        std::mt19937_64 rng(7);
        for (int levels = 1; levels <= 5; ++levels) {
            const Octree t = randomTree(levels, rng, 0.2);
            const OctreeSnapshot s(t);
            const Counts counts(t);
            OctreeSnapshot::Cursor c;
            for (int level = 0; level <= levels; ++level) {
                const std::int64_t step = nodeSize(level);
                for (std::int64_t z = 0; z < t.size(); z += step)
                    for (std::int64_t y = 0; y < t.size(); y += step)
                        for (std::int64_t x = 0; x < t.size(); x += step) {
                            const double expected =
                                double(counts.in({x, y, z}, level)) / double(std::uint64_t{1} << (3 * level));
                            // Any point of the node gives the node's value.
                            const std::int64_t dx = std::int64_t(rng() % std::uint64_t(step));
                            const float d =
                                s.density(c, std::uint32_t(x + dx), std::uint32_t(y), std::uint32_t(z), level);
                            QCOMPARE(double(d), double(float(expected)));
                        }
            }
        }
    }

    void deepTreesUseTheDenseTopTable()
    {
        // From 8 levels on, probes far apart start from a dense table of the
        // nodes 5 levels below the root; answers must not change.
        std::mt19937_64 rng(21);
        for (int levels : {8, 9}) {
            Octree t(levels);
            const std::int64_t n = t.size();
            std::uniform_int_distribution<std::int64_t> c(0, n - 1);
            t.fillBox({{0, 0, 0}, {n / 2 - 1, n / 2 - 1, n / 2 - 1}});             // a full level-(L-1) node
            t.fillBox({{n / 2, 0, 0}, {n / 2 + n / 8 - 1, n / 8 - 1, n / 8 - 1}}); // a full level-(L-3) node
            for (int i = 0; i < 20000; ++i)
                t.setSolid(c(rng), c(rng), c(rng), true);
            t.clearBox({{3, 3, 3}, {40, 40, 40}});
            const OctreeSnapshot s(t);
            OctreeSnapshot::Cursor cursor;
            for (int i = 0; i < 200000; ++i) {
                // Alternate far jumps and near steps, as rays do.
                const Index3 p = i % 2 ? Index3{c(rng), c(rng), c(rng)}
                                       : Index3{std::min(n - 1, c(rng) % 4 + 100), c(rng), std::int64_t(i % n)};
                const auto r = s.probe(cursor, std::uint32_t(p.x), std::uint32_t(p.y), std::uint32_t(p.z));
                QCOMPARE(r.solid, t.isSolid(p.x, p.y, p.z));
                QVERIFY(r.level >= 0 && r.level <= levels);
                if (i % 50 == 0) {
                    // A uniform node as reported: check a far corner of it.
                    const Box b = nodeBox(p, r.level);
                    QCOMPARE(t.isSolid(b.max.x, b.min.y, b.max.z), r.solid);
                    QCOMPARE(t.isSolid(b.min.x, b.max.y, b.min.z), r.solid);
                }
            }
            // Densities at every level, against the tree's own counts of a
            // few nodes (through forEachNode: full nodes are 1, partial ones
            // counted voxel by voxel).
            for (int level : {0, 1, 2, 3, 4, 5, 6, levels - 1, levels}) {
                int checked = 0;
                t.forEachNode(level, [&](const Octree::Node& node) {
                    if (checked++ % 97 != 0)
                        return;
                    std::uint64_t count = 0;
                    if (node.full)
                        count = node.bounds.volume();
                    else
                        for (std::int64_t z = node.bounds.min.z; z <= node.bounds.max.z; ++z)
                            for (std::int64_t y = node.bounds.min.y; y <= node.bounds.max.y; ++y)
                                for (std::int64_t x = node.bounds.min.x; x <= node.bounds.max.x; ++x)
                                    count += t.isSolid(x, y, z);
                    const float expected = float(double(count) / double(node.bounds.volume()));
                    const Index3 q = node.bounds.max;
                    QCOMPARE(s.density(cursor, std::uint32_t(q.x), std::uint32_t(q.y), std::uint32_t(q.z), level),
                             expected);
                });
                // And an empty node's density, far from the last query.
                QCOMPARE(s.density(cursor, 10, 10, 10, std::min(level, 2)), 0.0f);
            }
        }
    }

    void coarseMapMatchesTheVoxels_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<double>("fill");
        for (int levels = 1; levels <= 7; ++levels)
            for (double fill : {0.0, 0.002, 0.05})
                QTest::addRow("levels %d fill %g", levels, fill) << levels << fill;
        for (int levels : {8, 10, 13, kMaxLevels})
            QTest::addRow("levels %d sparse", levels) << levels << -1.0;
    }
    void coarseMapMatchesTheVoxels()
    {
        // Each cube's bit against the tree's leaves (a full node sets every
        // cube it overlaps), the bits beyond the grid's side clear, the size
        // rule against bytes(), and the map counted in bytes().
        QFETCH(int, levels);
        QFETCH(double, fill);
        std::mt19937_64 rng(std::uint64_t(levels) * 57 + std::uint64_t(fill * 1000 + 7));
        Octree t(levels);
        if (fill >= 0.0) {
            t = randomTree(levels, rng, fill);
        } else { // deep: sparse voxels, a few boxes of 1 to 200 voxels a side
            std::uniform_int_distribution<std::int64_t> coord(0, t.size() - 1);
            for (int i = 0; i < 3000; ++i)
                t.setSolid(coord(rng), coord(rng), coord(rng), true);
            for (int b = 0; b < 4; ++b) {
                const Index3 lo{coord(rng), coord(rng), coord(rng)};
                const std::int64_t side = 1 + std::int64_t(rng() % 200);
                const std::int64_t m = t.size() - 1;
                t.fillBox({lo, {std::min(m, lo.x + side), std::min(m, lo.y + side), std::min(m, lo.z + side)}});
            }
        }
        for (int rep = 0; rep < 2; ++rep) {
            if (rep == 1)
                t.fillBox(t.bounds()); // the full tree
            const OctreeSnapshot s(t);
            const std::span<const std::uint64_t> rows = s.coarseRows();
            const int side = s.coarseSideBits(), cube = s.coarseLevel();
            const std::size_t rest = s.bytes() - rows.size_bytes();
            QCOMPARE(side, std::min(levels, rest >= (std::size_t{128} << 10) ? 5 : 4));
            QCOMPARE(cube, levels - side);
            QCOMPARE(rows.size(), std::size_t{1} << (2 * side));
            std::vector<std::uint64_t> expected(rows.size(), 0);
            t.forEachLeaf([&](const Octree::Node& n) {
                for (std::int64_t z = n.bounds.min.z >> cube; z <= n.bounds.max.z >> cube; ++z)
                    for (std::int64_t y = n.bounds.min.y >> cube; y <= n.bounds.max.y >> cube; ++y)
                        for (std::int64_t x = n.bounds.min.x >> cube; x <= n.bounds.max.x >> cube; ++x)
                            expected[std::size_t((z << side) | y)] |= std::uint64_t{1} << x;
            });
            std::uint64_t solidCubes = 0;
            for (std::uint64_t row : expected)
                for (int x = 0; x < 64; ++x)
                    solidCubes += (row >> x) & 1u;
            QCOMPARE(s.coarseSolidCubes(), solidCubes);
            for (std::size_t i = 0; i < rows.size(); ++i)
                QVERIFY2(
                    rows[i] == expected[i],
                    qPrintable(
                        QStringLiteral("row %1: %2, expected %3").arg(i).arg(rows[i], 0, 16).arg(expected[i], 0, 16)));
        }
    }

    void fineMapMatchesTheVoxels_data()
    {
        addSlabColumns();
        // Big enough (512 KiB and more) and sparse: a fine map; too small,
        // or spread over the grid so the coarse map is dense: none.
        QTest::addRow("levels 10, 40000 voxels in the lower half") << 10 << 40000 << 1;
        QTest::addRow("levels 10, 40000 voxels in a quarter") << 10 << 40000 << 2;
        QTest::addRow("levels 10, 400 voxels (small)") << 10 << 400 << 1;
        QTest::addRow("levels 10, 400000 voxels everywhere (dense)") << 10 << 400000 << 0;
        QTest::addRow("levels 6, 20000 voxels (64 cubes of one voxel)") << 6 << 20000 << 1;
        QTest::addRow("levels 5, 4000 voxels (no finer map than the coarse)") << 5 << 4000 << 0;
        QTest::addRow("levels 13, 20000 voxels") << 13 << 20000 << 3;
        QTest::addRow("levels 21, 20000 voxels") << 21 << 20000 << 4;
    }
    void fineMapMatchesTheVoxels()
    {
        // Each cube's bit against the tree's leaves, the rule of when the
        // map exists (size of the rest, levels, both maps sparse), its layout,
        // the count of its solid cubes, and its bytes in bytes().
        QFETCH(int, levels);
        QFETCH(int, voxels);
        QFETCH(int, region);
        const std::int64_t n = nodeSize(levels);
        Octree t =
            treeInSlab(levels, voxels, region, 131, {{n - 1, n - 1, (n >> region) - 1}}); // + the far corner's cube
        if (levels >= 10) // full nodes over several fine cubes
            t.fillBox({{0, 0, 0}, {n / 32 - 1, n / 32 - 1, n / 64 - 1}});
        const OctreeSnapshot s(t);
        const std::size_t mapBytes = (s.coarseRows().size() + s.fineRows().size()) * sizeof(std::uint64_t);
        const std::size_t rest = bytesBesideTheMaps(s);
        const std::uint64_t coarseCubes = std::uint64_t{1} << (3 * s.coarseSideBits());
        // The fine map's cubes, from the leaves.
        const int side = 6, cube = levels - side;
        std::vector<std::uint64_t> expected(std::size_t{1} << (2 * side), 0);
        if (cube >= 0)
            t.forEachLeaf([&](const Octree::Node& nd) {
                for (std::int64_t z = nd.bounds.min.z >> cube; z <= nd.bounds.max.z >> cube; ++z)
                    for (std::int64_t y = nd.bounds.min.y >> cube; y <= nd.bounds.max.y >> cube; ++y)
                        for (std::int64_t x = nd.bounds.min.x >> cube; x <= nd.bounds.max.x >> cube; ++x)
                            expected[std::size_t((z << side) | y)] |= std::uint64_t{1} << x;
            });
        std::uint64_t solidCubes = 0;
        for (std::uint64_t row : expected)
            for (int x = 0; x < 64; ++x)
                solidCubes += (row >> x) & 1u;
        const bool exists = rest >= (std::size_t{512} << 10) && levels >= side && s.coarseSideBits() == 5 &&
                            s.coarseSolidCubes() * 4 < coarseCubes * 3 &&
                            solidCubes * 4 < (std::uint64_t{1} << (3 * side)) * 3;
        QCOMPARE(!s.fineRows().empty(), exists);
        if (!exists) {
            QCOMPARE(s.fineSideBits(), 0);
            QCOMPARE(s.fineSolidCubes(), std::uint64_t{0});
            QCOMPARE(mapBytes, s.coarseRows().size_bytes());
            QVERIFY2(levels < 10 || voxels != 40000, "the sparse 1024^3 scenes have a fine map");
            return;
        }
        QVERIFY2(voxels != 400000 && voxels != 400, "the dense and the small scene have none");
        QCOMPARE(s.fineSideBits(), side);
        QCOMPARE(s.fineLevel(), cube);
        QCOMPARE(s.fineRows().size(), std::size_t{1} << (2 * side));
        QCOMPARE(s.fineSolidCubes(), solidCubes);
        QCOMPARE(mapBytes, s.coarseRows().size_bytes() + (std::size_t{32} << 10));
        const std::span<const std::uint64_t> rows = s.fineRows();
        for (std::size_t i = 0; i < rows.size(); ++i)
            QVERIFY2(rows[i] == expected[i],
                     qPrintable(
                         QStringLiteral("row %1: %2, expected %3").arg(i).arg(rows[i], 0, 16).arg(expected[i], 0, 16)));
        // Equal trees, equal snapshots (the maps included).
        QVERIFY(OctreeSnapshot(t) == s);
    }

    void fineDistancesMatchTheMap_data()
    {
        addSlabColumns();
        // A fine map and 2 MiB or more besides the maps: distances; a fine
        // map on a smaller snapshot, or none: no distances.
        QTest::addRow("levels 10, 120000 voxels in a quarter") << 10 << 120000 << 2;
        QTest::addRow("levels 10, 20000 voxels in the lower half (a fine map, under 2 MiB)") << 10 << 20000 << 1;
        QTest::addRow("levels 10, 400 voxels (small)") << 10 << 400 << 1;
        QTest::addRow("levels 6, 20000 voxels") << 6 << 20000 << 1;
        QTest::addRow("levels 12, 120000 voxels in an eighth") << 12 << 120000 << 3;
        QTest::addRow("levels 16, 120000 voxels in an eighth") << 16 << 120000 << 3;
        QTest::addRow("levels 21, 120000 voxels in a sixteenth") << 21 << 120000 << 4;
    }
    void fineDistancesMatchTheMap()
    {
        // Each fine cube's distance against a model: the smallest r (capped
        // at kMaxFineDistance) for which the cubes within r of it on every
        // axis (clipped to the grid) hold a solid one, counted with a summed
        // volume table of the fine map's bits; the rule of when the
        // distances exist, their layout and their bytes in bytes().
        QFETCH(int, levels);
        QFETCH(int, voxels);
        QFETCH(int, region);
        const std::int64_t n = nodeSize(levels);
        // + a lone voxel in the far corner and one on an edge
        const Octree t = treeInSlab(levels, voxels, region, 7919, {{n - 1, n - 1, n - 1}, {n / 2, 0, n - 1}});
        const OctreeSnapshot s(t);
        const std::size_t rest = bytesBesideTheMaps(s);
        const bool exists = !s.fineRows().empty() && rest >= (std::size_t{2} << 20);
        QCOMPARE(!s.fineDistances().empty(), exists);
        if (!exists) {
            QVERIFY2(levels < 10 || voxels != 120000, qPrintable(QString::number(rest)));
            QVERIFY2(voxels != 20000 || levels != 10 || !s.fineRows().empty(), "the 20000-voxel scene has a fine map");
            return;
        }
        QVERIFY2(voxels == 120000, qPrintable(QString::number(rest)));
        QCOMPARE(s.fineDistances().size(), std::size_t{128} << 10);
        constexpr int side = 64;
        const std::span<const std::uint64_t> rows = s.fineRows();
        // sum[(z * 65 + y) * 65 + x]: solid cubes in [0, x) x [0, y) x [0, z).
        std::vector<std::int32_t> sum(std::size_t(side + 1) * (side + 1) * (side + 1), 0);
        const auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) -> std::int32_t& {
            return sum[std::size_t((z * (side + 1) + y) * (side + 1) + x)];
        };
        for (int z = 1; z <= side; ++z)
            for (int y = 1; y <= side; ++y)
                for (int x = 1; x <= side; ++x)
                    at(x, y, z) = std::int32_t((rows[std::size_t(((z - 1) << 6) | (y - 1))] >> (x - 1)) & 1u) +
                                  at(x - 1, y, z) + at(x, y - 1, z) + at(x, y, z - 1) - at(x - 1, y - 1, z) -
                                  at(x - 1, y, z - 1) - at(x, y - 1, z - 1) + at(x - 1, y - 1, z - 1);
        const auto solidIn = [&](std::int64_t x0, std::int64_t y0, std::int64_t z0, std::int64_t x1, std::int64_t y1,
                                 std::int64_t z1) { // inclusive, clipped to the grid
            x0 = std::max<std::int64_t>(x0, 0), y0 = std::max<std::int64_t>(y0, 0), z0 = std::max<std::int64_t>(z0, 0);
            x1 = std::min<std::int64_t>(x1, side - 1) + 1, y1 = std::min<std::int64_t>(y1, side - 1) + 1;
            z1 = std::min<std::int64_t>(z1, side - 1) + 1;
            return at(x1, y1, z1) - at(x0, y1, z1) - at(x1, y0, z1) - at(x1, y1, z0) + at(x0, y0, z1) + at(x0, y1, z0) +
                       at(x1, y0, z0) - at(x0, y0, z0) >
                   0;
        };
        int far = 0;
        for (int z = 0; z < side; ++z)
            for (int y = 0; y < side; ++y)
                for (int x = 0; x < side; ++x) {
                    unsigned expected = OctreeSnapshot::kMaxFineDistance;
                    for (int r = 0; r < OctreeSnapshot::kMaxFineDistance; ++r)
                        if (solidIn(x - r, y - r, z - r, x + r, y + r, z + r)) {
                            expected = unsigned(r);
                            break;
                        }
                    far += expected >= 2;
                    const unsigned got = s.fineDistance(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
                    if (got != expected)
                        QFAIL(qPrintable(QStringLiteral("cube (%1 %2 %3): distance %4, expected %5")
                                             .arg(x)
                                             .arg(y)
                                             .arg(z)
                                             .arg(got)
                                             .arg(expected)));
                    const std::size_t i = std::size_t(x | (y << 6) | (z << 12));
                    QCOMPARE(unsigned(s.fineDistances()[i >> 1] >> ((i & 1u) * 4u)) & 15u, got);
                }
        QVERIFY2(far > 20000, qPrintable(QString::number(far))); // a scene with room to leap
        QVERIFY(OctreeSnapshot(t) == s);
    }

    void emptyAndFullTrees()
    {
        for (int levels = 1; levels <= 6; ++levels) {
            Octree t(levels);
            const OctreeSnapshot empty(t);
            QVERIFY(empty.empty());
            OctreeSnapshot::Cursor c;
            const auto p = empty.probe(c, 0, 0, 0);
            QVERIFY(!p.solid);
            QVERIFY(p.level >= levels);
            QCOMPARE(empty.density(c, 0, 0, 0, levels), 0.0f);
            t.fillBox(t.bounds());
            const OctreeSnapshot full(t);
            const auto q = full.probe(c, std::uint32_t(t.size() - 1), 0, 0);
            QVERIFY(q.solid);
            QCOMPARE(q.level, levels);
            QCOMPARE(full.density(c, 0, 0, 0, levels), 1.0f);
            QCOMPARE(full.density(c, 0, 0, 0, 0), 1.0f);
        }
    }

    void equalTreesGiveEqualSnapshots()
    {
        std::mt19937_64 rng(3);
        const Octree a = randomTree(6, rng, 0.05);
        Octree b(6);
        std::vector<Index3> voxels;
        a.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) { voxels.push_back({x, y, z}); });
        std::shuffle(voxels.begin(), voxels.end(), rng);
        for (const Index3& v : voxels) // a different history: extra voxels set and cleared
            b.setSolid(v.z, v.x, v.y, true);
        for (const Index3& v : voxels)
            b.setSolid(v.z, v.x, v.y, a.isSolid(v.z, v.x, v.y));
        for (const Index3& v : voxels)
            b.setSolid(v.x, v.y, v.z, true);
        QVERIFY(a == b);
        QVERIFY(OctreeSnapshot(a) == OctreeSnapshot(b));
        b.setSolid(voxels[0].x, voxels[0].y, voxels[0].z, false);
        QVERIFY(!(OctreeSnapshot(a) == OctreeSnapshot(b)));
        QVERIFY(OctreeSnapshot(a).bytes() >= a.bytes());
    }
};

QTEST_APPLESS_MAIN(TestOctreeSnapshot)
#include "TestOctreeSnapshot.moc"
