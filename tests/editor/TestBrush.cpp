// Brush footprints: sizes, symmetry, clipping to the grid and order.
#include <Brush.h>

#include <QTest>

#include <algorithm>
#include <set>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

std::set<Index3> offsets(const Brush& b)
{
    std::set<Index3> out;
    const std::int64_t r = b.radius;
    for (std::int64_t z = -r - 1; z <= r + 1; ++z)
        for (std::int64_t y = -r - 1; y <= r + 1; ++y)
            for (std::int64_t x = -r - 1; x <= r + 1; ++x)
                if (b.covers({x, y, z}))
                    out.insert({x, y, z});
    return out;
}

} // namespace

class TestBrush : public QObject {
    Q_OBJECT
private slots:
    void radiusZeroIsOneVoxel()
    {
        for (BrushShape s : {BrushShape::Cube, BrushShape::Sphere}) {
            const Octree tree(5);
            const std::vector<Index3> f = Brush{0, s}.footprint(tree, {3, 4, 5});
            QCOMPARE(f.size(), std::size_t(1));
            QCOMPARE(f.front(), (Index3{3, 4, 5}));
        }
    }

    void cubeIsTheFullBox()
    {
        for (int r = 0; r <= 4; ++r) {
            const std::set<Index3> o = offsets({r, BrushShape::Cube});
            QCOMPARE(o.size(), std::size_t((2 * r + 1) * (2 * r + 1) * (2 * r + 1)));
            QVERIFY(o.contains({r, -r, r}));
            QVERIFY(!o.contains({r + 1, 0, 0}));
        }
    }

    void sphereIsSymmetricAndInsideTheCube()
    {
        std::size_t previous = 0;
        for (int r = 1; r <= 8; ++r) {
            const Brush sphere{r, BrushShape::Sphere};
            const std::set<Index3> o = offsets(sphere);
            for (const Index3& d : o) {
                QVERIFY((Brush{r, BrushShape::Cube}.covers(d)));
                // All 48 symmetries of the cube: sign flips and axis swaps.
                QVERIFY(sphere.covers({-d.x, d.y, d.z}) && sphere.covers({d.x, -d.y, d.z}) &&
                        sphere.covers({d.x, d.y, -d.z}));
                QVERIFY(sphere.covers({d.y, d.x, d.z}) && sphere.covers({d.z, d.y, d.x}) &&
                        sphere.covers({d.x, d.z, d.y}));
            }
            // Reaches r along every axis, not the cube's corners.
            QVERIFY(sphere.covers({r, 0, 0}) && sphere.covers({0, -r, 0}) && sphere.covers({0, 0, r}));
            QVERIFY(!sphere.covers({r, r, r}));
            QVERIFY(o.size() > previous);
            previous = o.size();
            // More than the ball of radius r, less than the cube.
            const double ball = 4.0 / 3.0 * 3.14159265358979 * r * r * r;
            QVERIFY2(double(o.size()) > ball && o.size() < std::size_t((2 * r + 1) * (2 * r + 1) * (2 * r + 1)),
                     qPrintable(QString::number(o.size())));
        }
        QCOMPARE(offsets({1, BrushShape::Sphere}).size(), std::size_t(27 - 8)); // the 3^3 cube less its corners
    }

    void footprintIsClippedToTheGridAndOrdered()
    {
        const Octree tree(4); // 16^3
        const std::vector<Index3> corner = Brush{1, BrushShape::Cube}.footprint(tree, {0, 0, 15});
        QCOMPARE(corner.size(), std::size_t(8));
        for (const Index3& v : corner)
            QVERIFY(tree.inBounds(v.x, v.y, v.z));
        const std::vector<Index3> f = Brush{3, BrushShape::Sphere}.footprint(tree, {7, 7, 7});
        QCOMPARE(f.size(), offsets({3, BrushShape::Sphere}).size());
        QVERIFY(std::is_sorted(f.begin(), f.end(),
                               [](Index3 a, Index3 b) { return std::tie(a.z, a.y, a.x) < std::tie(b.z, b.y, b.x); }));
        // A centre outside the grid touches only what is inside.
        const Brush cube1{1, BrushShape::Cube};
        QCOMPARE(cube1.footprint(tree, {-1, 5, 5}).size(), std::size_t(9));
        QVERIFY(cube1.footprint(tree, {-5, 5, 5}).empty());
    }

    void radiusIsCappedAtTheMaximum()
    {
        const Octree tree(7);
        const std::vector<Index3> f = Brush{Brush::kMaxRadius + 10, BrushShape::Cube}.footprint(tree, {64, 64, 64});
        const std::size_t side = 2 * Brush::kMaxRadius + 1;
        QCOMPARE(f.size(), side * side * side);
    }
};

QTEST_APPLESS_MAIN(TestBrush)
#include "TestBrush.moc"
