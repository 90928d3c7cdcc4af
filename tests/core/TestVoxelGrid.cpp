// Tests for voxtree/VoxelGrid.h: the moving window keeps every kept voxel at
// exactly its world position, drops what leaves and reports what it exposes.
#include <voxtree/Error.h>
#include <voxtree/VoxelGrid.h>

#include <QTest>

#include <map>
#include <random>
#include <set>

using namespace voxtree;

namespace {

using Global = std::set<Index3>;

Global globalVoxels(const VoxelGrid& g)
{
    Global s;
    g.tree().forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
        s.insert(g.frame().toGlobal({x, y, z}));
    });
    return s;
}

Box windowOf(const VoxelGrid& g)
{
    const Index3 o = g.frame().origin();
    const std::int64_t n = g.tree().size() - 1;
    return {o, {o.x + n, o.y + n, o.z + n}};
}

} // namespace

class TestVoxelGrid : public QObject {
    Q_OBJECT

private slots:
    void voxelAtUsesTheFrame()
    {
        const VoxelGrid g(4, GridFrame::snapped(0.5, {-4.0, 0.0, 1.0}));
        QCOMPARE(g.voxelAt({-4.0, 0.0, 1.0}).value(), (Index3{0, 0, 0}));
        QCOMPARE(g.voxelAt({-3.9, 7.9, 8.9}).value(), (Index3{0, 15, 15}));
        QVERIFY(!g.voxelAt({-4.0001, 0, 1}));
        QVERIFY(!g.voxelAt({4.0, 0, 1}));
        QVERIFY(!g.voxelAt({NAN, 0, 1}));
    }

    void recentreSnapsAndCentres()
    {
        VoxelGrid g(6, GridFrame(1.0, {0, 0, 0}));
        g.tree().setSolid(40, 40, 40, true);
        const auto exposed = g.recentre({100.5, 32.5, 32.5}, 8);
        // Voxel 100 should sit near local 32: origin snapped to a multiple of 8.
        QCOMPARE(g.frame().origin(), (Index3{64, 0, 0}));
        QCOMPARE(globalVoxels(g), (Global{}));
        QCOMPARE(exposed.size(), std::size_t(1));
        QCOMPARE(exposed[0], (Box{{0, 0, 0}, {63, 63, 63}}));
        QVERIFY(g.recentre({100.5, 32.5, 32.5}, 8).empty()); // no move, nothing exposed
        QVERIFY_THROWS_EXCEPTION(Error, g.recentre({0, 0, 0}, 0));
        QVERIFY_THROWS_EXCEPTION(Error, g.recentre({NAN, 0, 0}, 8));
    }

    void shiftKeepsWorldPositions()
    {
        VoxelGrid g(4, GridFrame(0.25, {-8, -8, -8}));
        g.tree().fillBox({{0, 0, 0}, {15, 15, 15}});
        const glm::dvec3 w = g.frame().voxelCentre({10, 11, 12});
        const auto exposed = g.shiftWindow({4, -2, 0});
        QCOMPARE(g.voxelAt(w).value(), (Index3{6, 13, 12}));
        QVERIFY(g.tree().isSolid(6, 13, 12));
        QCOMPARE(g.tree().solidVoxelCount(), std::uint64_t(12 * 14 * 16));
        std::uint64_t exposedVolume = 0;
        for (const Box& b : exposed) {
            exposedVolume += b.volume();
            for (std::int64_t z = b.min.z; z <= b.max.z; ++z)
                for (std::int64_t y = b.min.y; y <= b.max.y; ++y)
                    for (std::int64_t x = b.min.x; x <= b.max.x; ++x)
                        QVERIFY(!g.tree().isSolid(x, y, z));
        }
        QCOMPARE(exposedVolume, std::uint64_t(16 * 16 * 16 - 12 * 14 * 16));
    }

    // Thousands of random moves, across the origin and a million metres out
    // with 1 mm voxels: the grid always holds exactly the model's voxels that
    // lie inside the window, at the world positions they were created at, and
    // the exposed boxes tile exactly the part of the window that is new.
    void randomMovesKeepEveryVoxelExact_data()
    {
        QTest::addColumn<double>("voxelSize");
        QTest::addColumn<double>("start");
        QTest::addColumn<int>("levels");
        QTest::newRow("across the origin, 1 cm") << 0.01 << -0.3 << 5;
        QTest::newRow("1e6 m, 1 mm") << 1e-3 << 1e6 << 5;
        QTest::newRow("-1e6 m, 1 mm") << 1e-3 << -1e6 << 6;
        QTest::newRow("1 um voxels") << 1e-6 << 0.0 << 4;
        QTest::newRow("1 km voxels") << 1e3 << -1e7 << 5;
    }
    void randomMovesKeepEveryVoxelExact()
    {
        QFETCH(double, voxelSize);
        QFETCH(double, start);
        QFETCH(int, levels);
        VoxelGrid g(levels, GridFrame::snapped(voxelSize, {start, start, start}));
        const std::int64_t n = g.tree().size();
        std::mt19937_64 rng(std::uint64_t(levels) + std::uint64_t(voxelSize * 1e9));
        std::uniform_int_distribution<std::int64_t> local(0, n - 1);
        // The model: world positions (voxel centres) of every voxel ever made
        // solid, keyed by global index; the grid holds those inside its window.
        std::map<Index3, glm::dvec3> made;
        Global model;
        glm::dvec3 camera = g.frame().voxelCentre({n / 2, n / 2, n / 2});
        for (int move = 0; move < 2000; ++move) {
            for (int k = 0; k < 6; ++k) {
                const Index3 l{local(rng), local(rng), local(rng)};
                g.tree().setSolid(l.x, l.y, l.z, true);
                const Index3 gl = g.frame().toGlobal(l);
                made.emplace(gl, g.frame().voxelCentre(l));
                model.insert(gl);
            }
            // Step the camera by up to 1.5 windows, in voxels, sometimes not at all.
            const double step = voxelSize * double(n) * 1.5;
            std::uniform_real_distribution<double> d(-step, step);
            if (move % 5 != 0)
                camera += glm::dvec3(d(rng), d(rng), d(rng));
            const Box before = windowOf(g);
            const auto exposed = g.recentre(camera, 1 + std::int64_t(rng() % 4));
            const Box after = windowOf(g);
            for (auto it = model.begin(); it != model.end();)
                it = after.contains(*it) ? std::next(it) : model.erase(it);
            // Exposed boxes: disjoint, inside the window, exactly the new part.
            std::uint64_t volume = 0;
            for (const Box& b : exposed) {
                QVERIFY(g.tree().bounds().contains(b));
                const Box gb{g.frame().toGlobal(b.min), g.frame().toGlobal(b.max)};
                QVERIFY(!overlaps(gb, before));
                volume += b.volume();
            }
            QCOMPARE(volume, after.volume() - intersect(before, after).volume());
            if (move % 50 == 0 || move == 1999) {
                QCOMPARE(globalVoxels(g), model);
                for (const Index3& gl : model) {
                    const Index3 l = g.frame().toLocal(gl);
                    QCOMPARE(g.frame().voxelCentre(l), made.at(gl)); // bit-for-bit the same position
                    QCOMPARE(g.voxelAt(made.at(gl)).value(), l);
                }
            }
        }
        QVERIFY(g.tree().validate());
    }
};

QTEST_APPLESS_MAIN(TestVoxelGrid)
#include "TestVoxelGrid.moc"
