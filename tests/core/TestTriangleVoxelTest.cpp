// Tests voxtree/TriangleVoxelTest.h: the closed-box and diamond tests on
// hand-made cases where the answer is known, one separating axis at a time.
#include <voxtree/TriangleVoxelTest.h>

#include <QtTest>

using namespace voxtree;

namespace {

/// The voxel (0, 0, 0): box [0, 1]^3, centre (0.5, 0.5, 0.5).
const glm::dvec3 kCentre{0.5, 0.5, 0.5};

} // namespace

class TestTriangleVoxelTest : public QObject {
    Q_OBJECT

private slots:
    void box_data()
    {
        QTest::addColumn<glm::dvec3>("a");
        QTest::addColumn<glm::dvec3>("b");
        QTest::addColumn<glm::dvec3>("c");
        QTest::addColumn<bool>("overlaps");
        QTest::addColumn<bool>("diamond");
        // Inside, and crossing through.
        QTest::newRow("inside") << glm::dvec3(0.2, 0.2, 0.5) << glm::dvec3(0.8, 0.2, 0.5) << glm::dvec3(0.5, 0.8, 0.5)
                                << true << true;
        QTest::newRow("big, through the centre")
            << glm::dvec3(-5, -5, 0.5) << glm::dvec3(5, -5, 0.5) << glm::dvec3(0, 5, 0.5) << true << true;
        // Touching the closed box only: a face, an edge, a corner.
        QTest::newRow("in the face plane x = 1")
            << glm::dvec3(1, -1, -1) << glm::dvec3(1, 3, -1) << glm::dvec3(1, -1, 3) << true << true;
        QTest::newRow("vertex on the corner")
            << glm::dvec3(1, 1, 1) << glm::dvec3(2, 1, 1) << glm::dvec3(1, 2, 1) << true << false;
        QTest::newRow("edge along a box edge")
            << glm::dvec3(1, 1, -2) << glm::dvec3(1, 1, 3) << glm::dvec3(2, 2, 0) << true << false;
        // Separated by a box normal, by the plane, by an edge cross axis.
        QTest::newRow("beyond x = 1") << glm::dvec3(1.001, -1, -1) << glm::dvec3(1.001, 3, -1)
                                      << glm::dvec3(1.001, -1, 3) << false << false;
        QTest::newRow("plane cuts the box")
            << glm::dvec3(1.6, 0, 0) << glm::dvec3(0, 1.6, 0) << glm::dvec3(0, 0, 1.6) << true << true;
        QTest::newRow("plane beyond the corner")
            << glm::dvec3(3.01, 0, 0) << glm::dvec3(0, 3.01, 0) << glm::dvec3(0, 0, 3.01) << false << false;
        QTest::newRow("plane exactly at the corner")
            << glm::dvec3(3, 0, 0) << glm::dvec3(0, 3, 0) << glm::dvec3(0, 0, 3) << true << false;
        QTest::newRow("edge axis separates")
            << glm::dvec3(1.2, 2.0, -1) << glm::dvec3(2.0, 1.2, -1) << glm::dvec3(2.0, 2.0, 2) << false << false;
        // Diamond: its tip (1, 0.5, 0.5) touched, a box corner region not.
        QTest::newRow("diamond tip") << glm::dvec3(1, 0.5, -1) << glm::dvec3(1, 0.5, 2) << glm::dvec3(3, 0.5, 0.5)
                                     << true << true;
        QTest::newRow("corner region only")
            << glm::dvec3(0.95, 0.95, 0.0) << glm::dvec3(0.95, 0.95, 1.0) << glm::dvec3(3, 3, 0.5) << true << false;
        // Degenerate: a segment and a point.
        QTest::newRow("segment through") << glm::dvec3(-1, 0.5, 0.5) << glm::dvec3(2, 0.5, 0.5)
                                         << glm::dvec3(0.5, 0.5, 0.5) << true << true;
        QTest::newRow("segment past") << glm::dvec3(-1, 1.5, 0.5) << glm::dvec3(2, 1.6, 0.5)
                                      << glm::dvec3(0.5, 1.55, 0.5) << false << false;
        QTest::newRow("point inside") << glm::dvec3(0.3, 0.4, 0.5) << glm::dvec3(0.3, 0.4, 0.5)
                                      << glm::dvec3(0.3, 0.4, 0.5) << true << true;
        QTest::newRow("point outside") << glm::dvec3(1.3, 0.4, 0.5) << glm::dvec3(1.3, 0.4, 0.5)
                                       << glm::dvec3(1.3, 0.4, 0.5) << false << false;
    }
    void box()
    {
        QFETCH(glm::dvec3, a);
        QFETCH(glm::dvec3, b);
        QFETCH(glm::dvec3, c);
        QFETCH(bool, overlaps);
        QFETCH(bool, diamond);
        // Every vertex order gives the same answer.
        const glm::dvec3 v[3] = {a, b, c};
        const int orders[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
        for (const auto& o : orders) {
            const TriangleVoxelTest t(v[o[0]], v[o[1]], v[o[2]]);
            QCOMPARE(t.overlapsBox(kCentre), overlaps);
            QCOMPARE(t.overlapsDiamond(t.relative(kCentre), 0.0), diamond);
            // The pieces agree with the whole.
            const auto r = t.relative(kCentre);
            QCOMPARE(TriangleVoxelTest::passesBoxAxes(r) && t.passesEdgeAxes(0, r) && t.passesEdgeAxes(1, r) &&
                         t.passesEdgeAxes(2, r) && t.passesPlane(r),
                     overlaps);
        }
        // Moving everything by whole voxels moves the answer with it.
        const glm::dvec3 shift{1000, -2000, 3000};
        const TriangleVoxelTest moved(a + shift, b + shift, c + shift);
        QCOMPARE(moved.overlapsBox(kCentre + shift), overlaps);
    }

    void diamondIsInsideTheBox()
    {
        // Any triangle meeting the diamond meets the box (random triangles).
        std::srand(5);
        const auto r = [] { return double(std::rand()) / RAND_MAX * 3.0 - 1.0; };
        int both = 0;
        for (int i = 0; i < 20000; ++i) {
            const TriangleVoxelTest t({r(), r(), r()}, {r(), r(), r()}, {r(), r(), r()});
            const bool d = t.overlapsDiamond(t.relative(kCentre), 0.0);
            if (d) {
                QVERIFY(t.overlapsBox(kCentre));
                ++both;
            }
        }
        QVERIFY(both > 1000);
    }
};

QTEST_APPLESS_MAIN(TestTriangleVoxelTest)
#include "TestTriangleVoxelTest.moc"
