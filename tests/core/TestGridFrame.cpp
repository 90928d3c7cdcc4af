// Tests for voxtree/GridFrame.h: world <-> voxel at the extremes.
#include <voxtree/Error.h>
#include <voxtree/GridFrame.h>

#include <QTest>

#include <cfloat>
#include <cmath>

using namespace voxtree;

class TestGridFrame : public QObject {
    Q_OBJECT

private slots:
    void voxelSizesAreChecked_data()
    {
        QTest::addColumn<double>("size");
        QTest::addColumn<bool>("ok");
        QTest::newRow("1 um") << 1e-6 << true;
        QTest::newRow("1 mm") << 1e-3 << true;
        QTest::newRow("1 km") << 1e3 << true;
        QTest::newRow("min") << GridFrame::kMinVoxelSize << true;
        QTest::newRow("max") << GridFrame::kMaxVoxelSize << true;
        QTest::newRow("0") << 0.0 << false;
        QTest::newRow("negative") << -0.01 << false;
        QTest::newRow("nan") << double(NAN) << false;
        QTest::newRow("inf") << double(INFINITY) << false;
        QTest::newRow("below min") << GridFrame::kMinVoxelSize / 2 << false;
        QTest::newRow("above max") << GridFrame::kMaxVoxelSize * 2 << false;
    }
    void voxelSizesAreChecked()
    {
        QFETCH(double, size);
        QFETCH(bool, ok);
        if (ok)
            QCOMPARE(GridFrame(size, {}).voxelSize(), size);
        else
            QVERIFY_THROWS_EXCEPTION(Error, GridFrame(size, {}));
    }

    void snappingRoundsDown_data()
    {
        QTest::addColumn<double>("size");
        QTest::addColumn<double>("world");
        QTest::addColumn<qint64>("origin");
        QTest::newRow("exact") << 0.1 << 0.3 << qint64(3);
        QTest::newRow("inside") << 0.01 << 2.005 << qint64(200);
        QTest::newRow("negative") << 0.01 << -1.005 << qint64(-101);
        QTest::newRow("negative exact") << 0.25 << -1.0 << qint64(-4);
        QTest::newRow("far, 1 mm") << 1e-3 << 1e6 + 0.0004 << qint64(1000000000);
        QTest::newRow("far negative, 1 mm") << 1e-3 << -1e6 - 0.0004 << qint64(-1000000001);
        QTest::newRow("1 um") << 1e-6 << -3.5e-6 << qint64(-4);
        QTest::newRow("1 km") << 1e3 << 2500.0 << qint64(2);
    }
    void snappingRoundsDown()
    {
        QFETCH(double, size);
        QFETCH(double, world);
        QFETCH(qint64, origin);
        const GridFrame f = GridFrame::snapped(size, {world, world, world});
        QCOMPARE(f.origin(), (Index3{origin, origin, origin}));
        QCOMPARE(f.localIndex({world, world, world}).value(), (Index3{0, 0, 0}));
        // The origin is at or below the point, up to the 4-ulp boundary tolerance.
        QVERIFY(f.originWorld().x - world <= 8 * DBL_EPSILON * std::max(1.0, std::abs(world)));
        QVERIFY(world - f.originWorld().x < size);
        QCOMPARE(f.localIndex(f.originWorld()).value(), (Index3{0, 0, 0}));
    }

    void snappingRejectsBadPositions()
    {
        QVERIFY_THROWS_EXCEPTION(Error, GridFrame::snapped(0.01, {NAN, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, GridFrame::snapped(0.01, {0, INFINITY, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, GridFrame::snapped(1e-6, {0, 0, 1e12}));
        QVERIFY_THROWS_EXCEPTION(Error, GridFrame(1.0, {GridFrame::kMaxOrigin + 1, 0, 0}));
    }

    // 1 mm voxels a million metres out: every voxel of a 2^21 grid's first
    // and last rows maps world -> local -> world exactly.
    void exactFarFromTheOrigin()
    {
        for (double far : {1e6, -1e6}) {
            const GridFrame f = GridFrame::snapped(1e-3, {far, far, far});
            const std::int64_t n = nodeSize(kMaxLevels);
            for (std::int64_t i : {std::int64_t{0}, std::int64_t{1}, std::int64_t{999}, n / 2, n - 2, n - 1}) {
                const Index3 local{i, n - 1 - i, i / 2};
                QCOMPARE(f.localIndex(f.voxelMin(local)).value(), local);
                QCOMPARE(f.localIndex(f.voxelCentre(local)).value(), local);
                const glm::dvec3 c = f.voxelCentre(local);
                // Half a voxel apart to within the double's resolution at 1e6 m (1.2e-10 m).
                QVERIFY(std::abs(c.x - f.voxelMin(local).x - 0.5e-3) < 1e-9);
            }
        }
    }

    void shiftMovesByWholeVoxels()
    {
        GridFrame f(0.1, {5, -5, 0});
        const glm::dvec3 before = f.voxelMin({10, 10, 10});
        f.shift({3, 4, -5});
        QCOMPARE(f.origin(), (Index3{8, -1, -5}));
        QCOMPARE(f.voxelMin({7, 6, 15}), before);
        QVERIFY_THROWS_EXCEPTION(Error, f.shift({GridFrame::kMaxOrigin, 0, 0}));
        QCOMPARE(f.origin(), (Index3{8, -1, -5}));
    }

    void nonFiniteWorldHasNoVoxel()
    {
        const GridFrame f(0.01, {});
        QVERIFY(!f.localIndex({NAN, 0, 0}));
        QVERIFY(!f.globalIndex({0, 0, -INFINITY}));
    }
};

QTEST_APPLESS_MAIN(TestGridFrame)
#include "TestGridFrame.moc"
