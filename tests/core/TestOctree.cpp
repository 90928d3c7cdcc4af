// Tests for voxtree/Octree.h: edits against a std::set model, pruning and
// collapse with exact node counts, bulk operations, inspection, limits.
#include "LevelRows.h"

#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <QTest>

#include <algorithm>
#include <array>
#include <initializer_list>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <tuple>
#include <utility>

using namespace voxtree;

namespace {

using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t>;
using Model = std::set<Key>;

Octree fromModel(int levels, const Model& m)
{
    Octree t(levels);
    for (const auto& [x, y, z] : m)
        t.setSolid(x, y, z, true);
    return t;
}

/// One edit of a tree and of its model alike: through cursor c, or through
/// the tree's own setSolid when c is null.
void editBoth(Octree& t, Model& m, Octree::Cursor* c, const Key& k, bool solid)
{
    const auto [x, y, z] = k;
    if (c)
        t.setSolid(*c, x, y, z, solid);
    else
        t.setSolid(x, y, z, solid);
    if (solid)
        m.insert(k);
    else
        m.erase(k);
}

bool isSolidAt(const Octree& t, Octree::Cursor& c, const Key& k)
{
    return t.isSolid(c, std::get<0>(k), std::get<1>(k), std::get<2>(k));
}

/// Cursor c's probe of voxel k, and a fresh cursor's (which reads the
/// storage itself, from the root): what c knows must not change the answer.
std::pair<Octree::Probe, Octree::Probe> probeWithFresh(const Octree& t, Octree::Cursor& c, const Key& k)
{
    Octree::Cursor fresh;
    const auto ux = std::uint32_t(std::get<0>(k)), uy = std::uint32_t(std::get<1>(k)),
               uz = std::uint32_t(std::get<2>(k));
    return {t.probe(c, ux, uy, uz), t.probe(fresh, ux, uy, uz)};
}

Model toModel(const Octree& t)
{
    Model m;
    t.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) { m.insert({x, y, z}); });
    return m;
}

/// The octree's logical node counts computed independently from a voxel set:
/// a node exists at level k when its region holds a solid voxel and no
/// ancestor (or itself, for the children) is entirely solid.
std::vector<std::uint64_t> referenceCounts(int levels, const Model& m)
{
    std::vector<std::uint64_t> counts(std::size_t(levels) + 1, 0);
    std::vector<std::map<Key, std::uint64_t>> perLevel(std::size_t(levels) + 1);
    for (const auto& [x, y, z] : m)
        for (int l = 0; l <= levels; ++l)
            ++perLevel[std::size_t(l)][{x >> l, y >> l, z >> l}];
    const auto isFull = [&](int l, const Key& k) {
        const auto it = perLevel[std::size_t(l)].find(k);
        return it != perLevel[std::size_t(l)].end() && it->second == (std::uint64_t{1} << (3 * l));
    };
    for (int l = 0; l <= levels; ++l)
        for (const auto& [k, n] : perLevel[std::size_t(l)]) {
            bool hidden = false;
            for (int a = l + 1; a <= levels && !hidden; ++a) {
                const int d = a - l;
                hidden = isFull(a, {std::get<0>(k) >> d, std::get<1>(k) >> d, std::get<2>(k) >> d});
            }
            if (!hidden)
                ++counts[std::size_t(l)];
        }
    return counts;
}

/// Canonical: after any edits, t equals a tree built directly from its
/// voxel set m, with the same bytes and node counts (and, up to 10 levels,
/// the counts referenceCounts() derives from m alone).
void compareWithDirectBuild(const Octree& t, int levels, const Model& m)
{
    const Octree direct = fromModel(levels, m);
    QVERIFY(t == direct);
    QCOMPARE(t.bytes(), direct.bytes());
    QCOMPARE(t.nodesPerLevel(), direct.nodesPerLevel());
    if (levels <= 10)
        QCOMPARE(t.nodesPerLevel(), referenceCounts(levels, m));
}

/// After a run of edits through cursors: each cursor finds every voxel of
/// the model, the storage is valid, and the tree equals a direct build.
void compareAfterEdits(const Octree& t, int levels, const Model& m, std::initializer_list<Octree::Cursor*> cursors)
{
    for (Octree::Cursor* c : cursors)
        for (const auto& [x, y, z] : m)
            QVERIFY(t.isSolid(*c, x, y, z));
    QVERIFY(t.validate());
    QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
    compareWithDirectBuild(t, levels, m);
}

} // namespace

