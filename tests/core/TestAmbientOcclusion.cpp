// Tests for voxtree/AmbientOcclusion.h: exposed faces against brute force,
// the analytic cases (a floor under an empty sky, the bottom of a one-voxel
// well, an inside edge and an inside corner against the cosine-weighted
// integral), incremental update equal to a full computation after random
// edits, determinism across threads, progress and cancel, and the project
// section's round trip.
#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Error.h>
#include <voxtree/LocalRay.h>
#include <voxtree/Octree.h>
#include <voxtree/OctreeSnapshot.h>
#include <voxtree/Raycaster.h>

#include <QTest>

#include <atomic>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <tuple>

using namespace voxtree;

namespace {

AoSettings settingsFor(AoMode mode, double distance, int rays = 64, int cones = AoSettings{}.cones)
{
    AoSettings s;
    s.mode = mode;
    s.distance = distance;
    s.rays = rays;
    s.cones = cones;
    return s;
}

/// Exposed faces by brute force: every solid voxel, every face whose
/// neighbour is empty (or outside), in the canonical order.
std::vector<std::tuple<std::uint64_t, int>> bruteFaces(const Octree& t)
{
    std::vector<std::tuple<std::uint64_t, int>> out;
    t.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
        for (int f = 0; f < 6; ++f) {
            const glm::ivec3 n = AmbientOcclusion::faceNormal(f);
            if (!t.isSolid(x + n.x, y + n.y, z + n.z))
                out.emplace_back(mortonKey(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z)), f);
        }
    });
    std::sort(out.begin(), out.end());
    return out;
}

/// Fills or clears (at random) a box of 1 to `extent` voxels per side at a
/// random place in `t` (clipped to the grid) and returns it.
Box editRandomBox(Octree& t, std::mt19937_64& rng, int extent)
{
    std::uniform_int_distribution<std::int64_t> c(0, t.size() - 1);
    const Index3 lo{c(rng), c(rng), c(rng)};
    const Box b{lo,
                {std::min(t.size() - 1, lo.x + std::int64_t(rng() % std::uint64_t(extent))),
                 std::min(t.size() - 1, lo.y + std::int64_t(rng() % std::uint64_t(extent))),
                 std::min(t.size() - 1, lo.z + std::int64_t(rng() % std::uint64_t(extent)))}};
    t.fillBox(b, rng() % 2 == 0);
    return b;
}

Octree randomScene(int levels, std::mt19937_64& rng)
{
    Octree t(levels);
    const std::int64_t n = t.size();
    std::uniform_int_distribution<std::int64_t> c(0, n - 1);
    for (int b = 0; b < 3; ++b) {
        const Index3 lo{c(rng), c(rng), c(rng)};
        const std::int64_t s = std::int64_t(rng() % std::uint64_t(n / 2));
        t.fillBox({lo, {std::min(n - 1, lo.x + s), std::min(n - 1, lo.y + s), std::min(n - 1, lo.z + s)}});
    }
    for (std::int64_t i = 0; i < n * n; ++i)
        t.setSolid(c(rng), c(rng), c(rng), rng() % 4 != 0);
    return t;
}

/// P(x >= c or z >= c) for a point uniform on the unit disk: the
/// cosine-weighted share of directions that reach the walls x = a and
/// z = a (c = a / D) of an inside corner, by midpoint integration over x.
double cornerOccluded(double c, bool twoWalls)
{
    const int steps = 200000;
    double open = 0.0;
    for (int i = 0; i < steps; ++i) {
        const double x = -1.0 + (double(i) + 0.5) * 2.0 / steps;
        if (x >= c)
            continue;
        const double h = std::sqrt(1.0 - x * x); // z in [-h, h]
        open += (twoWalls ? std::max(0.0, std::min(c, h) + h) : 2.0 * h) * (2.0 / steps);
    }
    return 1.0 - open / std::numbers::pi;
}

} // namespace

