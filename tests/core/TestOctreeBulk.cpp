// Tests for Octree::fromSortedBricks and the batch Octree::setSolid(span)
// (voxtree/Octree.h): a tree built in bulk from Morton-sorted bricks, or
// from voxels in any order, equals (==, same storage, same counts) the tree
// setSolid builds from the same voxels, at every tree depth, with full
// blocks collapsing and duplicates, empty masks and bad input handled.
#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <QTest>

#include <algorithm>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

using namespace voxtree;

namespace {

constexpr std::uint64_t kFull = ~std::uint64_t{0};

std::uint64_t brickKey(std::uint32_t bx, std::uint32_t by, std::uint32_t bz)
{
    return mortonKey(bx, by, bz);
}

std::vector<Octree::Brick> sorted(const std::map<std::uint64_t, std::uint64_t>& m)
{
    std::vector<Octree::Brick> v;
    for (const auto& [k, mask] : m)
        v.push_back({k, mask});
    return v;
}

/// The same voxels written one by one with setSolid.
Octree byPoints(int levels, const std::vector<Octree::Brick>& bricks)
{
    Octree t(levels);
    for (const Octree::Brick& b : bricks) {
        std::uint32_t bx = 0, by = 0, bz = 0;
        for (int i = 0; i < 21; ++i) {
            bx |= std::uint32_t((b.key >> (3 * i)) & 1u) << i;
            by |= std::uint32_t((b.key >> (3 * i + 1)) & 1u) << i;
            bz |= std::uint32_t((b.key >> (3 * i + 2)) & 1u) << i;
        }
        for (unsigned bit = 0; bit < 64; ++bit)
            if ((b.mask >> bit) & 1u) {
                const Index3 o = brickBitOffset(bit);
                t.setSolid(std::int64_t(bx) * 4 + o.x, std::int64_t(by) * 4 + o.y, std::int64_t(bz) * 4 + o.z, true);
            }
    }
    return t;
}

void checkSame(int levels, const std::vector<Octree::Brick>& bricks)
{
    const Octree bulk = Octree::fromSortedBricks(levels, bricks);
    const Octree ref = byPoints(levels, bricks);
    QVERIFY(bulk.validate());
    QCOMPARE(bulk.solidVoxelCount(), ref.solidVoxelCount());
    QVERIFY(bulk == ref);
    QCOMPARE(bulk.nodesPerLevel(), ref.nodesPerLevel());
    QCOMPARE(bulk.bytes(), ref.bytes());
    QCOMPARE(bulk.encode(), ref.encode());
}

} // namespace

class TestOctreeBulk : public QObject {
    Q_OBJECT

private slots:
    void emptyInput()
    {
        const Octree t = Octree::fromSortedBricks(8, {});
        QVERIFY(t.empty());
        QVERIFY(t == Octree(8));
        QVERIFY(t.validate());
        // Zero masks are skipped.
        const std::vector<Octree::Brick> zeros{{0, 0}, {5, 0}};
        QVERIFY(Octree::fromSortedBricks(8, zeros) == Octree(8));
    }