class TestOctree : public QObject {
    Q_OBJECT

private slots:
    void levelsAreLimited_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<bool>("ok");
        QTest::newRow("0") << 0 << false;
        QTest::newRow("-1") << -1 << false;
        QTest::newRow("1") << 1 << true;
        QTest::newRow("2") << 2 << true;
        QTest::newRow("3") << 3 << true;
        QTest::newRow("20") << 20 << true;
        QTest::newRow("21 (max)") << 21 << true;
        QTest::newRow("22") << 22 << false;
    }
    void levelsAreLimited()
    {
        QFETCH(int, levels);
        QFETCH(bool, ok);
        if (ok) {
            Octree t(levels);
            QCOMPARE(t.size(), std::int64_t{1} << levels);
            QVERIFY(t.empty());
            QCOMPARE(t.nodesPerLevel().size(), std::size_t(levels) + 1);
        } else {
            QVERIFY_THROWS_EXCEPTION(Error, Octree{levels});
        }
    }

    void outOfRangeIsReported()
    {
        Octree t(4);
        t.setSolid(3, 3, 3, true);
        const auto before = t.encode();
        for (const Key& k :
             {Key{-1, 0, 0}, Key{0, -1, 0}, Key{0, 0, -1}, Key{16, 0, 0}, Key{0, 16, 0}, Key{0, 0, 16},
              Key{INT64_MIN, 0, 0}, Key{INT64_MAX, INT64_MAX, INT64_MAX}, Key{std::int64_t{1} << 32, 0, 0}}) {
            const auto [x, y, z] = k;
            QVERIFY(!t.isSolid(x, y, z));
            try {
                t.setSolid(x, y, z, true);
                QFAIL("setSolid outside the grid did not throw");
            } catch (const Error& e) {
                QCOMPARE(e.kind(), Error::Kind::OutOfRange);
                QVERIFY(QString(e.what()).contains("outside the grid"));
            }
        }
        QVERIFY_THROWS_EXCEPTION(Error, t.fillBox({{0, 0, 0}, {16, 1, 1}}));
        QVERIFY_THROWS_EXCEPTION(Error, t.fillBox({{-1, 0, 0}, {1, 1, 1}}));
        QCOMPARE(t.encode(), before);
        QVERIFY(t.isSolid(3, 3, 3));
    }

    // The original blog code indexed the parent's children with (x, y, y) on
    // removal; voxels that differ only in z (or only in y) would then be
    // confused.
    void removalUsesTheRightChild_data()
    {
        QTest::addColumn<int>("levels");
        QTest::newRow("3") << 3;
        QTest::newRow("8") << 8;
        QTest::newRow("21") << 21;
    }
    void removalUsesTheRightChild()
    {
        QFETCH(int, levels);
        const std::int64_t h = std::int64_t{1} << (levels - 1);
        Octree t(levels);
        t.setSolid(0, h, 0, true); // child (0,1,0)
        t.setSolid(0, 0, h, true); // child (0,0,1)
        t.setSolid(0, h, h, true); // child (0,1,1)
        t.setSolid(0, h, 0, false);
        QVERIFY(!t.isSolid(0, h, 0));
        QVERIFY(t.isSolid(0, 0, h));
        QVERIFY(t.isSolid(0, h, h));
        t.setSolid(0, 0, h, false);
        QVERIFY(t.isSolid(0, h, h));
        QCOMPARE(t.solidVoxelCount(), std::uint64_t{1});
        QVERIFY(t == fromModel(levels, {{0, h, h}}));
        QVERIFY(t.validate());
    }

    // The original never removed parents that became empty.
    void clearingPrunesToTheRoot_data()
    {
        QTest::addColumn<int>("levels");
        for (int l : {1, 2, 3, 4, 10, 21})
            QTest::newRow(qPrintable(QString::number(l))) << l;
    }
    void clearingPrunesToTheRoot()
    {
        QFETCH(int, levels);
        Octree t(levels);
        const std::size_t emptyBytes = t.bytes();
        const std::int64_t m = t.size() - 1;
        t.setSolid(m, 0, m, true);
        t.setSolid(m, m, m, true);
        QVERIFY(t.bytes() > emptyBytes);
        t.setSolid(m, 0, m, false);
        QCOMPARE(t.nodesPerLevel(), fromModel(levels, {{m, m, m}}).nodesPerLevel());
        QCOMPARE(t.bytes(), fromModel(levels, {{m, m, m}}).bytes());
        t.setSolid(m, m, m, false);
        QVERIFY(t.empty());
        QCOMPARE(t.bytes(), emptyBytes);
        QCOMPARE(t.nodesPerLevel(), std::vector<std::uint64_t>(std::size_t(levels) + 1, 0));
        QVERIFY(t == Octree(levels));
        QVERIFY(t.validate());
    }

    void exactNodeCountsForOneVoxel()
    {
        Octree t(10);
        t.setSolid(5, 6, 7, true);
        QCOMPARE(t.nodesPerLevel(), std::vector<std::uint64_t>(11, 1));
        // root record + one record per level 9..3 + a brick: 9 words.
        QCOMPARE(t.bytes(), std::size_t(9 * 8));
    }

    void randomEditsMatchAModel_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("span"); // coordinates drawn from [0, span) to force collapses
        QTest::addColumn<int>("ops");
        QTest::newRow("levels 1") << 1 << 2 << 20000;
        QTest::newRow("levels 2") << 2 << 4 << 20000;
        QTest::newRow("levels 3") << 3 << 8 << 50000;
        QTest::newRow("levels 5 dense") << 5 << 8 << 100000;
        QTest::newRow("levels 10") << 10 << 1024 << 100000;
        QTest::newRow("levels 10 clustered") << 10 << 16 << 100000;
        // Big enough for the node table (pools of 8x its size): levels 7 and 10.
        QTest::newRow("levels 7 node table") << 7 << 128 << 400000;
        QTest::newRow("levels 10 node table") << 10 << 1024 << 400000;
        QTest::newRow("levels 21 (max)") << 21 << (1 << 21) << 100000;
        QTest::newRow("levels 21 clustered") << 21 << 12 << 100000;
    }
    void randomEditsMatchAModel()
    {
        QFETCH(int, levels);
        QFETCH(int, span);
        QFETCH(int, ops);
        std::mt19937_64 rng(std::uint64_t(levels) * 1000 + std::uint64_t(span));
        const std::int64_t top = (std::int64_t{1} << levels) - span; // clustered runs sit at the far corner
        std::uniform_int_distribution<std::int64_t> coord(0, span - 1);
        Octree t(levels);
        Octree::Cursor cursor;
        Model m;
        for (int i = 0; i < ops; ++i) {
            const Key k{top + coord(rng), top + coord(rng), top + coord(rng)};
            const bool solid = (rng() % 100) < 60;
            const auto [x, y, z] = k;
            if (rng() % 2)
                t.setSolid(cursor, x, y, z, solid);
            else
                t.setSolid(x, y, z, solid);
            if (solid)
                m.insert(k);
            else
                m.erase(k);
            if (i % 97 == 0) {
                const Key q{top + coord(rng), top + coord(rng), top + coord(rng)};
                const auto [qx, qy, qz] = q;
                QCOMPARE(t.isSolid(cursor, qx, qy, qz), m.count(q) == 1);
            }
        }
        QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
        for (const auto& [x, y, z] : m)
            QVERIFY(t.isSolid(cursor, x, y, z));
        QVERIFY(toModel(t) == m);
        QVERIFY(t.validate());
        compareWithDirectBuild(t, levels, m);
    }

    void denseBlockCollapses()
    {
        Octree t(10);
        Octree::Cursor c;
        for (int z = 128; z < 256; ++z)
            for (int y = 128; y < 256; ++y)
                for (int x = 128; x < 256; ++x)
                    t.setSolid(c, x, y, z, true);
        QCOMPARE(t.solidVoxelCount(), std::uint64_t(128 * 128 * 128));
        QVERIFY2(t.bytes() < 1024, qPrintable(QString::number(t.bytes())));
        std::vector<std::uint64_t> expected(11, 0);
        expected[7] = expected[8] = expected[9] = expected[10] = 1;
        QCOMPARE(t.nodesPerLevel(), expected);
        const std::size_t collapsed = t.bytes();

        // Editing a collapsed node expands it; restoring collapses it again.
        t.setSolid(c, 200, 201, 202, false);
        QVERIFY(!t.isSolid(200, 201, 202));
        QVERIFY(t.isSolid(200, 201, 203));
        QCOMPARE(t.solidVoxelCount(), std::uint64_t(128 * 128 * 128 - 1));
        QCOMPARE(t.nodesPerLevel()[0], std::uint64_t(7));
        QVERIFY(t.validate());
        t.setSolid(c, 200, 201, 202, true);
        QCOMPARE(t.bytes(), collapsed);
        QCOMPARE(t.nodesPerLevel(), expected);
    }

    void wholeGridAtMaximumDepth()
    {
        Octree t(kMaxLevels);
        t.fillBox(t.bounds());
        QCOMPARE(t.solidVoxelCount(), std::uint64_t{1} << 63);
        const auto counts = t.nodesPerLevel();
        QCOMPARE(counts.back(), std::uint64_t(1));
        QCOMPARE(std::accumulate(counts.begin(), counts.end(), std::uint64_t{0}), std::uint64_t(1));
        const std::int64_t m = t.size() - 1;
        t.setSolid(m, m, m, false);
        t.setSolid(0, 0, 0, false);
        QCOMPARE(t.solidVoxelCount(), (std::uint64_t{1} << 63) - 2);
        QVERIFY(!t.isSolid(m, m, m));
        QVERIFY(t.isSolid(m - 1, m, m));
        QVERIFY(t.validate());
    }

    void smallestTrees()
    {
        Octree one(1);
        for (int i = 0; i < 8; ++i)
            one.setSolid(i & 1, (i >> 1) & 1, (i >> 2) & 1, true);
        QCOMPARE(one.nodesPerLevel(), (std::vector<std::uint64_t>{0, 1}));
        QVERIFY_THROWS_EXCEPTION(Error, one.setSolid(2, 0, 0, true));
        one.setSolid(1, 1, 1, false);
        QCOMPARE(one.nodesPerLevel(), (std::vector<std::uint64_t>{7, 1}));

        Octree two(2);
        two.fillBox(two.bounds());
        QCOMPARE(two.nodesPerLevel(), (std::vector<std::uint64_t>{0, 0, 1}));
        QCOMPARE(two.solidVoxelCount(), std::uint64_t(64));
        QVERIFY(two.validate());
    }

    void fillBoxMatchesVoxelEdits_data()
    {
        QTest::addColumn<int>("levels");
        QTest::newRow("2") << 2;
        QTest::newRow("5") << 5;
        QTest::newRow("7") << 7;
    }
    void fillBoxMatchesVoxelEdits()
    {
        QFETCH(int, levels);
        std::mt19937_64 rng{std::uint64_t(levels)};
        const std::int64_t n = std::int64_t{1} << levels;
        std::uniform_int_distribution<std::int64_t> coord(0, n - 1);
        Octree t(levels);
        Model m;
        for (int i = 0; i < 60; ++i) {
            std::int64_t a[3], b[3];
            for (int k = 0; k < 3; ++k) {
                a[k] = coord(rng);
                b[k] = std::min(n - 1, a[k] + std::int64_t(rng() % std::uint64_t(n / 2 + 1)));
            }
            const Box box{{a[0], a[1], a[2]}, {b[0], b[1], b[2]}};
            const bool solid = rng() % 3 != 0;
            t.fillBox(box, solid);
            for (std::int64_t z = a[2]; z <= b[2]; ++z)
                for (std::int64_t y = a[1]; y <= b[1]; ++y)
                    for (std::int64_t x = a[0]; x <= b[0]; ++x)
                        solid ? (void)m.insert({x, y, z}) : (void)m.erase({x, y, z});
            QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
        }
        QVERIFY(toModel(t) == m);
        QVERIFY(t.validate());
        QVERIFY(t == fromModel(levels, m));
        QCOMPARE(t.bytes(), fromModel(levels, m).bytes());
        t.clearBox(t.bounds());
        QVERIFY(t.empty());
        QCOMPARE(t.bytes(), Octree(levels).bytes());
    }

    // Big boxes cost their surface, measured in nodes of the size the faces
    // are aligned to: a half-grid of 2^60 voxels is a handful of nodes.
    void fillBoxIsSurfaceProportional()
    {
        Octree t(20);
        const std::int64_t h = t.size() / 2;
        t.fillBox({{0, 0, h}, {t.size() - 1, t.size() - 1, t.size() - 1}});
        QCOMPARE(t.solidVoxelCount(), std::uint64_t{1} << 59);
        QVERIFY2(t.bytes() < 64, qPrintable(QString::number(t.bytes())));
        t.fillBox({{1, 2, 3}, {1000, 900, 800}});
        QCOMPARE(t.solidVoxelCount(), (std::uint64_t{1} << 59) + std::uint64_t(1000) * 899 * 798);
        QVERIFY(t.isSolid(1, 2, 3));
        QVERIFY(!t.isSolid(0, 2, 3));
        QVERIFY(t.isSolid(1000, 900, 800));
        QVERIFY(!t.isSolid(1001, 900, 800));
        QVERIFY(t.validate());
        t.clearBox({{2, 3, 4}, {999, 899, 799}});
        QCOMPARE(t.solidVoxelCount(),
                 (std::uint64_t{1} << 59) + std::uint64_t(1000) * 899 * 798 - std::uint64_t(998) * 897 * 796);
    }

    // A box whose faces cut trillions of bricks would need terabytes: it is
    // refused up front with the estimate, and the tree is unchanged.
    void hugeUnalignedBoxIsRefused()
    {
        Octree t(21);
        t.setSolid(5, 5, 5, true);
        const auto before = t.encode();
        try {
            t.fillBox({{1, 1, 1}, {t.size() - 2, t.size() - 2, t.size() - 2}});
            QFAIL("an impossible fill did not throw");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Budget);
            QVERIFY2(QString(e.what()).contains("GiB"), e.what());
        }
        QCOMPARE(t.encode(), before);
        // A smaller budget applies to point edits too, before anything changes.
        Octree small(21);
        small.setMemoryBudget(4096);
        std::int64_t i = 0;
        try {
            for (; i < 1000; ++i)
                small.setSolid(i * 64, 0, 0, true);
            QFAIL("the budget was never enforced");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Budget);
        }
        QVERIFY(small.reservedBytes() <= 4096);
        QCOMPARE(small.solidVoxelCount(), std::uint64_t(i));
        QVERIFY(small.validate());
        QVERIFY(!small.isSolid(i * 64, 0, 0));
    }

    void mergeIsUnion()
    {
        std::mt19937_64 rng(7);
        std::uniform_int_distribution<std::int64_t> coord(0, 31);
        Model ma, mb;
        for (int i = 0; i < 4000; ++i) {
            ma.insert({coord(rng), coord(rng), coord(rng) / 2});
            mb.insert({coord(rng) / 2, coord(rng), coord(rng)});
        }
        Octree a = fromModel(5, ma);
        const Octree b = fromModel(5, mb);
        a.fillBox({{0, 0, 0}, {7, 7, 7}});
        for (std::int64_t z = 0; z < 8; ++z)
            for (std::int64_t y = 0; y < 8; ++y)
                for (std::int64_t x = 0; x < 8; ++x)
                    ma.insert({x, y, z});
        a.merge(b);
        Model u = ma;
        u.insert(mb.begin(), mb.end());
        QVERIFY(toModel(a) == u);
        QVERIFY(a == fromModel(5, u));
        QVERIFY(a.validate());
        QVERIFY_THROWS_EXCEPTION(Error, a.merge(Octree(6)));
    }

    void probeNamesTheLargestUniformNode()
    {
        // For every voxel of random block scenes: every voxel of the node
        // the probe names shares its answer, and some probes name whole
        // nodes (what lets a ray skip them).
        int skipping = 0;
        for (int levels : {3, 4, 5}) {
            std::mt19937_64 rng(std::uint64_t(levels) * 17);
            Octree tree(levels);
            const std::int64_t n = tree.size();
            for (int i = 0; i < 6; ++i) {
                const std::int64_t s = std::int64_t(1) << (rng() % std::uint64_t(levels));
                const Index3 lo{std::int64_t(rng() % std::uint64_t(n)) & ~(s - 1),
                                std::int64_t(rng() % std::uint64_t(n)) & ~(s - 1),
                                std::int64_t(rng() % std::uint64_t(n)) & ~(s - 1)};
                tree.fillBox({lo, lo + Index3{s - 1, s - 1, s - 1}}, i % 3 != 2);
            }
            for (int i = 0; i < 40; ++i)
                tree.setSolid(std::int64_t(rng() % std::uint64_t(n)), std::int64_t(rng() % std::uint64_t(n)),
                              std::int64_t(rng() % std::uint64_t(n)), true);
            Octree::Cursor cursor;
            for (std::int64_t z = 0; z < n; ++z)
                for (std::int64_t y = 0; y < n; ++y)
                    for (std::int64_t x = 0; x < n; ++x) {
                        const Octree::Probe p =
                            tree.probe(cursor, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
                        QCOMPARE(p.solid, tree.isSolid(x, y, z));
                        const std::int64_t s = nodeSize(p.level);
                        const Index3 base{x & ~(s - 1), y & ~(s - 1), z & ~(s - 1)};
                        for (std::int64_t k = 0; k < s && base.z + k < n; ++k)
                            for (std::int64_t j = 0; j < s && base.y + j < n; ++j)
                                for (std::int64_t i2 = 0; i2 < s && base.x + i2 < n; ++i2)
                                    if (tree.isSolid(base.x + i2, base.y + j, base.z + k) != p.solid)
                                        QFAIL("a voxel of the probed node differs");
                        skipping += p.level > 0;
                    }
        }
        QVERIFY(skipping > 0);
    }

    void brickBitsAreTheBricksVoxels()
    {
        for (int levels : {1, 2, 3, 6}) {
            std::mt19937_64 rng(std::uint64_t(levels) * 5 + 1);
            Octree tree(levels);
            const std::int64_t n = tree.size();
            if (levels >= 3)
                tree.fillBox({{0, 0, 0}, {n / 2 - 1, n / 2 - 1, n / 2 - 1}}); // full nodes
            for (int i = 0; i < 3 * int(n); ++i)
                tree.setSolid(std::int64_t(rng() % std::uint64_t(n)), std::int64_t(rng() % std::uint64_t(n)),
                              std::int64_t(rng() % std::uint64_t(n)), rng() % 3 != 0);
            Octree::Cursor cursor;
            int full = 0, partial = 0;
            for (std::int64_t z = 0; z < n; z += 4)
                for (std::int64_t y = 0; y < n; y += 4)
                    for (std::int64_t x = 0; x < n; x += 4) {
                        std::uint64_t expected = 0;
                        for (unsigned bit = 0; bit < 64; ++bit) {
                            const Index3 o = brickBitOffset(bit);
                            if (tree.isSolid(x + o.x, y + o.y, z + o.z))
                                expected |= std::uint64_t{1} << bit;
                        }
                        // Asked at any voxel of the brick, in any order.
                        const Index3 at{x + std::int64_t(rng() % 4), y + std::int64_t(rng() % 4),
                                        z + std::int64_t(rng() % 4)};
                        const std::uint64_t got =
                            tree.brickBits(cursor, std::uint32_t(std::min(at.x, n - 1)),
                                           std::uint32_t(std::min(at.y, n - 1)), std::uint32_t(std::min(at.z, n - 1)));
                        QCOMPARE(got, expected);
                        full += expected == ~std::uint64_t{0};
                        partial += expected != 0 && expected != ~std::uint64_t{0};
                    }
            QVERIFY(partial > 0);
            if (levels >= 3)
                QVERIFY(full > 0);
            // Back and forth between bricks, as a mesher reading chunk
            // borders does: answers from the cursor's recent bricks too.
            for (int i = 0; i < 2000; ++i) {
                const Index3 v{std::int64_t(rng() % std::uint64_t(n)), std::int64_t(rng() % std::uint64_t(n)),
                               std::int64_t(rng() % std::uint64_t(n))};
                const Index3 b{v.x & ~3, v.y & ~3, v.z & ~3};
                std::uint64_t expected = 0;
                for (unsigned bit = 0; bit < 64; ++bit) {
                    const Index3 o = brickBitOffset(bit);
                    if (tree.isSolid(b.x + o.x, b.y + o.y, b.z + o.z))
                        expected |= std::uint64_t{1} << bit;
                }
                tree.isSolid(cursor, v.x ^ 4, v.y, v.z); // another brick in between
                QCOMPARE(tree.brickBits(cursor, std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z)), expected);
            }
        }
    }

    void forEachNodeAgreesWithCounts()
    {
        std::mt19937_64 rng(3);
        std::uniform_int_distribution<std::int64_t> coord(0, 63);
        Octree t(6);
        for (int i = 0; i < 3000; ++i)
            t.setSolid(coord(rng) / 4, coord(rng), coord(rng), true);
        t.fillBox({{32, 32, 32}, {63, 63, 63}});
        const auto counts = t.nodesPerLevel();
        for (int level = 0; level <= 6; ++level) {
            std::uint64_t n = 0;
            t.forEachNode(level, [&](const Octree::Node& node) {
                ++n;
                QCOMPARE(node.level, level);
                QCOMPARE(node.bounds, nodeBox(node.bounds.min, level));
                // A node is full exactly when all its voxels are solid.
                bool allSolid = true, anySolid = false;
                for (std::int64_t z = node.bounds.min.z; z <= node.bounds.max.z; ++z)
                    for (std::int64_t y = node.bounds.min.y; y <= node.bounds.max.y; ++y)
                        for (std::int64_t x = node.bounds.min.x; x <= node.bounds.max.x; ++x) {
                            const bool s = t.isSolid(x, y, z);
                            allSolid = allSolid && s;
                            anySolid = anySolid || s;
                        }
                QVERIFY(anySolid);
                QCOMPARE(node.full, allSolid);
            });
            QCOMPARE(n, counts[std::size_t(level)]);
        }
        QVERIFY_THROWS_EXCEPTION(Error, t.forEachNode(7, [](const Octree::Node&) {}));
        QVERIFY_THROWS_EXCEPTION(Error, t.forEachNode(-1, [](const Octree::Node&) {}));
        std::uint64_t leafVoxels = 0;
        t.forEachLeaf([&](const Octree::Node& leaf) {
            QVERIFY(leaf.full);
            leafVoxels += leaf.bounds.volume();
        });
        QCOMPARE(leafVoxels, t.solidVoxelCount());
    }

    void cursorSurvivesForeignEdits()
    {
        Octree t(8);
        Octree::Cursor c;
        t.setSolid(c, 10, 10, 10, true);
        QVERIFY(t.isSolid(c, 10, 10, 10));
        t.setSolid(11, 10, 10, true); // restructures the brick the cursor points at
        t.fillBox({{0, 0, 0}, {9, 9, 9}});
        QVERIFY(t.isSolid(c, 11, 10, 10));
        QVERIFY(t.isSolid(c, 5, 5, 5));
        t.clear();
        QVERIFY(!t.isSolid(c, 10, 10, 10));
        t.setSolid(c, 10, 10, 10, true);
        Octree copy = t;
        QVERIFY(copy.isSolid(c, 10, 10, 10)); // a cursor moves between trees safely
        copy.setSolid(c, 10, 10, 10, false);
        QVERIFY(t.isSolid(c, 10, 10, 10));
        QVERIFY(!copy.isSolid(c, 10, 10, 10));
    }

    void nodeTableFollowsWholeTreeEdits()
    {
        // Enough voxels that the tree keeps its node table; every whole-tree
        // edit must leave point queries and point edits right afterwards.
        std::mt19937_64 rng(7);
        std::uniform_int_distribution<std::int64_t> coord(0, 1023);
        Octree t(10);
        Octree::Cursor c;
        Model m;
        const auto addRandom = [&](int n) {
            for (int i = 0; i < n; ++i) {
                const Key k{coord(rng), coord(rng), coord(rng)};
                t.setSolid(c, std::get<0>(k), std::get<1>(k), std::get<2>(k), true);
                m.insert(k);
            }
        };
        const auto check = [&](const char* step) {
            for (int i = 0; i < 20000; ++i) {
                const Key q{coord(rng), coord(rng), coord(rng)};
                const auto [x, y, z] = q;
                QVERIFY2(t.isSolid(c, x, y, z) == (m.count(q) == 1), step);
            }
            int n = 0;
            for (const auto& [x, y, z] : m)
                if (n++ % 13 == 0)
                    QVERIFY2(t.isSolid(c, x, y, z), step);
            QVERIFY2(t.validate(), step);
        };
        const auto boxIntoModel = [&](const Box& b, bool solid) {
            for (std::int64_t z = b.min.z; z <= b.max.z; ++z)
                for (std::int64_t y = b.min.y; y <= b.max.y; ++y)
                    for (std::int64_t x = b.min.x; x <= b.max.x; ++x)
                        if (solid)
                            m.insert({x, y, z});
                        else
                            m.erase({x, y, z});
        };
        addRandom(200000);
        check("point inserts");
        const Box b1{{100, 200, 300}, {163, 263, 363}};
        t.fillBox(b1);
        boxIntoModel(b1, true);
        check("fillBox");
        addRandom(20000);
        check("point inserts after fillBox");
        const Box b2{{120, 220, 320}, {140, 240, 340}};
        t.clearBox(b2);
        boxIntoModel(b2, false);
        addRandom(20000);
        check("clearBox");
        Octree other(10);
        for (int i = 0; i < 50000; ++i) {
            const Key k{coord(rng), coord(rng), coord(rng)};
            other.setSolid(std::get<0>(k), std::get<1>(k), std::get<2>(k), true);
            m.insert(k);
        }
        t.merge(other);
        check("merge");
        addRandom(20000);
        t.compact();
        check("compact");
        addRandom(20000);
        Octree copy(10);
        copy = t;
        t = copy;
        check("copy assignment");
        addRandom(20000);
        check("point inserts after copy");
        for (auto it = m.begin(); it != m.end();) {
            if (rng() % 2) {
                const auto [x, y, z] = *it;
                t.setSolid(c, x, y, z, false);
                it = m.erase(it);
            } else {
                ++it;
            }
        }
        check("point removals");
        QVERIFY(t == fromModel(10, m));
    }

    void cursorAlternatingBetweenBricks()
    {
        // A scan that alternates between places, editing so that bricks are
        // created, moved by their siblings, filled (collapsed) and emptied.
        Octree t(6);
        Octree::Cursor c;
        Model m;
        for (int pass = 0; pass < 2; ++pass) {
            const bool solid = pass == 0;
            for (std::int64_t z = 0; z < 8; ++z)
                for (std::int64_t y = 0; y < 8; ++y)
                    for (std::int64_t x = 0; x < 8; ++x)
                        for (const std::int64_t base : {0, 40, 20}) {
                            t.setSolid(c, base + x, y, z, solid);
                            if (solid)
                                m.insert({base + x, y, z});
                            else
                                m.erase({base + x, y, z});
                            QCOMPARE(t.isSolid(c, base + x, y, z), solid);
                            QCOMPARE(t.isSolid(c, base + ((x + 5) & 7), y, z),
                                     m.count({base + ((x + 5) & 7), y, z}) == 1);
                        }
            QVERIFY(toModel(t) == m);
            QVERIFY(t.validate());
            QVERIFY(t == fromModel(6, m));
        }
        QVERIFY(t.empty());
        QCOMPARE(t.bytes(), std::size_t(8)); // the root alone
    }

    void cachedAnswersKeepProbesExact()
    {
        // One cursor alternating between far-apart partial bricks answers
        // from its brick cache without moving (isSolid); probe and brickBits
        // through the same cursor must still name the voxel's own brick, as
        // a fresh cursor does. Near both ends of the deepest grid too.
        for (int levels : {5, 10, kMaxLevels}) {
            Octree t(levels);
            const std::int64_t n = t.size();
            const std::array<Index3, 4> places{Index3{0, 0, 0}, Index3{n - 16, n - 16, n - 16}, Index3{n / 2, 4, n - 8},
                                               Index3{8, n / 2 + 4, 12}};
            for (std::size_t k = 0; k < places.size(); ++k) {
                const Index3& p = places[k];
                for (std::int64_t i = 0; i < 4; ++i)
                    t.setSolid(p.x + i, p.y + (i & 1), p.z, true);         // partial bricks,
                t.setSolid(p.x + std::int64_t(k), p.y + 3, p.z + 3, true); // each its own
            }
            Octree::Cursor c;
            for (int round = 0; round < 100; ++round) // arms the cache, then answers from it
                for (const Index3& p : places) {
                    QVERIFY(t.isSolid(c, p.x + round % 4, p.y + (round % 4 & 1), p.z));
                    QVERIFY(!t.isSolid(c, p.x + 1, p.y + 3, p.z + 2));
                }
            for (int round = 0; round < 4; ++round)
                for (const Index3& p : places) {
                    const auto x = std::uint32_t(p.x + round), y = std::uint32_t(p.y + 2), z = std::uint32_t(p.z);
                    QVERIFY(t.isSolid(c, x, y - 2 + (round & 1), z));
                    Octree::Cursor fresh;
                    QCOMPARE(t.brickBits(c, x, y, z), t.brickBits(fresh, x, y, z));
                    const Octree::Probe a = t.probe(c, x, y, z), b = t.probe(fresh, x, y, z);
                    QCOMPARE(a.solid, b.solid);
                    QCOMPARE(a.level, b.level);
                }
        }
    }

    void cursorCachesAcrossCursors_data() { addLevelRows({1, 2, 3, 10, kMaxLevels}); }
    void cursorCachesAcrossCursors()
    {
        // Two cursors take turns editing and reading near both ends of the
        // index range; each one's cached nodes and bricks must follow the
        // other's edits (structural or not) and its own. Every answer is
        // checked against a model, every probe against a fresh cursor's.
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size(), w = std::min<std::int64_t>(n, 24);
        std::mt19937_64 rng(std::uint64_t(levels) * 31 + 5);
        const auto coord = [&](bool high) {
            const std::int64_t v = std::int64_t(rng() % std::uint64_t(w));
            return high ? n - 1 - v : v;
        };
        Model m;
        Octree::Cursor cursors[2];
        int who = 0;
        for (int op = 0; op < 40000; ++op) {
            if (rng() % 64 == 0)
                who ^= 1;
            Octree::Cursor& c = cursors[who];
            const bool high = (op / 1000) % 2 == 1;
            const std::int64_t x = coord(high), y = coord(high), z = coord(high);
            if (rng() % 4 == 0) {
                const bool solid = rng() % 3 != 0;
                t.setSolid(c, x, y, z, solid);
                if (solid)
                    m.insert({x, y, z});
                else
                    m.erase({x, y, z});
            } else {
                QCOMPARE(t.isSolid(c, x, y, z), m.count({x, y, z}) == 1);
                Octree::Cursor fresh;
                const auto ux = std::uint32_t(x), uy = std::uint32_t(y), uz = std::uint32_t(z);
                const Octree::Probe p = t.probe(c, ux, uy, uz), q = t.probe(fresh, ux, uy, uz);
                QCOMPARE(p.solid, q.solid);
                QCOMPARE(p.level, q.level);
                QCOMPARE(t.brickBits(c, ux, uy, uz), t.brickBits(fresh, ux, uy, uz));
            }
            if (op % 5000 == 4999) {
                for (Octree::Cursor& k : cursors) {
                    // Outside the grid, also where 32-bit truncation would land inside it.
                    const std::int64_t in = coord(false);
                    QVERIFY(!t.isSolid(k, -1, in, in));
                    QVERIFY(!t.isSolid(k, n, in, in));
                    QVERIFY(!t.isSolid(k, in, in, in + (std::int64_t{1} << 32)));
                    const Model before = m;
                    QVERIFY_THROWS_EXCEPTION(Error, t.setSolid(k, in + (std::int64_t{1} << 32), in, in, true));
                    QVERIFY_THROWS_EXCEPTION(Error, t.setSolid(k, in, n, in, true));
                    QVERIFY_THROWS_EXCEPTION(Error, t.setSolid(k, in, in, -1, false));
                    QVERIFY(toModel(t) == before);
                }
            }
        }
        for (Octree::Cursor& c : cursors)
            for (const auto& [x, y, z] : m)
                QVERIFY(t.isSolid(c, x, y, z));
        QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
        QVERIFY(t.validate());
        QVERIFY(t == fromModel(levels, m));
    }

    void recordCacheFollowsEdits_data() { addLevelRows({4, 5, 8, 10, kMaxLevels}); }
    void recordCacheFollowsEdits()
    {
        // A cursor's record cache (the level-3 nodes it passed) must follow
        // its own edits that create, shift, move, collapse and prune level-3
        // nodes in their level-4 parent's block, and be dropped after edits
        // made elsewhere (another cursor, the tree's own setSolid, fillBox).
        // Voxels are drawn from 4 places per 8^3 node of a 32^3 region (off
        // the 16-aligned grid, at the far corner of the deepest tree), so
        // level-3 nodes keep appearing and vanishing next to cached siblings.
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size(), span = std::min<std::int64_t>(n, 32);
        const std::int64_t base = std::max<std::int64_t>(0, n - span - 8 * (levels % 3));
        const std::int64_t nodes = span / 8;
        std::mt19937_64 rng(std::uint64_t(levels) * 104729 + 11);
        const auto pick = [&](std::uint64_t range) { return std::int64_t(rng() % range); };
        constexpr std::array<std::array<int, 3>, 4> kPlaces{{{0, 0, 0}, {7, 7, 7}, {3, 4, 5}, {6, 1, 2}}};
        const auto place = [&]() {
            const auto& o = kPlaces[std::size_t(pick(4))];
            return Key{base + 8 * pick(std::uint64_t(nodes)) + o[0], base + 8 * pick(std::uint64_t(nodes)) + o[1],
                       base + 8 * pick(std::uint64_t(nodes)) + o[2]};
        };
        const auto anywhere = [&]() {
            return Key{base + pick(std::uint64_t(span)), base + pick(std::uint64_t(span)),
                       base + pick(std::uint64_t(span))};
        };
        Model m;
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) { editBoth(t, m, c, k, solid); };
        for (int op = 0; op < 30000; ++op) {
            const int r = int(rng() % 1000);
            if (r < 10) {
                // A whole 8^3 node through the cursor: collapses (or prunes) it.
                const bool solid = r < 5;
                const Key k = place();
                const std::int64_t x0 = std::get<0>(k) & ~7, y0 = std::get<1>(k) & ~7, z0 = std::get<2>(k) & ~7;
                for (std::int64_t z = z0; z < z0 + 8; ++z)
                    for (std::int64_t y = y0; y < y0 + 8; ++y)
                        for (std::int64_t x = x0; x < x0 + 8; ++x)
                            edit(&a, {x, y, z}, solid);
            } else if (r < 20) {
                edit(&b, place(), rng() % 2 == 0);
            } else if (r < 23) {
                edit(nullptr, place(), rng() % 2 == 0);
            } else if (r < 24) {
                const auto [x, y, z] = anywhere();
                const Box box{{x, y, z}, {std::min(x + 3, n - 1), std::min(y + 2, n - 1), std::min(z + 5, n - 1)}};
                const bool solid = rng() % 2 == 0;
                t.fillBox(box, solid);
                for (std::int64_t zz = box.min.z; zz <= box.max.z; ++zz)
                    for (std::int64_t yy = box.min.y; yy <= box.max.y; ++yy)
                        for (std::int64_t xx = box.min.x; xx <= box.max.x; ++xx)
                            solid ? void(m.insert({xx, yy, zz})) : void(m.erase({xx, yy, zz}));
            } else if (r < 600) {
                edit(&a, place(), rng() % 2 == 0);
            } else {
                Octree::Cursor& c = r < 950 ? a : b;
                const Key k = r % 2 == 0 ? place() : anywhere();
                const auto [x, y, z] = k;
                QCOMPARE(t.isSolid(c, x, y, z), m.count(k) == 1);
                if (r % 16 == 0) {
                    const auto [p, q] = probeWithFresh(t, c, k);
                    QCOMPARE(p.solid, q.solid);
                    QCOMPARE(p.level, q.level);
                }
            }
        }
        compareAfterEdits(t, levels, m, {&a, &b});
    }

    void bricksUnderKnownRecords_data() { addLevelRows({4, 5, 8, 10, kMaxLevels}); }
    void bricksUnderKnownRecords()
    {
        // The cursor's lean edit path: bricks created (in any child order,
        // so in-place shifts before stored siblings and moves to a larger
        // block) and bricks its brick cache lost, edited in place, under
        // level-3 nodes its record cache knows. Interleaved with what it
        // must leave to the general path (bricks that fill and collapse,
        // or empty and prune, whole 8^3 nodes, full bricks to expand) and
        // with edits through a second cursor and through the tree. The
        // region holds more bricks than the brick cache (24^3 > 4096) and
        // more level-3 nodes than the record cache, placed off the 8-grid
        // at the far corner. Every answer of both cursors is checked against
        // a model, often right after the edit that moved its brick.
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size(), span = std::min<std::int64_t>(n, 96);
        const std::int64_t base = std::max<std::int64_t>(0, n - span - 4 * (levels % 2));
        const std::int64_t nodes = span / 8, hot = std::max<std::int64_t>(1, nodes / 3);
        std::mt19937_64 rng(std::uint64_t(levels) * 7727 + 3);
        const auto pick = [&](std::int64_t range) { return std::int64_t(rng() % std::uint64_t(range)); };
        // A voxel of a random brick of one of the level-3 nodes of a small
        // "hot" set (kept in the record cache), or of any node.
        const auto voxel = [&](bool hotNode) {
            const std::int64_t r = hotNode ? hot : nodes;
            return Key{base + 8 * pick(r) + pick(8), base + 8 * pick(r) + pick(8), base + 8 * pick(r) + pick(8)};
        };
        Model m;
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) { editBoth(t, m, c, k, solid); };
        const auto check = [&](Octree::Cursor& c, const Key& k) { QCOMPARE(isSolidAt(t, c, k), m.count(k) == 1); };
        const auto brick = [&](Octree::Cursor* c, const Key& k, bool solid) {
            const std::int64_t x0 = std::get<0>(k) & ~3, y0 = std::get<1>(k) & ~3, z0 = std::get<2>(k) & ~3;
            for (std::int64_t z = z0; z < z0 + 4; ++z)
                for (std::int64_t y = y0; y < y0 + 4; ++y)
                    for (std::int64_t x = x0; x < x0 + 4; ++x)
                        edit(c, {x, y, z}, solid);
        };
        for (int op = 0; op < 60000; ++op) {
            const int r = int(rng() % 1000);
            const Key k = voxel(r % 4 != 0);
            if (r < 500) {
                edit(&a, k, true);
                check(a, k);
                // A sibling brick of the same level-3 node (it may have moved).
                check(a, {std::get<0>(k) ^ 4, std::get<1>(k), std::get<2>(k)});
            } else if (r < 650) {
                edit(&a, k, false);
                check(a, {std::get<0>(k), std::get<1>(k) ^ 4, std::get<2>(k)});
            } else if (r < 660) {
                brick(&a, k, r % 2 == 0); // fills (collapses) or empties (prunes) a brick
            } else if (r < 663) {
                // A whole 8^3 node, then one voxel cleared: a full node and a
                // full brick to expand.
                const std::int64_t x0 = std::get<0>(k) & ~7, y0 = std::get<1>(k) & ~7, z0 = std::get<2>(k) & ~7;
                for (std::int64_t d = 0; d < 8; ++d)
                    brick(&a, {x0 + 4 * (d & 1), y0 + 4 * ((d >> 1) & 1), z0 + 4 * (d >> 2)}, true);
                edit(&a, k, false);
                check(a, k);
            } else if (r < 700) {
                edit(&b, k, rng() % 3 != 0);
            } else if (r < 710) {
                edit(nullptr, k, rng() % 3 != 0);
            } else {
                Octree::Cursor& c = r < 950 ? a : b;
                check(c, k);
            }
            if (op % 20000 == 19999) {
                QVERIFY(t.validate());
                QVERIFY(toModel(t) == m);
            }
        }
        compareAfterEdits(t, levels, m, {&a, &b});
    }

    void chainsUnderKnownNodes_data() { addLevelRows({4, 5, 8, 9, 10, kMaxLevels}); }
    void chainsUnderKnownNodes()
    {
        // Point edits that create a voxel's missing level-3 node (and more:
        // level-4 and level-5 nodes too) in one chain, under level-4 nodes
        // the cursor's node4 cache knows, and removals that prune them again
        // up through levels 3, 4 and 5: the chains' new nodes, the node table
        // (at level 3 for 5 to 8 levels, at 4 for 9, at 5 for 10), and the
        // record and node4 caches re-pointed when level-3 and level-4 records
        // move. Two voxels per 8^3 node at most, so nodes keep appearing and
        // vanishing next to cached siblings; interleaved with edits through a
        // second cursor and through the tree, whole 8^3 and 16^3 nodes filled
        // (collapse) and emptied (prune). A region of 10^3 level-4 nodes (more
        // than the node4 cache holds) off the 16-grid at the far corner, and
        // a few hot level-4 nodes the cache keeps.
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size(), span = std::min<std::int64_t>(n, 160);
        const std::int64_t base = std::max<std::int64_t>(0, n - span - 8 * (levels % 2));
        const std::int64_t nodes4 = std::max<std::int64_t>(1, span / 16), hot = std::max<std::int64_t>(1, nodes4 / 4);
        std::mt19937_64 rng(std::uint64_t(levels) * 6007 + 5);
        const auto pick = [&](std::int64_t range) { return std::int64_t(rng() % std::uint64_t(range)); };
        constexpr std::array<std::array<int, 3>, 2> kPlaces{{{1, 2, 3}, {6, 5, 4}}};
        // A voxel of a random 8^3 node (one of two places in it) of a hot
        // or any level-4 node, clipped to the grid of the smallest trees.
        const auto place = [&](bool hotNode) {
            const std::int64_t r = hotNode ? hot : nodes4;
            const auto& o = kPlaces[std::size_t(pick(2))];
            const auto axis = [&](int a) {
                return std::min(n - 1, base + 16 * pick(r) + 8 * pick(2) + o[std::size_t(a)]);
            };
            return Key{axis(0), axis(1), axis(2)};
        };
        Model m;
        // Enough other voxels (one per brick, on a lattice outside the
        // region) for the pools to pay for a node table (a tree of 5 levels
        // gets one anyway), which the edits then keep current (validate).
        std::vector<Index3> lattice;
        for (std::int64_t z = 0; z < std::min<std::int64_t>(n, 200); z += 4)
            for (std::int64_t y = 0; y < std::min<std::int64_t>(n, 200); y += 4)
                for (std::int64_t x = 0; x < std::min<std::int64_t>(n, 200); x += 4)
                    if (x < base || y < base || z < base) {
                        lattice.push_back({x, y, z});
                        m.insert({x, y, z});
                    }
        t.setSolid(lattice);
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) { editBoth(t, m, c, k, solid); };
        const auto check = [&](Octree::Cursor& c, const Key& k) { QCOMPARE(isSolidAt(t, c, k), m.count(k) == 1); };
        const auto cube = [&](const Key& k, int level, bool solid) {
            const std::int64_t s = std::min(n, nodeSize(level));
            const std::int64_t x0 = std::get<0>(k) & ~(s - 1), y0 = std::get<1>(k) & ~(s - 1),
                               z0 = std::get<2>(k) & ~(s - 1);
            for (std::int64_t z = z0; z < z0 + s; ++z)
                for (std::int64_t y = y0; y < y0 + s; ++y)
                    for (std::int64_t x = x0; x < x0 + s; ++x)
                        edit(&a, {x, y, z}, solid);
        };
        for (int op = 0; op < 40000; ++op) {
            const int r = int(rng() % 1000);
            const Key k = place(r % 3 != 0);
            if (r < 450) {
                edit(&a, k, true);
                check(a, k);
                // The same place in a sibling 8^3 node and in a sibling
                // 16^3 node (their records may have moved).
                check(a, {std::min(n - 1, std::get<0>(k) ^ 8), std::get<1>(k), std::get<2>(k)});
                check(a, {std::get<0>(k), std::get<1>(k), std::min(n - 1, std::get<2>(k) ^ 16)});
            } else if (r < 700) {
                edit(&a, k, false);
                check(a, {std::get<0>(k), std::min(n - 1, std::get<1>(k) ^ 8), std::get<2>(k)});
            } else if (r < 705) {
                cube(k, 3, r % 2 == 0);
            } else if (r < 706) {
                cube(k, 4, r % 2 == 0);
                edit(&a, k, r % 2 != 0); // expands the full node, or starts a chain in the empty one
                check(a, k);
            } else if (r < 760) {
                edit(&b, k, rng() % 2 == 0);
            } else if (r < 770) {
                edit(nullptr, k, rng() % 2 == 0);
            } else {
                Octree::Cursor& c = r < 950 ? a : b;
                check(c, k);
                if (r % 8 == 0) {
                    const auto [p, q] = probeWithFresh(t, c, k);
                    QCOMPARE(p.solid, q.solid);
                    QCOMPARE(p.level, q.level);
                }
            }
            if (op % 10000 == 9999) {
                QVERIFY(t.validate());
                QVERIFY(toModel(t) == m);
            }
        }
        compareAfterEdits(t, levels, m, {&a, &b});
        if (QTest::currentTestFailed())
            return;
        // Everything removed through the cursor: the chains prune to the root.
        const Model all = m;
        for (const Key& k : all)
            edit(&a, k, false);
        QVERIFY(t.empty());
        QCOMPARE(t.bytes(), Octree(levels).bytes());
        QCOMPARE(t.nodesPerLevel(), Octree(levels).nodesPerLevel());
        QVERIFY(t.validate());
    }

    void levelThreeNodesUnderKnownNodes4_data() { addLevelRows({4, 5, 6, 8, 9, 10, kMaxLevels}); }
    void levelThreeNodesUnderKnownNodes4()
    {
        // The lean path that creates a voxel's absent level-3 node and its
        // brick under a level-4 node the cursor's node4 cache knows
        // (setSolidUnderNode4): the new record goes into the level-4 node's
        // block before, between or after its stored siblings (in place or
        // moved: the record cache re-pointed; the node table at level 3 for
        // 5 to 8 levels), the cursor's uniform entries of the new node's
        // empty bricks (an empty level-3 or larger node read just before)
        // are forgotten, stored level-3 children the record cache missed
        // (the cursor's caches start over after another cursor's edit) are
        // edited through setSolidUnderRecord, and full ones stay with the
        // general path. Children are created in
        // a random order of the 8, then each node's other bricks are edited
        // through the record cache (which must name the moved records), with
        // edits through a second cursor and through the tree in between
        // (new generations), whole 8^3 nodes filled (a full child the lean
        // path must leave alone) and emptied (pruned). A region of up to
        // 6^3 level-4 nodes at the far corner, off the 16-grid for odd levels
        // (clipped to the smaller grids).
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size(), span = std::min<std::int64_t>(n, 96);
        const std::int64_t base = std::max<std::int64_t>(0, n - span - 8 * (levels % 2));
        const std::int64_t nodes4 = std::max<std::int64_t>(1, span / 16);
        std::mt19937_64 rng(std::uint64_t(levels) * 7919 + 3);
        const auto pick = [&](std::int64_t range) { return std::int64_t(rng() % std::uint64_t(range)); };
        Model m;
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) { editBoth(t, m, c, k, solid); };
        const auto check = [&](Octree::Cursor& c, const Key& k) { QCOMPARE(isSolidAt(t, c, k), m.count(k) == 1); };
        // A voxel of brick `brick` (0..7) of level-3 child `child` of
        // level-4 node `node`, clipped to the grid.
        const auto voxel = [&](std::int64_t node, unsigned child, unsigned brick) {
            const std::int64_t o[3] = {node % nodes4, (node / nodes4) % nodes4, node / (nodes4 * nodes4)};
            const auto axis = [&](int a) {
                return std::min(n - 1, base + 16 * o[a] + 8 * ((child >> a) & 1u) + 4 * ((brick >> a) & 1u) + pick(4));
            };
            return Key{axis(0), axis(1), axis(2)};
        };
        // Arm the cursors' caches (more than Cursor::kArmAfter descents).
        for (int i = 0; i < 200; ++i) {
            check(a, {pick(n), pick(n), pick(n)});
            check(b, {pick(n), pick(n), pick(n)});
        }
        const std::int64_t nodeCount = nodes4 * nodes4 * nodes4;
        for (int op = 0; op < 4000; ++op) {
            const int r = int(rng() % 100);
            const std::int64_t node = pick(nodeCount);
            if (r < 45) {
                // The node's level-3 children in a random order: the first
                // edit passes the level-4 node (general path), the later
                // ones find it in the node4 cache. Before each, a read of
                // another brick of the child to be created.
                std::array<unsigned, 8> order{0, 1, 2, 3, 4, 5, 6, 7};
                std::shuffle(order.begin(), order.end(), rng);
                for (const unsigned child : order) {
                    if (rng() % 3 == 0)
                        continue;
                    const unsigned brick = unsigned(pick(8));
                    const Key empty = voxel(node, child, brick ^ 1u);
                    check(a, empty);
                    const Key k = voxel(node, child, brick);
                    edit(&a, k, true);
                    check(a, empty);
                    check(a, k); // not the stale empty node read before
                    const auto [p, q] = probeWithFresh(t, a, empty);
                    QCOMPARE(p.solid, q.solid);
                    QCOMPARE(p.level, q.level);
                }
                // Other bricks of the children, through the record cache.
                for (unsigned child = 0; child < 8; ++child) {
                    const Key k = voxel(node, child, unsigned(pick(8)));
                    edit(&a, k, true);
                    check(a, k);
                }
            } else if (r < 55) {
                // A full level-3 child, then an edit beside it and in it.
                const unsigned child = unsigned(pick(8));
                const Key k = voxel(node, child, 0);
                const std::int64_t x0 = std::get<0>(k) & ~7, y0 = std::get<1>(k) & ~7, z0 = std::get<2>(k) & ~7;
                for (std::int64_t z = z0; z < std::min(n, z0 + 8); ++z)
                    for (std::int64_t y = y0; y < std::min(n, y0 + 8); ++y)
                        for (std::int64_t x = x0; x < std::min(n, x0 + 8); ++x)
                            edit(&a, {x, y, z}, true);
                edit(&a, voxel(node, child ^ 1u, unsigned(pick(8))), true);
                edit(&a, voxel(node, child, unsigned(pick(8))), true); // already solid
                check(a, k);
            } else if (r < 75) {
                // Removals: records vanish from the node's block.
                for (int i = 0; i < 12; ++i) {
                    const Key k = voxel(node, unsigned(pick(8)), unsigned(pick(8)));
                    edit(&a, k, false);
                    check(a, k);
                }
            } else if (r < 85) {
                edit(&b, voxel(node, unsigned(pick(8)), unsigned(pick(8))), rng() % 2 == 0);
            } else if (r < 88) {
                edit(nullptr, voxel(node, unsigned(pick(8)), unsigned(pick(8))), rng() % 2 == 0);
            } else {
                check(r < 95 ? a : b, voxel(node, unsigned(pick(8)), unsigned(pick(8))));
            }
            if (op % 500 == 499) {
                QVERIFY(t.validate());
                QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
                QVERIFY(toModel(t) == m);
            }
        }
        compareAfterEdits(t, levels, m, {&a, &b});
    }

    void bricksFillAndEmptyUnderKnownRecords_data() { addLevelRows({4, 5, 8, 9, 10, kMaxLevels}); }
    void bricksFillAndEmptyUnderKnownRecords()
    {
        // The cursor's lean path for a stored brick that fills or empties
        // while its level-3 node stays partial: the brick leaves the node's
        // block (siblings shifted down in place, or moved when the block
        // shrinks: nodes get 5 to 8 bricks, so blocks of 8 words that later
        // hold 2), its bit joins the full mask or vanishes, and the cursor
        // re-points its entries of the siblings that moved and stands on
        // the uniform brick. Bricks are filled and emptied voxel by voxel in
        // a random order (the last voxel, which fills or empties the brick,
        // is anywhere in it), interleaved with the cases left to the
        // general path (the node's last brick filling or emptying, so it
        // collapses or prunes), with edits through a second cursor and
        // through the tree, and with reads of both cursors between the
        // edits. A region of 4^3 level-3 nodes at the far corner, off the
        // 8-grid for odd levels (clipped to the smaller grids).
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size(), span = std::min<std::int64_t>(n, 32);
        const std::int64_t base = std::max<std::int64_t>(0, n - span - 4 * (levels % 2));
        const std::int64_t nodes = std::max<std::int64_t>(1, span / 8);
        std::mt19937_64 rng(std::uint64_t(levels) * 9377 + 11);
        const auto pick = [&](std::int64_t range) { return std::int64_t(rng() % std::uint64_t(range)); };
        Model m;
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) { editBoth(t, m, c, k, solid); };
        const auto check = [&](Octree::Cursor& c, const Key& k) { QCOMPARE(isSolidAt(t, c, k), m.count(k) == 1); };
        // The 64 voxels of a brick, in a random order.
        const auto brickVoxels = [&](const Key& k) {
            std::vector<Key> v;
            const std::int64_t x0 = std::get<0>(k) & ~3, y0 = std::get<1>(k) & ~3, z0 = std::get<2>(k) & ~3;
            for (std::int64_t z = z0; z < std::min(n, z0 + 4); ++z)
                for (std::int64_t y = y0; y < std::min(n, y0 + 4); ++y)
                    for (std::int64_t x = x0; x < std::min(n, x0 + 4); ++x)
                        v.push_back({x, y, z});
            std::shuffle(v.begin(), v.end(), rng);
            return v;
        };
        const auto brickOf = [&](std::int64_t node, unsigned child) {
            const std::int64_t nx = node % nodes, ny = (node / nodes) % nodes, nz = node / (nodes * nodes);
            return Key{std::min(n - 1, base + 8 * nx + 4 * (child & 1) + pick(4)),
                       std::min(n - 1, base + 8 * ny + 4 * ((child >> 1) & 1) + pick(4)),
                       std::min(n - 1, base + 8 * nz + 4 * (child >> 2) + pick(4))};
        };
        const std::int64_t nodeCount = nodes * nodes * nodes;
        for (int op = 0; op < 3000; ++op) {
            const int r = int(rng() % 100);
            const std::int64_t node = pick(nodeCount);
            const Key k = brickOf(node, unsigned(pick(8)));
            if (r < 40) {
                // Partial bricks in most children of the node (so its block
                // grows to 8 words), then one brick filled or emptied.
                for (unsigned child = 0; child < 8; ++child)
                    if (rng() % 4 != 0)
                        edit(&a, brickOf(node, child), true);
                const bool fill = rng() % 2 == 0;
                for (const Key& v : brickVoxels(k)) {
                    edit(&a, v, fill);
                    if (rng() % 16 == 0)
                        check(b, v); // a second cursor between the first one's edits
                }
                check(a, k);
                for (unsigned child = 0; child < 8; ++child)
                    check(a, brickOf(node, child)); // siblings that moved
                const auto [p, q] = probeWithFresh(t, a, k);
                QCOMPARE(p.solid, q.solid);
                QCOMPARE(p.level, q.level);
            } else if (r < 70) {
                // Empty the bricks of the node one by one, the last one
                // through the general path (the node prunes).
                for (unsigned child = 0; child < 8; ++child) {
                    const Key c = brickOf(node, child);
                    for (const Key& v : brickVoxels(c))
                        if (m.count(v))
                            edit(&a, v, false);
                    check(a, brickOf(node, (child + 1) % 8));
                    check(b, brickOf(node, (child + 3) % 8));
                }
            } else if (r < 75) {
                // Fill every brick of the node: the last one collapses it.
                for (unsigned child = 0; child < 8; ++child)
                    for (const Key& v : brickVoxels(brickOf(node, child)))
                        edit(&a, v, true);
                check(a, k);
                edit(&a, k, false); // expands the full node again
                check(a, k);
            } else if (r < 85) {
                edit(&b, k, rng() % 2 == 0);
                check(a, k);
            } else if (r < 88) {
                edit(nullptr, k, rng() % 2 == 0);
            } else {
                check(r < 95 ? a : b, k);
            }
            if (op % 1000 == 999) {
                QVERIFY(t.validate());
                QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
                QVERIFY(toModel(t) == m);
            }
        }
        compareAfterEdits(t, levels, m, {&a, &b});
    }

    void cursorKeepsBricksAcrossPoolGrowth_data() { addLevelRows({8, 9, 10, kMaxLevels}); }
    void cursorKeepsBricksAcrossPoolGrowth()
    {
        // The brick cache holds the addresses of bricks, which move when a
        // point edit makes the brick pool grow: the editing cursor's entries
        // are rebased, every other cursor starts over. Cursor a creates
        // bricks until the pool has grown many times, and in between
        // edits (cache hits, written through the addresses) and reads
        // the bricks it cached first; cursor b reads and edits them too.
        // Checked against the model, also through fresh cursors, which
        // read the storage itself.
        QFETCH(int, levels);
        Octree t(levels);
        const std::int64_t n = t.size();
        std::mt19937_64 rng(std::uint64_t(levels) * 4099 + 1);
        Model m;
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) { editBoth(t, m, c, k, solid); };
        const auto fresh = [&](const Key& k) {
            const auto [x, y, z] = k;
            return t.isSolid(x, y, z);
        };
        // A cluster of 8^3 bricks the cursors keep using.
        const std::int64_t side = std::min<std::int64_t>(n, 32);
        std::vector<Key> hot;
        for (std::int64_t z = 0; z < side; z += 4)
            for (std::int64_t y = 0; y < side; y += 4)
                for (std::int64_t x = 0; x < side; x += 4)
                    hot.push_back({x + 1, y + 2, z + 3});
        for (const Key& k : hot)
            edit(&a, k, true);
        for (const Key& k : hot)
            QVERIFY(isSolidAt(t, b, k));
        // Then many bricks elsewhere, one voxel each (the pool grows from a
        // few hundred words to 40,000), with the hot bricks edited between.
        std::size_t grown = 0;
        std::size_t reserved = t.reservedBytes();
        for (std::int64_t i = 0; i < 40000; ++i) {
            const std::int64_t x = 4 * (i % 64), y = 4 * ((i / 64) % 64), z = side + 4 * (i / 4096);
            if (z >= n)
                break;
            edit(&a, {std::min(n - 1, x), std::min(n - 1, y), z}, true);
            if (t.reservedBytes() != reserved) {
                reserved = t.reservedBytes();
                ++grown;
            }
            if (i % 97 == 0) {
                const Key& h = hot[std::size_t(rng() % hot.size())];
                const Key k{std::get<0>(h) + std::int64_t(rng() % 2), std::get<1>(h), std::get<2>(h)};
                const bool solid = rng() % 3 != 0;
                edit(rng() % 4 == 0 ? &b : &a, k, solid);
                QCOMPARE(fresh(k), solid);
                QCOMPARE(isSolidAt(t, a, k), solid);
                QCOMPARE(isSolidAt(t, b, k), solid);
            }
        }
        QVERIFY(grown >= 5);
        for (const Key& k : hot) {
            QCOMPARE(fresh(k), m.count(k) == 1);
            QCOMPARE(isSolidAt(t, a, k), m.count(k) == 1);
            QCOMPARE(isSolidAt(t, b, k), m.count(k) == 1);
        }
        compareAfterEdits(t, levels, m, {&a, &b});
    }

    void editsOfBricksThatMove_data() { addLevelRows({2, 3, 4, 8, 9, 10, kMaxLevels}); }
    void editsOfBricksThatMove()
    {
        // setSolid's inline path edits bricks through the addresses of the
        // cursor's brick cache (the bit from the packed voxel: one multiply).
        // A brick's word moves when a brick is inserted before it in its
        // level-3 node's block, or the block moves, or the pool grows: by
        // this cursor's own slow edits, or by another cursor's, after which
        // this cursor may take the new generation through a query. (A
        // cursor that also kept the last brick its inline edits found, to
        // skip the cache's slot, was tried and dropped: see the bench
        // README, octree9; these cases are the ones it had to survive.)
        // Cursor a scans rows of a region at the far corner (off the 8-grid
        // for odd levels; so its cache arms and most edits are cache hits),
        // and in between: cursor b creates a brick before a's last
        // one and a reads elsewhere, then edits that brick again; a itself
        // creates such a brick, then edits its last one; a edits another
        // tree and comes back; edits through the tree; a edits voxels
        // outside the grid whose packed keys alias its last brick's (x or y
        // beyond 21 bits, or negative: must throw, changing nothing). Each
        // edit checked through a fresh cursor, probes against a fresh
        // cursor's, then both trees against the model and a direct build.
        QFETCH(int, levels);
        Octree t(levels), other(levels);
        const std::int64_t n = t.size(), span = std::min<std::int64_t>(n, 32);
        const std::int64_t base = std::max<std::int64_t>(0, n - span - 4 * (levels % 2));
        std::mt19937_64 rng(std::uint64_t(levels) * 6151 + 7);
        const auto pick = [&](std::int64_t range) { return std::int64_t(rng() % std::uint64_t(range)); };
        Model m, otherModel;
        Octree::Cursor a, b;
        const auto edit = [&](Octree::Cursor* c, const Key& k, bool solid) {
            editBoth(t, m, c, k, solid);
            QCOMPARE(t.isSolid(std::get<0>(k), std::get<1>(k), std::get<2>(k)), solid); // a fresh cursor
        };
        // A voxel of the brick of child `child` of the level-3 node holding k.
        const auto inSibling = [&](const Key& k, unsigned child) {
            const auto at = [&](std::int64_t v, unsigned bit) {
                return std::min(n - 1, (v & ~std::int64_t{7}) + 4 * std::int64_t(bit) + pick(4));
            };
            return Key{at(std::get<0>(k), child & 1u), at(std::get<1>(k), (child >> 1) & 1u),
                       at(std::get<2>(k), child >> 2)};
        };
        const auto childOf = [](const Key& k) {
            return unsigned(((std::get<0>(k) >> 2) & 1) | (((std::get<1>(k) >> 2) & 1) << 1) |
                            (((std::get<2>(k) >> 2) & 1) << 2));
        };
        const auto sameBrick = [&](const Key& k) {
            const auto at = [&](std::int64_t v) { return std::min(n - 1, (v & ~std::int64_t{3}) + pick(4)); };
            return Key{at(std::get<0>(k)), at(std::get<1>(k)), at(std::get<2>(k))};
        };
        Key last{base, base, base};
        int resumed = 0, outside = 0;
        for (int row = 0; row < 1500; ++row) {
            // A run along x of a random row, 60% solid (bricks mostly partial).
            const std::int64_t y = base + pick(span), z = base + pick(span), x0 = base + pick(span);
            for (std::int64_t x = x0; x < std::min(n, x0 + 4 + pick(12)); ++x) {
                last = {x, y, z};
                edit(&a, last, rng() % 5 < 3);
            }
            const int r = int(rng() % 100);
            if (r < 30) {
                // b inserts a brick before a's last one (its word moves), a
                // takes the new generation through a read elsewhere.
                edit(&b, inSibling(last, childOf(last) == 0 ? 1u + unsigned(pick(7)) : unsigned(pick(childOf(last)))),
                     true);
                const Key elsewhere{base + pick(span), base + pick(span), base + pick(span)};
                QCOMPARE(isSolidAt(t, a, elsewhere), m.count(elsewhere) == 1);
                edit(&a, sameBrick(last), rng() % 2 == 0);
                ++resumed;
            } else if (r < 55) {
                // a inserts (or removes) a sibling brick itself, then edits its last brick.
                edit(&a, inSibling(last, unsigned(pick(8))), rng() % 4 != 0);
                edit(&a, sameBrick(last), rng() % 2 == 0);
                ++resumed;
            } else if (r < 65) {
                // a on another tree, then back.
                const Key k{pick(n), pick(n), pick(n)};
                other.setSolid(a, std::get<0>(k), std::get<1>(k), std::get<2>(k), true);
                otherModel.insert(k);
                edit(&a, sameBrick(last), rng() % 2 == 0);
            } else if (r < 75) {
                edit(nullptr, sameBrick(last), rng() % 2 == 0);
                edit(&a, sameBrick(last), rng() % 2 == 0);
            } else if (r < 85) {
                // Outside the grid, aliasing the last brick's key.
                const auto [x, y2, z2] = sameBrick(last);
                const std::int64_t far = std::int64_t{1} << 21;
                for (const Key& k : {Key{x + far, y2, z2}, Key{x, y2 + far, z2}, Key{x - far, y2, z2},
                                     Key{x + 2 * far, y2, z2 - far}}) {
                    try {
                        t.setSolid(a, std::get<0>(k), std::get<1>(k), std::get<2>(k), true);
                        QFAIL("setSolid outside the grid did not throw");
                    } catch (const Error& e) {
                        QCOMPARE(e.kind(), Error::Kind::OutOfRange);
                    }
                    ++outside;
                }
                QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
                QCOMPARE(isSolidAt(t, a, last), m.count(last) == 1);
            }
            const auto [p, q] = probeWithFresh(t, a, sameBrick(last));
            QCOMPARE(p.solid, q.solid);
            QCOMPARE(p.level, q.level);
            if (row % 500 == 499) {
                QVERIFY(t.validate());
                QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
                QVERIFY(toModel(t) == m);
            }
        }
        QVERIFY(resumed > 500 && outside > 400);
        compareAfterEdits(t, levels, m, {&a, &b});
        compareAfterEdits(other, levels, otherModel, {&a});
    }

    void bricksOverBudgetLoseNothing()
    {
        // Bricks created by a cursor under level-3 nodes it knows, until
        // the memory budget refuses one: the refused edit changes nothing,
        // and the tree and the cursor go on working.
        Octree t(10);
        Octree::Cursor c;
        Model m;
        const auto corner = [](std::int64_t i) { return Key{8 * (i % 64), 8 * ((i / 64) % 64), 8 * (i / 4096)}; };
        for (std::int64_t i = 0; i < 8192; ++i) {
            const auto [x, y, z] = corner(i);
            t.setSolid(c, x, y, z, true);
            m.insert({x, y, z});
        }
        t.setMemoryBudget(t.reservedBytes());
        bool refused = false;
        Key last;
        for (std::int64_t i = 0; i < 8192 && !refused; ++i) {
            const auto [x0, y0, z0] = corner(i);
            QVERIFY(t.isSolid(c, x0, y0, z0)); // the cursor now knows the node
            for (std::int64_t d = 1; d < 8 && !refused; ++d) {
                last = {x0 + 4 * (d & 1) + 1, y0 + 4 * ((d >> 1) & 1) + 2, z0 + 4 * (d >> 2) + 3};
                const auto [x, y, z] = last;
                try {
                    t.setSolid(c, x, y, z, true);
                    m.insert(last);
                } catch (const Error& e) {
                    QCOMPARE(e.kind(), Error::Kind::Budget);
                    refused = true;
                }
            }
        }
        QVERIFY(refused);
        const auto [lx, ly, lz] = last;
        QVERIFY(!t.isSolid(c, lx, ly, lz));
        QVERIFY(t.validate());
        QVERIFY(toModel(t) == m);
        for (const auto& [x, y, z] : m)
            QVERIFY(t.isSolid(c, x, y, z));
        // In-place edits need no memory; with a larger budget the refused
        // brick goes in through the same cursor.
        const auto [fx, fy, fz] = *m.begin();
        t.setSolid(c, fx + 1, fy, fz, true);
        m.insert({fx + 1, fy, fz});
        t.setMemoryBudget(Octree::defaultMemoryBudget());
        t.setSolid(c, lx, ly, lz, true);
        m.insert(last);
        QVERIFY(t.validate());
        QVERIFY(t == fromModel(10, m));
    }

    void cursorCacheFollowsManyBricks()
    {
        // More bricks than the cursor's cache holds, rows that collide in
        // it, and structural edits through another cursor in between.
        Octree t(9);
        Octree::Cursor reader, writer;
        Model m;
        std::mt19937_64 rng(3);
        for (std::int64_t z = 0; z < 512; z += 37)
            for (std::int64_t y = 0; y < 512; y += 3)
                for (std::int64_t x = 0; x < 512; x += 5) {
                    t.setSolid(writer, x, y, z, true);
                    m.insert({x, y, z});
                }
        for (int pass = 0; pass < 3; ++pass) {
            for (std::int64_t z = 0; z < 512; z += 37)
                for (std::int64_t y = 0; y < 512; y += 3) {
                    for (std::int64_t x = 0; x < 512; x += 5)
                        QCOMPARE(t.isSolid(reader, x, y, z), m.count({x, y, z}) == 1);
                    // Another cursor edits a brick the reader has cached: a
                    // bit flip in place, or a structural change.
                    const std::int64_t x = 5 * std::int64_t(rng() % 100), x2 = x + 1;
                    const bool solid = rng() % 2 == 0;
                    t.setSolid(writer, x2, y, z, solid);
                    if (solid)
                        m.insert({x2, y, z});
                    else
                        m.erase({x2, y, z});
                    if (rng() % 8 == 0) {
                        t.setSolid(writer, x, y, z, false);
                        m.erase({x, y, z});
                    }
                    QCOMPARE(t.isSolid(reader, x2, y, z), solid);
                    QCOMPARE(t.isSolid(reader, x, y, z), m.count({x, y, z}) == 1);
                }
        }
        QVERIFY(toModel(t) == m);
        QVERIFY(t.validate());
    }

    void treeAssignmentInvalidatesCursors()
    {
        // A cursor with cached bricks must notice when its tree's contents
        // are replaced by an assignment, a move or compact().
        const auto scene = [](std::int64_t offset) {
            Octree t(7);
            for (std::int64_t z = 0; z < 128; z += 9)
                for (std::int64_t y = 0; y < 128; y += 2)
                    for (std::int64_t x = offset; x < 128; x += 3)
                        t.setSolid(x, y, z, true);
            return t;
        };
        Octree a = scene(0);
        const Octree b = scene(1);
        Octree::Cursor c;
        const auto same = [&](const Octree& expected) {
            for (std::int64_t z = 0; z < 128; z += 9)
                for (std::int64_t y = 0; y < 128; y += 2)
                    for (std::int64_t x = 0; x < 128; ++x)
                        if (a.isSolid(c, x, y, z) != expected.isSolid(x, y, z))
                            return false;
            return true;
        };
        QVERIFY(same(scene(0)));
        a = b;
        QVERIFY(same(b));
        a = scene(2);
        QVERIFY(same(scene(2)));
        Octree moved = std::move(a);
        Octree::Cursor c2 = c; // a copy starts without the brick cache, with the same position
        QVERIFY(moved.isSolid(c2, 2, 0, 0));
        a = scene(1);
        QVERIFY(same(b));
        a.setSolid(c, 0, 0, 0, false);
        a.setSolid(c, 1, 0, 0, false);
        a.compact();
        QVERIFY(!a.isSolid(c, 1, 0, 0));
        QVERIFY(a.isSolid(c, 4, 0, 0));
        QVERIFY(a.validate());
    }

    void cursorForgetsUniformNodesItEdits()
    {
        // A cursor that found a uniform node and then edits inside it (in
        // another brick) must not name that node again: probes agree with a
        // fresh cursor's, at depths from 5 (the smallest whose halves hold two level-3 nodes) to the deepest.
        for (int levels : {5, 6, 10, kMaxLevels}) {
            Octree t(levels);
            const std::int64_t n = t.size();
            t.fillBox({{n / 2, n / 2, n / 2}, {n - 1, n - 1, n - 1}});
            Octree::Cursor c;
            for (std::int64_t i = 0; i < 200; ++i) { // enough descents to arm the brick cache
                QVERIFY(!t.isSolid(c, (i * 8) % (n / 2), i % 2, 0));
                QVERIFY(t.isSolid(c, n - 1, n - 1, n - 1));
            }
            const auto agree = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
                const auto [p, q] = probeWithFresh(t, c, {x, y, z});
                return p.solid == q.solid && p.level == q.level;
            };
            for (const bool solid : {false, true}) {
                const std::int64_t base = solid ? n / 2 : 0; // inside the full or the empty half
                QVERIFY(agree(base, base, base));
                t.setSolid(c, base + 8, base, base, !solid);              // the same uniform node, another level-3 node
                QVERIFY(agree(n - 1 - base, n - 1 - base, n - 1 - base)); // the cursor goes elsewhere
                QVERIFY(agree(base, base, base));
                QVERIFY(agree(base + 8, base, base));
                t.setSolid(c, base + 8, base, base, solid); // and back: the node is uniform again
                QVERIFY(agree(n - 1 - base, n - 1 - base, n - 1 - base));
                QVERIFY(agree(base, base, base));
            }
            QVERIFY(t.validate());
        }
    }

    void blocksGrowByDoublingAndShrinkLate()
    {
        // A 3-level tree: the root record and its bricks. Point edits give
        // the bricks' block 1, 2, 4, 8 words and shrink it only when more
        // than 3 words per brick would remain; bytes() counts only what is
        // stored, capacityBytes() the blocks.
        Octree t(3);
        Octree::Cursor c;
        const std::array<std::size_t, 9> grown = {8, 16, 24, 40, 40, 72, 72, 72, 72}; // root + block, per brick count
        for (unsigned b = 0; b < 8; ++b) {
            // Brick b's corner voxel, bricks in reverse child order so that
            // every insert lands before the stored ones (in-place shifts).
            const unsigned i = 7 - b;
            t.setSolid(c, 4 * (i & 1u), 4 * ((i >> 1) & 1u), 4 * (i >> 2), true);
            QCOMPARE(t.bytes(), std::size_t(8 * (b + 2)));
            QCOMPARE(t.capacityBytes(), grown[b + 1]);
            QVERIFY(t.validate());
        }
        // Removing from the middle: 7 to 3 bricks stay in the 8-word block,
        // 2 move to a block of 2, which keeps 1 and goes with the last.
        const std::array<std::size_t, 8> shrunk = {8, 24, 24, 72, 72, 72, 72, 72};
        std::vector<unsigned> order = {3, 5, 0, 6, 1, 7, 2, 4};
        for (std::size_t k = 0; k < order.size(); ++k) {
            const unsigned i = order[k];
            t.setSolid(c, 4 * (i & 1u), 4 * ((i >> 1) & 1u), 4 * (i >> 2), false);
            const std::size_t left = order.size() - 1 - k;
            QCOMPARE(t.bytes(), std::size_t(8 * (left + 1)));
            QCOMPARE(t.capacityBytes(), shrunk[left]);
            QVERIFY(t.validate());
            for (std::size_t j = k + 1; j < order.size(); ++j) {
                const unsigned o = order[j];
                QVERIFY(t.isSolid(c, 4 * (o & 1u), 4 * ((o >> 1) & 1u), 4 * (o >> 2)));
            }
        }
        QVERIFY(t.empty());
        // Bulk builds and compact() make blocks exact.
        Octree u(3);
        for (unsigned i : {0u, 1u, 2u})
            u.setSolid(4 * (i & 1u), 4 * ((i >> 1) & 1u), 4 * (i >> 2), true);
        QCOMPARE(u.bytes(), std::size_t(32));
        QCOMPARE(u.capacityBytes(), std::size_t(40));
        u.compact();
        QCOMPARE(u.capacityBytes(), u.bytes());
        QVERIFY(u.validate());
        Octree v(3);
        v.fillBox({{0, 0, 0}, {4, 4, 4}});
        QCOMPARE(v.capacityBytes(), v.bytes());
    }

    void churnMatchesAModelAndADirectBuild_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("span");
        QTest::addColumn<int>("keepEvery");
        QTest::newRow("levels 3, dense") << 3 << 8 << 3;
        QTest::newRow("levels 6, clustered") << 6 << 24 << 10;
        QTest::newRow("levels 10, sparse") << 10 << 1024 << 10;
        QTest::newRow("levels 10, clustered, keep half") << 10 << 40 << 2;
        QTest::newRow("levels 21 (max), far corner") << 21 << 64 << 7;
    }
    void churnMatchesAModelAndADirectBuild()
    {
        // Insert, delete all but every keepEvery-th voxel of the insert
        // order, reinsert them, delete and reinsert again in reverse: the
        // result matches a std::set model and a tree built directly, and
        // the blocks' slack stays within its bound.
        QFETCH(int, levels);
        QFETCH(int, span);
        QFETCH(int, keepEvery);
        std::mt19937_64 rng(std::uint64_t(levels) * 7919 + std::uint64_t(span));
        const std::int64_t base = (std::int64_t{1} << levels) - span;
        std::uniform_int_distribution<std::int64_t> coord(0, span - 1);
        std::vector<Key> order;
        Model m;
        for (int i = 0; i < 30000; ++i) {
            const Key k{base + coord(rng), base + coord(rng), base + coord(rng)};
            if (m.insert(k).second)
                order.push_back(k);
        }
        Octree t(levels);
        Octree::Cursor c;
        const auto set = [&](const Key& k, bool solid) {
            const auto [x, y, z] = k;
            t.setSolid(c, x, y, z, solid);
        };
        for (const Key& k : order)
            set(k, true);
        const Octree fresh = t;
        for (int round = 0; round < 2; ++round) {
            for (std::size_t i = 0; i < order.size(); ++i)
                if (i % std::size_t(keepEvery) != 0) {
                    set(order[i], false);
                    m.erase(order[i]);
                }
            QVERIFY(t.validate());
            QVERIFY(toModel(t) == m);
            const Octree thinned = fromModel(levels, m);
            QVERIFY(t == thinned);
            QCOMPARE(t.bytes(), thinned.bytes());
            QCOMPARE(t.nodesPerLevel(), thinned.nodesPerLevel());
            QVERIFY(t.capacityBytes() >= t.bytes() && t.capacityBytes() <= 3 * t.bytes());
            if (round == 0) {
                for (std::size_t i = 0; i < order.size(); ++i)
                    if (i % std::size_t(keepEvery) != 0) {
                        set(order[i], true);
                        m.insert(order[i]);
                    }
            } else {
                for (std::size_t i = order.size(); i-- > 0;)
                    if (i % std::size_t(keepEvery) != 0) {
                        set(order[i], true);
                        m.insert(order[i]);
                    }
            }
            QVERIFY(t.validate());
            QVERIFY(t == fresh);
            QCOMPARE(t.bytes(), fresh.bytes());
            QCOMPARE(t.nodesPerLevel(), fresh.nodesPerLevel());
            QCOMPARE(t.solidVoxelCount(), std::uint64_t(m.size()));
            for (const auto& [x, y, z] : m)
                QVERIFY(t.isSolid(c, x, y, z));
        }
        if (levels <= 10)
            QCOMPARE(t.nodesPerLevel(), referenceCounts(levels, m));
    }

    void freedBlocksAreReusedAfterChurn()
    {
        // Deleting every voxel returns every block to the pools' free lists;
        // reinserting the same voxels in the same order makes the same
        // allocations, so the pools do not grow and the slack is the same.
        Octree t(10);
        Octree::Cursor c;
        std::mt19937_64 rng(5);
        std::uniform_int_distribution<std::int64_t> coord(300, 400);
        std::vector<Index3> order;
        for (int i = 0; i < 40000; ++i)
            order.push_back({coord(rng), coord(rng), coord(rng)});
        for (const Index3& v : order)
            t.setSolid(c, v.x, v.y, v.z, true);
        const std::size_t capacity = t.capacityBytes(), reserved = t.reservedBytes();
        const Octree built = t;
        QVERIFY(capacity > t.bytes()); // some slack: a point build is not exact
        for (int round = 0; round < 3; ++round) {
            for (std::size_t i = order.size(); i-- > 0;)
                t.setSolid(c, order[i].x, order[i].y, order[i].z, false);
            QVERIFY(t.empty());
            QCOMPARE(t.bytes(), std::size_t(8));
            QCOMPARE(t.capacityBytes(), std::size_t(8));
            for (const Index3& v : order)
                t.setSolid(c, v.x, v.y, v.z, true);
            QCOMPARE(t.capacityBytes(), capacity);
            QCOMPARE(t.reservedBytes(), reserved);
            QVERIFY(t == built);
            QVERIFY(t.validate());
        }
    }

    void compactReleasesFreedBlocks()
    {
        Octree t(10);
        Octree::Cursor c;
        std::mt19937_64 rng(11);
        std::uniform_int_distribution<std::int64_t> coord(0, 1023);
        Model m;
        for (int i = 0; i < 50000; ++i)
            m.insert({coord(rng), coord(rng), coord(rng)});
        for (const auto& [x, y, z] : m)
            t.setSolid(c, x, y, z, true);
        int i = 0;
        for (auto it = m.begin(); it != m.end();) {
            if (i++ % 10 != 0) {
                const auto [x, y, z] = *it;
                t.setSolid(c, x, y, z, false);
                it = m.erase(it);
            } else {
                ++it;
            }
        }
        const std::size_t reserved = t.reservedBytes();
        t.compact();
        QVERIFY(t.reservedBytes() < reserved / 2);
        QVERIFY(t.reservedBytes() >= t.bytes());
        QVERIFY(toModel(t) == m);
        QVERIFY(t.validate());
    }
};

QTEST_APPLESS_MAIN(TestOctree)
#include "TestOctree.moc"
