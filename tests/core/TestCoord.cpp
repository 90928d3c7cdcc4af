// Tests for voxtree/Coord.h: the coordinate conventions every other part
// relies on, at every level and both ends of every range.
#include <voxtree/Coord.h>

#include <QTest>

#include <cmath>

using namespace voxtree;

class TestCoord : public QObject {
    Q_OBJECT

private slots:
    void childIndexCoversEveryChildAtEveryLevel()
    {
        for (int level = 0; level < kMaxLevels; ++level) {
            for (unsigned child = 0; child < 8; ++child) {
                const Index3 o = childOffset(child, level);
                const auto x = std::uint32_t(o.x), y = std::uint32_t(o.y), z = std::uint32_t(o.z);
                QCOMPARE(childIndex(x, y, z, level), child);
                // The far corner of the child maps to the same child.
                const std::uint32_t s = std::uint32_t(nodeSize(level) - 1);
                QCOMPARE(childIndex(x + s, y + s, z + s, level), child);
            }
        }
        QCOMPARE(childIndex(1, 0, 0, 0), 1u);
        QCOMPARE(childIndex(0, 1, 0, 0), 2u);
        QCOMPARE(childIndex(0, 0, 1, 0), 4u);
        QCOMPARE(childIndex(0, 0, std::uint32_t(1) << 20, 20), 4u);
    }

    void brickBitsAreABijection()
    {
        std::uint64_t seen = 0;
        for (std::uint32_t z = 0; z < 4; ++z)
            for (std::uint32_t y = 0; y < 4; ++y)
                for (std::uint32_t x = 0; x < 4; ++x) {
                    const unsigned b = brickBit(x + 8, y + 12, z + 4); // only the low bits matter
                    QVERIFY(b < 64);
                    QVERIFY(!((seen >> b) & 1u));
                    seen |= std::uint64_t{1} << b;
                    QCOMPARE(brickBitOffset(b), (Index3{x, y, z}));
                }
        QCOMPARE(seen, ~std::uint64_t{0});
    }

    void brickMaskOfBoxes()
    {
        QCOMPARE(brickMask({{0, 0, 0}, {3, 3, 3}}, {0, 0, 0}), ~std::uint64_t{0});
        QCOMPARE(brickMask({{4, 0, 0}, {7, 3, 3}}, {0, 0, 0}), std::uint64_t{0});
        QCOMPARE(brickMask({{-5, -5, -5}, {0, 0, 0}}, {0, 0, 0}), std::uint64_t{1});
        QCOMPARE(std::popcount(brickMask({{1, 1, 1}, {2, 2, 2}}, {0, 0, 0})), 8);
        QCOMPARE(std::popcount(brickMask({{9, 0, 0}, {100, 100, 100}}, {8, 4, 0})), 48);
    }

    void nodeBoxesAreAligned()
    {
        QCOMPARE(nodeBox({5, 6, 7}, 0), (Box{{5, 6, 7}, {5, 6, 7}}));
        QCOMPARE(nodeBox({5, 6, 7}, 2), (Box{{4, 4, 4}, {7, 7, 7}}));
        QCOMPARE(nodeBox({5, 6, 7}, 3), (Box{{0, 0, 0}, {7, 7, 7}}));
        const std::int64_t top = nodeSize(kMaxLevels) - 1;
        QCOMPARE(nodeBox({top, 0, top}, kMaxLevels), (Box{{0, 0, 0}, {top, top, top}}));
    }

    void boxes()
    {
        const Box a{{0, 0, 0}, {9, 9, 9}};
        QCOMPARE(a.volume(), std::uint64_t(1000));
        QVERIFY(Box{}.empty());
        QCOMPARE(Box{}.volume(), std::uint64_t(0));
        QCOMPARE(intersect(a, {{5, -3, 8}, {20, 2, 9}}), (Box{{5, 0, 8}, {9, 2, 9}}));
        QVERIFY(!overlaps(a, {{10, 0, 0}, {11, 1, 1}}));
        const std::int64_t top = nodeSize(kMaxLevels) - 1;
        QCOMPARE((Box{{0, 0, 0}, {top, top, top}}).volume(), std::uint64_t{1} << 63);
    }

    void floorDivision_data()
    {
        QTest::addColumn<qint64>("a");
        QTest::addColumn<qint64>("b");
        QTest::addColumn<qint64>("q");
        QTest::newRow("7/2") << qint64(7) << qint64(2) << qint64(3);
        QTest::newRow("-7/2") << qint64(-7) << qint64(2) << qint64(-4);
        QTest::newRow("-8/2") << qint64(-8) << qint64(2) << qint64(-4);
        QTest::newRow("-1/16") << qint64(-1) << qint64(16) << qint64(-1);
        QTest::newRow("0/5") << qint64(0) << qint64(5) << qint64(0);
    }
    void floorDivision()
    {
        QFETCH(qint64, a);
        QFETCH(qint64, b);
        QFETCH(qint64, q);
        QCOMPARE(floorDiv(a, b), q);
    }