    void randomBricksMatchPointEdits_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("count");
        QTest::addColumn<double>("fullShare");
        QTest::newRow("3 levels, sparse") << 3 << 3 << 0.0;
        QTest::newRow("3 levels, all full") << 3 << 8 << 1.0;
        QTest::newRow("4 levels, half full") << 4 << 40 << 0.5;
        QTest::newRow("6 levels, random") << 6 << 300 << 0.3;
        QTest::newRow("8 levels, random") << 8 << 500 << 0.2;
        QTest::newRow("21 levels, random") << 21 << 200 << 0.5;
    }
    void randomBricksMatchPointEdits()
    {
        QFETCH(int, levels);
        QFETCH(int, count);
        QFETCH(double, fullShare);
        std::mt19937_64 rng(std::uint64_t(levels * 1000 + count));
        const std::uint32_t side = std::uint32_t(1) << (levels - 2);
        // Bricks clustered in a small corner so that nodes share ancestors,
        // plus some anywhere in the grid.
        const std::uint32_t corner = std::min<std::uint32_t>(side, 4);
        std::map<std::uint64_t, std::uint64_t> m;
        std::bernoulli_distribution full(fullShare);
        for (int i = 0; i < count; ++i) {
            const bool near = i % 4 != 0;
            const std::uint32_t range = near ? corner : side;
            std::uniform_int_distribution<std::uint32_t> c(0, range - 1);
            const std::uint64_t k = brickKey(c(rng), c(rng), c(rng));
            m[k] = full(rng) ? kFull : (rng() & rng()) | 1u;
        }
        checkSame(levels, sorted(m));
    }

    void fullBlocksCollapse_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("blockLevel");
        QTest::newRow("level-3 block in 5 levels") << 5 << 3;
        QTest::newRow("level-4 block in 6 levels") << 6 << 4;
        QTest::newRow("whole 4-level grid") << 4 << 4;
        QTest::newRow("whole 3-level grid") << 3 << 3;
        QTest::newRow("whole 2-level grid") << 2 << 2;
    }
    void fullBlocksCollapse()
    {
        QFETCH(int, levels);
        QFETCH(int, blockLevel);
        // Every brick of the aligned block at the grid's far corner is full.
        const std::uint64_t n = std::uint64_t{1} << (3 * (blockLevel - 2));
        const std::uint64_t base = levels > blockLevel ? ((std::uint64_t{1} << (3 * (levels - 2))) - n) : 0;
        std::vector<Octree::Brick> bricks;
        for (std::uint64_t i = 0; i < n; ++i)
            bricks.push_back({base + i, kFull});
        checkSame(levels, bricks);
        const Octree t = Octree::fromSortedBricks(levels, bricks);
        const auto counts = t.nodesPerLevel();
        // One full node at blockLevel and nothing below it.
        QCOMPARE(counts[std::size_t(blockLevel)], std::uint64_t(1));
        for (int l = 0; l < blockLevel; ++l)
            QCOMPARE(counts[std::size_t(l)], std::uint64_t(0));
        QCOMPARE(t.solidVoxelCount(), std::uint64_t{1} << (3 * blockLevel));
        // One voxel short of full: nothing collapses above the brick.
        bricks.back().mask = kFull >> 1;
        checkSame(levels, bricks);
    }

    void smallTreesClipToTheGrid()
    {
        // A 1-level tree: the 2x2x2 voxels of brick 0.
        const std::uint64_t corner = brickMask({{0, 0, 0}, {1, 1, 1}}, {0, 0, 0});
        checkSame(1, {{0, corner}});
        checkSame(1, {{0, std::uint64_t{1} << brickBit(1, 0, 1)}});
        QVERIFY_THROWS_EXCEPTION(Error, Octree::fromSortedBricks(1, std::vector<Octree::Brick>{{0, kFull}}));
        checkSame(2, {{0, 0x00F0F0F0F0F0F0F0ull}});
    }

    void duplicatesAreUnited()
    {
        const std::vector<Octree::Brick> dup{{3, 0x0Fu}, {3, 0xF0u}, {9, 1u}, {9, kFull}};
        const std::vector<Octree::Brick> once{{3, 0xFFu}, {9, kFull}};
        QVERIFY(Octree::fromSortedBricks(6, dup) == Octree::fromSortedBricks(6, once));
        checkSame(6, once);
    }

    void batchSetSolidMatchesAModel_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<int>("count");
        QTest::addColumn<bool>("startFilled"); // the tree holds voxels (a full box, points) before the batch
        for (int levels : {1, 2, 3, 6, 10, kMaxLevels})
            for (bool filled : {false, true})
                QTest::addRow("levels %d %s", levels, filled ? "into a filled tree" : "into an empty tree")
                    << levels << 3000 << filled;
    }

    void batchSetSolidMatchesAModel()
    {
        // Random voxels with repeats, in random order, clustered so that
        // bricks fill and nodes collapse, near the far corner of the grid
        // too; checked against a std::set model and against the same voxels
        // set one by one.
        QFETCH(int, levels);
        QFETCH(int, count);
        QFETCH(bool, startFilled);
        std::mt19937_64 rng(std::uint64_t(levels) * 131 + (startFilled ? 7 : 0));
        Octree batch(levels), points(levels);
        const std::int64_t n = batch.size();
        std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> model;
        const auto axis = [&](std::int64_t centre) {
            const std::int64_t span = std::min<std::int64_t>(n, 24);
            return std::clamp<std::int64_t>(centre + std::int64_t(rng() % std::uint64_t(span)) - span / 2, 0, n - 1);
        };
        if (startFilled) {
            const std::int64_t s = std::clamp<std::int64_t>(n / 4, 1, 8);
            const Box box{{n - s, 0, n - s}, {n - 1, s - 1, n - 1}};
            batch.fillBox(box);
            points.fillBox(box);
            for (std::int64_t z = box.min.z; z <= box.max.z; ++z)
                for (std::int64_t y = box.min.y; y <= box.max.y; ++y)
                    for (std::int64_t x = box.min.x; x <= box.max.x; ++x)
                        model.insert({x, y, z});
            batch.setSolid(1 % n, 0, 0, true);
            points.setSolid(1 % n, 0, 0, true);
            model.insert({1 % n, 0, 0});
        }
        std::vector<Index3> voxels;
        const std::array<Index3, 3> centres{Index3{0, 0, 0}, Index3{n - 1, n - 1, n - 1}, Index3{n / 2, n / 3, n - 1}};
        for (int i = 0; i < count; ++i) {
            const Index3& c = centres[std::size_t(i) % centres.size()];
            const Index3 v{axis(c.x), axis(c.y), axis(c.z)};
            voxels.push_back(v);
            if (i % 5 == 0)
                voxels.push_back(v); // a repeat
        }
        std::shuffle(voxels.begin(), voxels.end(), rng);
        batch.setSolid(voxels);
        for (const Index3& v : voxels) {
            points.setSolid(v.x, v.y, v.z, true);
            model.insert({v.x, v.y, v.z});
        }
        QVERIFY(batch.validate());
        QCOMPARE(batch.solidVoxelCount(), std::uint64_t(model.size()));
        for (const auto& [x, y, z] : model)
            if (!batch.isSolid(x, y, z))
                QFAIL("a voxel of the model is empty in the tree");
        QVERIFY(batch == points);
        QCOMPARE(batch.nodesPerLevel(), points.nodesPerLevel());
        QCOMPARE(batch.bytes(), points.bytes());
        QCOMPARE(batch.encode(), points.encode());
    }

    void batchSetSolidRejectsOutsideVoxels()
    {
        // A voxel outside the grid anywhere in the batch: a clear error and
        // nothing changed, also for a tree that held voxels; a budget too
        // small for the batch is refused the same way.
        for (const bool filled : {false, true}) {
            Octree t(5);
            if (filled)
                t.fillBox({{0, 0, 0}, {9, 9, 9}});
            const Octree before = t;
            const std::vector<Index3> bad{{1, 2, 3}, {4, 5, 6}, {31, 31, 32}, {7, 7, 7}};
            QVERIFY_THROWS_EXCEPTION(Error, t.setSolid(bad));
            const std::vector<Index3> negative{{1, 2, 3}, {-1, 0, 0}};
            QVERIFY_THROWS_EXCEPTION(Error, t.setSolid(negative));
            QVERIFY(t == before);
            QCOMPARE(t.bytes(), before.bytes());
            t.setSolid(std::span<const Index3>{}); // empty: a no-op
            QVERIFY(t == before);
            std::vector<Index3> many;
            for (std::int64_t i = 0; i < 32; ++i)
                many.push_back({i, (i * 7) % 32, (i * 13) % 32});
            t.setMemoryBudget(64);
            QVERIFY_THROWS_EXCEPTION(Error, t.setSolid(many));
            QVERIFY(t == before);
            QCOMPARE(t.memoryBudget(), std::size_t(64));
        }
    }

    void badInputThrows()
    {
        const std::vector<Octree::Brick> unsorted{{5, 1u}, {2, 1u}};
        QVERIFY_THROWS_EXCEPTION(Error, Octree::fromSortedBricks(6, unsorted));
        // 5 levels hold 8^3 bricks: key 512 is outside.
        const std::vector<Octree::Brick> outside{{1, 1u}, {512, 1u}};
        QVERIFY_THROWS_EXCEPTION(Error, Octree::fromSortedBricks(5, outside));
        QVERIFY_THROWS_EXCEPTION(Error, Octree::fromSortedBricks(0, {}));
    }
};

QTEST_APPLESS_MAIN(TestOctreeBulk)
#include "TestOctreeBulk.moc"
