// Tests for voxtree/LocalRay.h: normalisation, parallel components, errors,
// the crossing formula's monotonicity, voxelAfter against its definition,
// and world conversion with Coord.h's boundary rule.
#include <voxtree/Error.h>
#include <voxtree/LocalRay.h>

#include <QTest>

#include <glm/geometric.hpp>

#include <cfloat>
#include <cmath>
#include <limits>
#include <random>

using namespace voxtree;

class TestLocalRay : public QObject {
    Q_OBJECT

private slots:
    void normalisesTheDirection()
    {
        const LocalRay r({1, 2, 3}, {0, 3, -4});
        QCOMPARE(r.direction(), glm::dvec3(0, 0.6, -0.8));
        QVERIFY(r.parallel(0) && !r.parallel(1) && !r.parallel(2));
        QCOMPARE(r.step(0), 0);
        QCOMPARE(r.step(1), 1);
        QCOMPARE(r.step(2), -1);
        QCOMPARE(r.at(5.0), glm::dvec3(1, 5, -1));
        // Huge and tiny components: no overflow, no underflow into NaN.
        const LocalRay big({0, 0, 0}, {1e308, 1e308, 0});
        QVERIFY(std::abs(glm::length(big.direction()) - 1.0) < 1e-15);
        const LocalRay tiny({0, 0, 0}, {4e-320, 0, -4e-320});
        QVERIFY(std::abs(glm::length(tiny.direction()) - 1.0) < 1e-15);
        // A component too small for its reciprocal is parallel.
        const LocalRay almost({0, 0, 0}, {1, 1e-310, 0});
        QVERIFY(almost.parallel(1));
        QCOMPARE(almost.direction().y, 0.0);
    }

    void badRaysThrow()
    {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        const double inf = std::numeric_limits<double>::infinity();
        QVERIFY_THROWS_EXCEPTION(Error, LocalRay({0, 0, 0}, {0, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, LocalRay({0, 0, 0}, {0, nan, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, LocalRay({0, 0, 0}, {inf, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, LocalRay({nan, 0, 0}, {1, 0, 0}));
        QVERIFY_THROWS_EXCEPTION(Error, LocalRay({0, 0, 2 * LocalRay::kMaxOrigin}, {1, 0, 0}));
        try {
            LocalRay({0, 0, 2 * LocalRay::kMaxOrigin}, {1, 0, 0});
        } catch (const Error& e) {
            QCOMPARE(e.kind(), Error::Kind::OutOfRange);
        }
        QVERIFY_THROWS_EXCEPTION(Error, LocalRay::fromWorld(GridFrame(1.0, {}), {0, inf, 0}, {1, 0, 0}));
    }

    void crossingsAreMonotonicAndDistinct()
    {
        std::mt19937_64 rng(5);
        std::uniform_real_distribution<double> pos(-LocalRay::kMaxOrigin, LocalRay::kMaxOrigin);
        std::normal_distribution<double> g;
        for (int i = 0; i < 2000; ++i) {
            const LocalRay r({pos(rng), pos(rng), pos(rng)}, {g(rng), g(rng), g(rng)});
            for (int a = 0; a < 3; ++a) {
                const std::int64_t b = std::int64_t(std::floor(r.origin()[a])) + std::int64_t(rng() % 2000) - 1000;
                const double t0 = r.crossing(a, b), t1 = r.crossing(a, b + 1);
                QVERIFY(r.step(a) > 0 ? t0 < t1 : t0 > t1);
            }
        }
    }

    void voxelAfterFollowsItsDefinition()
    {
        // The voxel after t on an axis is the one whose [entry, exit) holds t.
        std::mt19937_64 rng(9);
        std::uniform_real_distribution<double> pos(-50, 50);
        std::normal_distribution<double> g;
        for (int i = 0; i < 3000; ++i) {
            glm::dvec3 o{pos(rng), pos(rng), pos(rng)};
            if (i % 3 == 0)
                o = glm::dvec3(std::round(o.x), std::round(o.y * 2) / 2, o.z);
            const LocalRay r(o, {g(rng), i % 5 == 0 ? 0.0 : g(rng), g(rng)});
            const double t = i % 4 == 0 ? std::abs(r.crossing(0, std::int64_t(rng() % 40) - 20)) : std::abs(pos(rng));
            for (int a = 0; a < 3; ++a) {
                const std::int64_t v = r.voxelAfter(a, t, -200, 200);
                if (r.parallel(a)) {
                    QCOMPARE(double(v), std::floor(o[a]));
                    continue;
                }
                if (v == -200 || v == 200)
                    continue; // clamped: the true voxel is outside the range searched
                QVERIFY(r.entryTime(a, v) <= t);
                QVERIFY(t < r.exitTime(a, v));
            }
        }
        // On a face plane at t = 0: the voxel moved into.
        const LocalRay up({3.0, 0.5, 0.5}, {1, 0, 0}), down({3.0, 0.5, 0.5}, {-1, 0, 0});
        QCOMPARE(up.voxelAfter(0, 0.0, -10, 10), std::int64_t(3));
        QCOMPARE(down.voxelAfter(0, 0.0, -10, 10), std::int64_t(2));
        // Clamped to the range given.
        QCOMPARE(up.voxelAfter(0, 100.0, -10, 10), std::int64_t(10));
    }

    void fromWorldUsesTheFrameAndCoordRule()
    {
        const GridFrame f(0.1, {-30, 5, 1'000'000'000});
        const LocalRay r = LocalRay::fromWorld(f, {-3.0 + 0.3, 0.5 + 0.05, 1e8 + 0.25}, {0, 0, 2});
        QCOMPARE(r.origin().x, 3.0); // 0.3 m in 0.1 m voxels is exactly on boundary 3
        QVERIFY(std::abs(r.origin().y - 0.5) < 1e-9);
        QVERIFY(std::abs(r.origin().z - 2.5) < 1e-6);
        QCOMPARE(r.direction(), glm::dvec3(0, 0, 1));
        // Every voxel's min corner converts to exactly that index, as
        // GridFrame::localIndex says.
        std::mt19937_64 rng(2);
        for (int i = 0; i < 1000; ++i) {
            const Index3 v{std::int64_t(rng() % 1000), std::int64_t(rng() % 1000), std::int64_t(rng() % 1000)};
            const glm::dvec3 w = f.voxelMin(v);
            const LocalRay q = LocalRay::fromWorld(f, w, {1, 1, 1});
            QCOMPARE(q.origin(), glm::dvec3(double(v.x), double(v.y), double(v.z)));
            QCOMPARE(f.localIndex(w).value(), v);
        }
    }
};

QTEST_APPLESS_MAIN(TestLocalRay)
#include "TestLocalRay.moc"
