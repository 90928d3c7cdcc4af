// Tests for Octree::fromSortedBricks (voxtree/Octree.h): a tree built in
// bulk from Morton-sorted bricks equals (==, same storage, same counts) the
// tree setSolid builds from the same voxels, at every tree depth, with full
// blocks collapsing and duplicates, empty masks and bad input handled.
#include <voxtree/Error.h>
#include <voxtree/Octree.h>

#include <QTest>

#include <algorithm>
#include <map>
#include <random>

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