class TestAmbientOcclusion : public QObject {
    Q_OBJECT

private slots:
    void settingsAreValidated()
    {
        QVERIFY_THROWS_EXCEPTION(Error, AmbientOcclusion(settingsFor(AoMode::Rays, 0.0)));
        QVERIFY_THROWS_EXCEPTION(Error, AmbientOcclusion(settingsFor(AoMode::Rays, std::nan(""))));
        QVERIFY_THROWS_EXCEPTION(Error, AmbientOcclusion(settingsFor(AoMode::Rays, 8, 0)));
        QVERIFY_THROWS_EXCEPTION(Error, AmbientOcclusion(settingsFor(AoMode::Cones, 8, 8, 0)));
        AoSettings s;
        s.up = glm::dvec3(0.0);
        QVERIFY_THROWS_EXCEPTION(Error, AmbientOcclusion{s});
        QCOMPARE(modeFromName("cones"), AoMode::Cones);
        QCOMPARE(std::string(modeName(AoMode::Sky)), std::string("sky"));
        QVERIFY_THROWS_EXCEPTION(Error, modeFromName("sun"));
        AmbientOcclusion(settingsFor(AoMode::Sky, std::numeric_limits<double>::infinity()));
    }

    void exposedFacesMatchBruteForce()
    {
        std::mt19937_64 rng(1);
        for (int levels : {1, 2, 3, 5}) {
            const Octree t = randomScene(levels, rng);
            AmbientOcclusion ao(settingsFor(AoMode::Sky, 4));
            ao.compute(t);
            const auto expected = bruteFaces(t);
            QCOMPARE(ao.faceCount(), expected.size());
            for (std::size_t i = 0; i < expected.size(); ++i) {
                QCOMPARE(ao.faces()[i].key, std::get<0>(expected[i]));
                QCOMPARE(int(ao.faces()[i].face), std::get<1>(expected[i]));
                const Index3 v = ao.faces()[i].voxel();
                QCOMPARE(mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z)), ao.faces()[i].key);
                QVERIFY(ao.value(v, ao.faces()[i].face).has_value());
            }
        }
        // A full grid exposes only its outer faces.
        Octree full(4);
        full.fillBox(full.bounds());
        AmbientOcclusion ao(settingsFor(AoMode::Sky, 4));
        ao.compute(full);
        QCOMPARE(ao.faceCount(), std::size_t(6 * 16 * 16));
        QVERIFY(!ao.value({5, 5, 5}, 0));
        QVERIFY(ao.value({15, 5, 5}, 0));
    }

    void floorUnderAnEmptySkyIsOne()
    {
        Octree t(6);
        t.fillBox({{0, 0, 0}, {63, 5, 63}}); // top at y = 6, over the whole grid
        for (AoMode mode : {AoMode::Sky, AoMode::Rays, AoMode::Cones}) {
            AmbientOcclusion ao(settingsFor(mode, 16));
            ao.compute(t);
            int tops = 0;
            for (const auto& f : ao.faces())
                if (f.face == 2) {
                    QCOMPARE(f.value, 1.0f);
                    ++tops;
                }
            QCOMPARE(tops, 64 * 64);
            QCOMPARE(*ao.value({10, 0, 20}, 3), mode == AoMode::Sky ? 0.0f : 1.0f); // bottom faces see the grid's
            // underside: nothing below the grid occludes; the sky ray goes up into the floor
        }
    }

    void bottomOfAOneVoxelWellIsNearZero()
    {
        Octree t(6);
        t.fillBox({{0, 0, 0}, {63, 39, 63}});
        t.clearBox({{32, 8, 32}, {32, 39, 32}}); // a well 32 deep, open at the top
        const Index3 bottom{32, 7, 32};
        struct Case {
            AoMode mode;
            float lo, hi;
        };
        for (const Case c : {Case{AoMode::Rays, 0.0f, 0.01f}, Case{AoMode::Cones, 0.0f, 0.05f},
                             Case{AoMode::Sky, 1.0f, 1.0f}}) { // the sky ray goes straight out of the well
            AmbientOcclusion ao(settingsFor(c.mode, 40, 256));
            ao.compute(t);
            const float v = *ao.value(bottom, 2);
            QVERIFY2(v >= c.lo && v <= c.hi, qPrintable(QString("%1: %2").arg(modeName(c.mode)).arg(v)));
            // The well's walls are darker the deeper they are.
            if (c.mode != AoMode::Sky) {
                const float deep = *ao.value({31, 10, 32}, 0), high = *ao.value({31, 39, 32}, 0);
                QVERIFY2(deep < high,
                         qPrintable(QString("%1: %2 deep, %3 high").arg(modeName(c.mode)).arg(deep).arg(high)));
            }
        }
    }

    void insideEdgeAndCornerMatchTheCosineIntegral()
    {
        // A floor (top at y = 8) over the whole grid, a wall x >= 32 and, for
        // the corner, a wall z >= 32, both to the top of the grid. The floor
        // faces next to the wall have their centre a = 0.5 from its plane:
        // exactly the directions with d_x >= a / D (d_z too, at the corner)
        // are occluded.
        const double d = 8.0, c = 0.5 / d;
        const int k = 1024;
        for (bool corner : {false, true}) {
            Octree t(6);
            t.fillBox({{0, 0, 0}, {63, 7, 63}});
            t.fillBox({{32, 8, 0}, {63, 63, 63}});
            if (corner)
                t.fillBox({{0, 8, 32}, {63, 63, 63}});
            const double expected = 1.0 - cornerOccluded(c, corner);
            QVERIFY(std::abs(expected - (corner ? 0.2910 : 0.5398)) < 1e-3); // sanity of the integral
            // The faces: along the wall (z from 16 to 40) for the edge, the
            // one corner face for the corner.
            std::vector<Index3> faces;
            if (corner)
                faces.push_back({31, 7, 31});
            else
                for (std::int64_t z = 16; z <= 40; ++z)
                    faces.push_back({31, 7, z});
            AmbientOcclusion rays(settingsFor(AoMode::Rays, d, k));
            rays.compute(t);
            double sum = 0.0;
            const double sigma = std::sqrt(expected * (1 - expected) / k); // per face, unstratified
            for (const Index3& f : faces) {
                const double v = *rays.value(f, 2);
                QVERIFY2(
                    std::abs(v - expected) < 4 * sigma,
                    qPrintable(QString("face z %1: %2, expected %3 +- %4").arg(f.z).arg(v).arg(expected).arg(sigma)));
                sum += v;
            }
            const double mean = sum / double(faces.size());
            QVERIFY2(std::abs(mean - expected) < 4 * sigma / std::sqrt(double(faces.size())),
                     qPrintable(QString("mean %1, expected %2").arg(mean).arg(expected)));
            // Cones: exact within the near box (4 voxels), where the edge's
            // and the corner's walls are; above it a partly blocked cone
            // gets no far field, so the directions that hit a wall between
            // 4 and D = 8 voxels up count as open. Measured: 0.570 for the
            // edge (integral 0.540, 146 of the 256 directions open), 0.324
            // for the corner (0.291).
            AmbientOcclusion cones(settingsFor(AoMode::Cones, d));
            cones.compute(t);
            for (const Index3& f : faces) {
                const double v = *cones.value(f, 2);
                if (f.z == 16 || corner)
                    qInfo("cones %s: %.3f, integral %.3f", corner ? "corner" : "edge", v, expected);
                QVERIFY2(v >= expected - 0.01 && v < expected + 0.04,
                         qPrintable(QString("cones %1, expected %2").arg(v).arg(expected)));
            }
            // Within the near box (D = 4) only the 256 directions'
            // discretisation stays: within 2 percent of the integral.
            const double near = 1.0 - cornerOccluded(0.5 / 4.0, corner);
            AmbientOcclusion nearCones(settingsFor(AoMode::Cones, 4.0));
            nearCones.compute(t);
            for (const Index3& f : faces)
                QVERIFY2(std::abs(*nearCones.value(f, 2) - near) < 0.02,
                         qPrintable(QString("cones %1, expected %2").arg(*nearCones.value(f, 2)).arg(near)));
        }
    }

    // The cone mode's near field is exact: with D inside its box (4 voxels
    // in front of the face, 4.5 to each side of its centre), a face's value
    // is the fraction of the 256 directions of AmbientOcclusion.h (r^2 =
    // (i + 1/2) / 256, phi = i times the golden angle on Malley's disk)
    // along which a ray from the face's centre travels D voxels without
    // entering a solid voxel.
    void conesNearFieldEqualsItsRays()
    {
        std::mt19937_64 rng(5);
        const double d = 3.75;
        for (int scene = 0; scene < 3; ++scene) {
            Octree t(5);
            std::uniform_int_distribution<std::int64_t> c(0, 31);
            for (int i = 0; i < 2500; ++i)
                t.setSolid(c(rng), c(rng), c(rng), true);
            AmbientOcclusion ao(settingsFor(AoMode::Cones, d));
            ao.compute(t);
            const OctreeSnapshot snapshot(t);
            OctreeSnapshot::Cursor cursor;
            const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
            std::size_t checked = 0, partial = 0;
            for (const auto& face : ao.faces()) {
                if (checked++ % 7 != 0)
                    continue; // a seventh of the faces is plenty
                const Index3 v = face.voxel();
                const int axis = face.face / 2, u = (axis + 1) % 3, w = (axis + 2) % 3;
                const double sign = face.face % 2 == 0 ? 1.0 : -1.0;
                glm::dvec3 centre{double(v.x) + 0.5, double(v.y) + 0.5, double(v.z) + 0.5};
                centre[axis] += 0.5 * sign;
                int open = 0;
                for (int i = 0; i < 256; ++i) {
                    const double r2 = (i + 0.5) / 256.0, r = std::sqrt(r2), phi = golden * i;
                    glm::dvec3 dir;
                    dir[u] = r * std::cos(phi);
                    dir[w] = r * std::sin(phi);
                    dir[axis] = sign * std::sqrt(1.0 - r2);
                    if (!Raycaster::castLocal(snapshot, LocalRay(centre, dir), d, cursor))
                        ++open;
                }
                QCOMPARE(face.value, float(open) / 256.0f);
                partial += open > 0 && open < 256;
            }
            QVERIFY(partial > 100); // the scenes do occlude
        }
    }

    // Beyond the near box the cones march through the mip chain: a face on
    // a floor under a ceiling 12 voxels up sees, within D = 32, only the
    // directions with cos(theta) < 12 / 32, a cosine-weighted measure of
    // (12 / 32)^2 = 0.141; a ceiling beyond D (here 8) is not seen at all.
    void conesSeeAFarCeiling()
    {
        Octree t(6); // wide enough: a ray that meets the ceiling within D is within 30 voxels of the face
        t.fillBox({{0, 0, 0}, {63, 7, 63}});   // floor, top at y = 8
        t.fillBox({{0, 20, 0}, {63, 27, 63}}); // ceiling, bottom at y = 20
        const double expected = std::pow(12.0 / 32.0, 2.0);
        AmbientOcclusion rays(settingsFor(AoMode::Rays, 32, 256)), cones(settingsFor(AoMode::Cones, 32));
        rays.compute(t);
        cones.compute(t);
        const double r = *rays.value({32, 7, 32}, 2), c = *cones.value({32, 7, 32}, 2);
        qInfo("floor under a ceiling: rays %.3f, cones %.3f, integral %.3f", r, c, expected);
        QVERIFY2(std::abs(r - expected) < 0.07, qPrintable(QString::number(r))); // 3 sigma for K = 256
        // The mip chain's nodes (up to 8 voxels) read the ceiling from below
        // it too, so the cones see it darker: measured 0.027 (3 cones), 0.062
        // (6), between 0.02 and 0.06 for 1 to 24 cones.
        QVERIFY2(c < expected && c > expected - 0.13, qPrintable(QString::number(c)));
        AmbientOcclusion shortCones(settingsFor(AoMode::Cones, 8));
        shortCones.compute(t);
        QCOMPARE(*shortCones.value({32, 7, 32}, 2), 1.0f);
    }

    void incrementalUpdateEqualsFullRecompute_data()
    {
        QTest::addColumn<int>("mode");
        QTest::addColumn<double>("distance");
        QTest::newRow("sky") << int(AoMode::Sky) << 10.0;
        QTest::newRow("rays") << int(AoMode::Rays) << 5.0;
        QTest::newRow("cones") << int(AoMode::Cones) << 8.0;
        QTest::newRow("rays, infinite distance") << int(AoMode::Rays) << std::numeric_limits<double>::infinity();
    }
    void incrementalUpdateEqualsFullRecompute()
    {
        QFETCH(int, mode);
        QFETCH(double, distance);
        std::mt19937_64 rng(std::uint64_t(mode) * 7 + 1);
        Octree t = randomScene(6, rng);
        AmbientOcclusion incremental(settingsFor(AoMode(mode), distance, 6));
        incremental.compute(t);
        std::uniform_int_distribution<std::int64_t> c(0, t.size() - 1);
        for (int round = 0; round < 6; ++round) {
            std::vector<Box> edited;
            const int edits = 1 + int(rng() % 4);
            for (int e = 0; e < edits; ++e) {
                if (rng() % 2) {
                    const Index3 v{c(rng), c(rng), c(rng)};
                    t.setSolid(v.x, v.y, v.z, !t.isSolid(v.x, v.y, v.z));
                    edited.push_back({v, v});
                } else {
                    edited.push_back(editRandomBox(t, rng, 6));
                }
            }
            incremental.update(t, edited);
            AmbientOcclusion full(incremental.settings());
            full.compute(t);
            QCOMPARE(incremental.faceCount(), full.faceCount());
            QVERIFY2(incremental == full, qPrintable(QString("round %1").arg(round)));
        }
        // Nothing edited: nothing changes.
        const AmbientOcclusion before = incremental;
        incremental.update(t, {});
        QVERIFY(incremental == before);
    }

    void updatesComputedApartChainToTheFullResult_data() { incrementalUpdateEqualsFullRecompute_data(); }
    void updatesComputedApartChainToTheFullResult()
    {
        // The editor's order: an Update is computed from a copy of the tree
        // while more edits land; it is applied, then the next one (for the
        // edits made meanwhile, on the newer tree) is.
        QFETCH(int, mode);
        QFETCH(double, distance);
        std::mt19937_64 rng(std::uint64_t(mode) * 13 + 3);
        Octree t = randomScene(6, rng);
        AmbientOcclusion shown(settingsFor(AoMode(mode), distance, 6));
        shown.compute(t);
        const auto editSome = [&](std::vector<Box>& edited) {
            for (int e = 1 + int(rng() % 3); e > 0; --e)
                edited.push_back(editRandomBox(t, rng, 4));
        };
        std::vector<Box> first;
        editSome(first);
        for (int round = 0; round < 4; ++round) {
            const Octree copy = t;
            AmbientOcclusion::Update u = AmbientOcclusion::recompute(shown.settings(), shown.levels(), copy, first);
            std::vector<Box> meanwhile;
            editSome(meanwhile); // the tree moves on; `shown` is still readable
            QVERIFY(!u.whole || !std::isfinite(distance));
            shown.apply(std::move(u));
            AmbientOcclusion atCopy(shown.settings());
            atCopy.compute(copy);
            QVERIFY2(shown == atCopy, qPrintable(QString("round %1, first update").arg(round)));
            first = meanwhile;
        }
        shown.apply(AmbientOcclusion::recompute(shown.settings(), shown.levels(), t, first));
        AmbientOcclusion full(shown.settings());
        full.compute(t);
        QVERIFY(shown == full);
    }

    void smallEditsAcrossNodeBoundariesUpdateExactly()
    {
        // apply() looks only at the faces in the key ranges of the edit's
        // hull, split along node boundaries: edits straddling the big
        // boundaries (the centre, quarters) and at the grid's faces, in
        // every combination of axes, against a full computation.
        std::mt19937_64 rng(77);
        Octree t = randomScene(7, rng);
        AmbientOcclusion ao(settingsFor(AoMode::Sky, 3.0));
        ao.compute(t);
        const std::int64_t n = t.size();
        const std::array<std::int64_t, 5> at{0, n / 4, n / 2, 3 * n / 4, n - 2};
        int checked = 0;
        for (std::int64_t x : at)
            for (std::int64_t y : at)
                for (std::int64_t z : {at[0], at[2], at[4]}) {
                    const Box edit{{std::max<std::int64_t>(0, x - 1), std::max<std::int64_t>(0, y - 1),
                                    std::max<std::int64_t>(0, z - 1)},
                                   {x, y, z}};
                    t.fillBox(edit, (x + y + z) % 3 != 0);
                    ao.update(t, {&edit, 1});
                    if (++checked % 25 == 0) {
                        AmbientOcclusion full(ao.settings());
                        full.compute(t);
                        QVERIFY2(ao == full, qPrintable(QString("edit at %1 %2 %3").arg(x).arg(y).arg(z)));
                    }
                }
        AmbientOcclusion full(ao.settings());
        full.compute(t);
        QVERIFY(ao == full);
    }

    void applyRefusesAnUpdateOfOtherValues()
    {
        std::mt19937_64 rng(21);
        const Octree t = randomScene(5, rng);
        AmbientOcclusion ao(settingsFor(AoMode::Sky, 6.0));
        const Box edit{{1, 1, 1}, {3, 3, 3}};
        // Never computed: a recompute for levels 0 is whole and equals compute().
        AmbientOcclusion::Update whole = AmbientOcclusion::recompute(ao.settings(), 0, t, {&edit, 1});
        QVERIFY(whole.whole);
        AmbientOcclusion fresh(ao.settings());
        fresh.apply(std::move(whole));
        ao.compute(t);
        QVERIFY(fresh == ao);
        // A partial update of values never computed, other settings, other levels.
        AmbientOcclusion empty(ao.settings());
        QVERIFY_THROWS_EXCEPTION(Error,
                                 empty.apply(AmbientOcclusion::recompute(ao.settings(), t.levels(), t, {&edit, 1})));
        QCOMPARE(empty.faceCount(), std::size_t(0));
        const AmbientOcclusion before = ao;
        QVERIFY_THROWS_EXCEPTION(
            Error, ao.apply(AmbientOcclusion::recompute(settingsFor(AoMode::Sky, 7.0), t.levels(), t, {&edit, 1})));
        QVERIFY(ao == before);
        const Octree deeper(6);
        QVERIFY_THROWS_EXCEPTION(Error, AmbientOcclusion::recompute(ao.settings(), t.levels(), deeper, {&edit, 1}));
        AmbientOcclusion::Update other =
            AmbientOcclusion::recompute(ao.settings(), deeper.levels(), deeper, {&edit, 1});
        QVERIFY_THROWS_EXCEPTION(Error, ao.apply(std::move(other)));
        QVERIFY(ao == before);
        // The thread count is how, not what: an update computed on one thread applies.
        AoSettings oneThread = ao.settings();
        oneThread.threads = 1;
        ao.apply(AmbientOcclusion::recompute(oneThread, t.levels(), t, {&edit, 1}));
        QVERIFY(ao == before); // the tree did not change, so neither do the values
    }

    void influenceRadiusBoundsEveryChange_data()
    {
        QTest::addColumn<int>("mode");
        QTest::addColumn<double>("distance");
        QTest::newRow("sky") << int(AoMode::Sky) << 6.0;
        QTest::newRow("rays") << int(AoMode::Rays) << 4.0;
        QTest::newRow("cones") << int(AoMode::Cones) << 8.0;
    }
    void influenceRadiusBoundsEveryChange()
    {
        // After one voxel edit, every face that appears, disappears or
        // changes value lies within influenceRadius() of it (and the radius
        // is not absurdly loose: some change reaches past a third of it).
        QFETCH(int, mode);
        QFETCH(double, distance);
        std::mt19937_64 rng(std::uint64_t(mode) + 40);
        Octree t = randomScene(6, rng);
        AmbientOcclusion before(settingsFor(AoMode(mode), distance, 4));
        before.compute(t);
        const std::int64_t r = before.influenceRadius();
        std::int64_t farthest = 0;
        std::uniform_int_distribution<std::int64_t> c(0, t.size() - 1);
        for (int edit = 0; edit < 12; ++edit) {
            const Index3 v{c(rng), c(rng), c(rng)};
            t.setSolid(v.x, v.y, v.z, !t.isSolid(v.x, v.y, v.z));
            AmbientOcclusion after(before.settings());
            after.compute(t);
            std::map<std::pair<std::uint64_t, int>, float> a, b;
            for (const auto& f : before.faces())
                a[{f.key, f.face}] = f.value;
            for (const auto& f : after.faces())
                b[{f.key, f.face}] = f.value;
            const auto check = [&](const std::map<std::pair<std::uint64_t, int>, float>& x,
                                   const std::map<std::pair<std::uint64_t, int>, float>& y) {
                for (const auto& [k, value] : x) {
                    const auto it = y.find(k);
                    if (it != y.end() && it->second == value)
                        continue;
                    const Index3 w = AmbientOcclusion::Face{k.first, std::uint8_t(k.second), 0}.voxel();
                    const std::int64_t dist = std::max({std::abs(w.x - v.x), std::abs(w.y - v.y), std::abs(w.z - v.z)});
                    farthest = std::max(farthest, dist);
                    QVERIFY2(dist <= r, qPrintable(QString("changed at distance %1 > %2").arg(dist).arg(r)));
                }
            };
            check(a, b);
            check(b, a);
            before = after;
        }
        QVERIFY2(farthest * 3 > r, qPrintable(QString("farthest change %1, radius %2").arg(farthest).arg(r)));
    }

    void resultsDoNotDependOnThreads()
    {
        std::mt19937_64 rng(11);
        const Octree t = randomScene(6, rng);
        for (AoMode mode : {AoMode::Rays, AoMode::Cones}) {
            AoSettings s = settingsFor(mode, 6, 8);
            s.threads = 1;
            AmbientOcclusion one(s);
            one.compute(t);
            s.threads = 4;
            AmbientOcclusion four(s);
            four.compute(t);
            QVERIFY(std::equal(one.faces().begin(), one.faces().end(), four.faces().begin(), four.faces().end()));
            for (const auto& f : one.faces())
                QVERIFY(f.value >= 0.0f && f.value <= 1.0f);
        }
        // Another seed gives other ray samples.
        AoSettings s = settingsFor(AoMode::Rays, 6, 8);
        AmbientOcclusion a(s);
        a.compute(t);
        s.seed = 2;
        AmbientOcclusion b(s);
        b.compute(t);
        QVERIFY(!std::equal(a.faces().begin(), a.faces().end(), b.faces().begin(), b.faces().end()));
    }

    void reportsProgressAndCancels()
    {
        std::mt19937_64 rng(5);
        const Octree t = randomScene(6, rng);
        AmbientOcclusion ao(settingsFor(AoMode::Rays, 6, 16));
        std::vector<double> seen;
        ao.compute(t, [&](double f) {
            seen.push_back(f);
            return true;
        });
        QVERIFY(!seen.empty());
        QCOMPARE(seen.back(), 1.0);
        QVERIFY(std::is_sorted(seen.begin(), seen.end()));
        const AmbientOcclusion before = ao;
        Octree other = t;
        other.fillBox({{0, 0, 0}, {20, 20, 20}});
        int calls = 0;
        try {
            ao.compute(other, [&](double) { return ++calls < 2; });
            QFAIL("not cancelled");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Cancelled);
        }
        QVERIFY(ao == before);
        Box edit{{0, 0, 0}, {20, 20, 20}};
        QVERIFY_THROWS_EXCEPTION(Error, ao.update(other, {&edit, 1}, [](double) { return false; }));
        QVERIFY(ao == before);
        Octree wrong(5);
        QVERIFY_THROWS_EXCEPTION(Error, ao.update(wrong, {&edit, 1}));
    }

    void sectionRoundTrips()
    {
        std::mt19937_64 rng(9);
        const Octree t = randomScene(5, rng);
        AoSettings s = settingsFor(AoMode::Cones, 7.5, 3, 9);
        s.seed = 0xFEEDull;
        s.up = {0.0, 0.0, -1.0};
        AmbientOcclusion ao(s);
        ao.compute(t);
        const std::vector<std::uint8_t> bytes = ao.encode();
        QCOMPARE(bytes.size(), 72 + 4 * ao.faceCount());
        const AmbientOcclusion back = AmbientOcclusion::decode(bytes, t);
        QVERIFY(back == ao);
        QCOMPARE(back.settings().seed, s.seed);
        // Damage is a Format error, never a crash.
        const auto expectFormat = [&](std::vector<std::uint8_t> b, const Octree& tree) {
            try {
                AmbientOcclusion::decode(b, tree);
                return false;
            } catch (const Error& e) {
                return e.kind() == Error::Kind::Format;
            }
        };
        QVERIFY(expectFormat({bytes.begin(), bytes.begin() + 10}, t));
        QVERIFY(expectFormat({bytes.begin(), bytes.end() - 4}, t));
        auto b = bytes;
        b[0] = 3; // version
        QVERIFY(expectFormat(b, t));
        b[0] = 0;
        QVERIFY(expectFormat(b, t));
        // Version 1 cone values are stale (an older algorithm): refused, and
        // not current; the same bytes as rays values are current.
        b[0] = 1;
        QVERIFY(AmbientOcclusion::isCurrent(bytes));
        QVERIFY(!AmbientOcclusion::isCurrent(b));
        QVERIFY(expectFormat(b, t));
        b[4] = std::uint8_t(AoMode::Rays);
        QVERIFY(AmbientOcclusion::isCurrent(b));
        QCOMPARE(AmbientOcclusion::decode(b, t).faces().size(), ao.faceCount());
        b = bytes;
        b[4] = 7; // mode
        QVERIFY(expectFormat(b, t));
        b = bytes;
        b[16 + 7] = 0xFF; // distance NaN
        QVERIFY(expectFormat(b, t));
        b = bytes;
        b[72 + 3] = 0x7F; // a value out of range
        QVERIFY(expectFormat(b, t));
        Octree edited = t;
        edited.setSolid(0, 0, 0, !t.isSolid(0, 0, 0));
        QVERIFY(expectFormat(bytes, edited)); // faces no longer match
        QVERIFY(expectFormat(bytes, Octree(6)));
    }

    void matchesOnlyTheTreeComputedFor()
    {
        std::mt19937_64 rng(11);
        const Octree t = randomScene(5, rng);
        AmbientOcclusion ao(settingsFor(AoMode::Sky, 4.0));
        QVERIFY(!ao.matches(t)); // never computed
        ao.compute(t);
        QVERIFY(ao.matches(t));
        Octree edited = t;
        edited.setSolid(3, 4, 5, !t.isSolid(3, 4, 5));
        QVERIFY(!ao.matches(edited));
        QVERIFY(!ao.matches(Octree(6)));
        // Same face count, other faces: one voxel moved.
        Octree a(4), b(4);
        a.setSolid(1, 1, 1, true);
        b.setSolid(2, 2, 2, true);
        AmbientOcclusion ofA(settingsFor(AoMode::Sky, 4.0));
        ofA.compute(a);
        QCOMPARE(ofA.faceCount(), std::size_t(6));
        QVERIFY(ofA.matches(a));
        QVERIFY(!ofA.matches(b));
    }

    // A section claiming few faces for a tree with a vast surface (a full
    // 21-level grid has 6 * 4^20 faces) is refused without enumerating it.
    void decodeDoesNotEnumerateAHugeSurface()
    {
        AmbientOcclusion none(settingsFor(AoMode::Sky, 4.0));
        none.compute(Octree(21));
        QCOMPARE(none.faceCount(), std::size_t(0));
        Octree full(21);
        full.fillBox(full.bounds());
        try {
            AmbientOcclusion::decode(none.encode(), full);
            QFAIL("decode did not throw");
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::Format);
            QVERIFY2(QString(e.what()).contains("more exposed faces"), e.what());
        }
        QVERIFY(!none.matches(full));
    }
};

QTEST_APPLESS_MAIN(TestAmbientOcclusion)
#include "TestAmbientOcclusion.moc"