    void worldToIndex_data()
    {
        QTest::addColumn<double>("w");
        QTest::addColumn<double>("size");
        QTest::addColumn<qint64>("index");
        QTest::newRow("0") << 0.0 << 1.0 << qint64(0);
        QTest::newRow("-0") << -0.0 << 1.0 << qint64(0);
        QTest::newRow("just below 0") << -1e-9 << 1.0 << qint64(-1);
        QTest::newRow("-0.5") << -0.5 << 1.0 << qint64(-1);
        QTest::newRow("-1 boundary") << -1.0 << 1.0 << qint64(-1);
        QTest::newRow("0.3 / 0.1 (decimal boundary)") << 0.3 << 0.1 << qint64(3);
        QTest::newRow("-0.3 / 0.1") << -0.3 << 0.1 << qint64(-3);
        QTest::newRow("0.29 / 0.1") << 0.29 << 0.1 << qint64(2);
        QTest::newRow("1.5 / 1mm") << 1.5 << 1e-3 << qint64(1500);
        QTest::newRow("1e6 m / 1mm") << 1e6 << 1e-3 << qint64(1000000000);
        QTest::newRow("1e6 m + 0.5 mm") << 1e6 + 0.5e-3 << 1e-3 << qint64(1000000000);
        QTest::newRow("1e6 m - 0.5 mm") << 1e6 - 0.5e-3 << 1e-3 << qint64(999999999);
        QTest::newRow("-1e6 m + 0.5 mm") << -1e6 + 0.5e-3 << 1e-3 << qint64(-1000000000);
        QTest::newRow("1 um voxels") << 2.5e-6 << 1e-6 << qint64(2);
        QTest::newRow("1 km voxels") << -1.0 << 1e3 << qint64(-1);
        QTest::newRow("1 km voxels far") << 123456789.0 << 1e3 << qint64(123456);
    }
    void worldToIndex()
    {
        QFETCH(double, w);
        QFETCH(double, size);
        QFETCH(qint64, index);
        QCOMPARE(voxtree::worldToIndex(w, size).value(), index);
    }

    void worldToIndexRejectsTheUnreachable()
    {
        QVERIFY(!voxtree::worldToIndex(std::nan(""), 1.0));
        QVERIFY(!voxtree::worldToIndex(INFINITY, 1.0));
        QVERIFY(!voxtree::worldToIndex(-INFINITY, 1.0));
        QVERIFY(!voxtree::worldToIndex(1e300, 1e-6));
        QVERIFY(voxtree::worldToIndex(double(kMaxWorldIndex), 1.0));
        QVERIFY(!voxtree::worldToIndex(double(kMaxWorldIndex) * 2, 1.0));
    }

    // Every voxel's min corner maps back to it, and the double just below it
    // to its neighbour; its centre maps to it too. Sweeps indices near zero,
    // near powers of two and near the far limit, for sizes 1e-6..1e3 m.
    void roundTripsAtTheExtremes()
    {
        const double sizes[] = {1e-6, 1e-3, 0.01, 0.1, 0.3, 1.0, 7.0, 1e3};
        std::vector<std::int64_t> indices;
        for (std::int64_t base : {std::int64_t{0}, std::int64_t{1} << 21, std::int64_t{1000000000},
                                  std::int64_t{1} << 40, kMaxWorldIndex - 100})
            for (std::int64_t d = -50; d <= 50; ++d) {
                indices.push_back(base + d);
                indices.push_back(-(base + d));
            }
        for (double s : sizes)
            for (std::int64_t i : indices) {
                if (std::abs(i) > kMaxWorldIndex - 1)
                    continue;
                const double lo = indexToWorldMin(i, s);
                QCOMPARE(voxtree::worldToIndex(lo, s).value(), i);
                QCOMPARE(voxtree::worldToIndex(indexToWorldCentre(i, s), s).value(), i);
                // A point a hundredth of a voxel below the corner is in the previous voxel
                // wherever that is more than the 4-ulp boundary tolerance.
                const double below = lo - s * 1e-2;
                if (below != lo && std::abs(i) < (std::int64_t{1} << 40))
                    QCOMPARE(voxtree::worldToIndex(below, s).value(), i - 1);
            }
    }
};

QTEST_APPLESS_MAIN(TestCoord)
#include "TestCoord.moc"
