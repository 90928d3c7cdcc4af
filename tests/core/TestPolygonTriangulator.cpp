// Tests voxtree/PolygonTriangulator.h: convex polygons keep the plain fan,
// concave simple ones (random star-shaped outlines in random planes, far
// from the origin too, combs, an outline touching itself) are covered
// exactly with the polygon's winding, and degenerate, self-intersecting and
// huge ones still give n - 2 triangles quickly.
#include <voxtree/PolygonTriangulator.h>

#include <QtTest>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/vec2.hpp>

#include <cmath>
#include <numbers>
#include <random>

using namespace voxtree;
using Method = PolygonTriangulator::Method;

namespace {

double shoelace(const std::vector<glm::dvec2>& p)
{
    double a = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const glm::dvec2& q = p[i];
        const glm::dvec2& r = p[(i + 1) % p.size()];
        a += q.x * r.y - r.x * q.y;
    }
    return 0.5 * a;
}

bool insidePolygon(const glm::dvec2& c, const std::vector<glm::dvec2>& p)
{
    bool in = false;
    for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++)
        if ((p[i].y > c.y) != (p[j].y > c.y) && c.x < (p[j].x - p[i].x) * (c.y - p[i].y) / (p[j].y - p[i].y) + p[i].x)
            in = !in;
    return in;
}

/// A plane embedding: 2D outline -> 3D corners, and its unit normal.
struct Plane {
    glm::dvec3 origin, u, v;
    glm::dvec3 normal() const { return glm::normalize(glm::cross(u, v)); }
    std::vector<glm::dvec3> embed(const std::vector<glm::dvec2>& p) const
    {
        std::vector<glm::dvec3> out;
        for (const glm::dvec2& q : p)
            out.push_back(origin + q.x * u + q.y * v);
        return out;
    }
};

Plane randomPlane(std::mt19937_64& rng, double far)
{
    std::normal_distribution<double> g;
    const glm::dvec3 n = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
    const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(helper, n));
    return {far * glm::dvec3(1.0, -2.0, 0.5), u, glm::cross(n, u)};
}

/// A simple polygon: one corner at a random angle in each of n equal
/// sectors (so every gap is under half a turn and the outline winds once,
/// counter-clockwise, round the origin), at random radii: star-shaped, so
/// simple, and usually concave.
std::vector<glm::dvec2> randomStar(std::mt19937_64& rng, std::size_t n)
{
    std::uniform_real_distribution<double> jitter(0.0, 0.9), radius(0.15, 1.0);
    std::vector<glm::dvec2> p;
    for (std::size_t k = 0; k < n; ++k) {
        const double a = (double(k) + jitter(rng)) * 2.0 * std::numbers::pi / double(n);
        const double r = radius(rng);
        p.push_back({r * std::cos(a), r * std::sin(a)});
    }
    return p;
}

/// Checks the split of a simple counter-clockwise outline embedded in
/// `plane`: n - 2 triangles, each wound like the polygon and inside it, and
/// together covering exactly its area.
void checkCovers(const std::vector<glm::dvec2>& outline, const Plane& plane,
                 const std::vector<PolygonTriangulator::Corners>& tris)
{
    QCOMPARE(tris.size(), outline.size() - 2);
    const double area = shoelace(outline);
    QVERIFY(area > 0.0);
    double sum = 0.0;
    const std::vector<glm::dvec3> c = plane.embed(outline);
    for (const auto& t : tris) {
        for (const std::uint32_t k : t)
            QVERIFY(k < outline.size());
        const double twice = glm::dot(glm::cross(c[t[1]] - c[t[0]], c[t[2]] - c[t[0]]), plane.normal());
        QVERIFY2(twice >= -1e-9 * area, "a triangle is wound against the polygon");
        sum += 0.5 * twice;
        const glm::dvec2 centre = (outline[t[0]] + outline[t[1]] + outline[t[2]]) / 3.0;
        if (twice > 1e-9 * area)
            QVERIFY2(insidePolygon(centre, outline), "a triangle lies outside the polygon");
    }
    QVERIFY2(std::abs(sum - area) <= 1e-6 * area, qPrintable(QString("area %1 vs %2").arg(sum).arg(area)));
}

} // namespace

class TestPolygonTriangulator : public QObject {
    Q_OBJECT

private slots:
    void fewerThanThreeCornersGiveNothing()
    {
        std::vector<PolygonTriangulator::Corners> out;
        const std::vector<glm::dvec3> two{{0, 0, 0}, {1, 0, 0}};
        QCOMPARE(PolygonTriangulator::triangulate(two, out), Method::Fallback);
        QVERIFY(out.empty());
    }

    void triangleIsKept()
    {
        std::vector<PolygonTriangulator::Corners> out;
        const std::vector<glm::dvec3> t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
        QCOMPARE(PolygonTriangulator::triangulate(t, out), Method::Triangle);
        QCOMPARE(out.size(), std::size_t(1));
        QCOMPARE(out[0], (PolygonTriangulator::Corners{0, 1, 2}));
    }

    void convexIsTheFanFromCornerZero()
    {
        std::vector<glm::dvec3> hex;
        for (int k = 0; k < 6; ++k)
            hex.push_back({std::cos(k * std::numbers::pi / 3), std::sin(k * std::numbers::pi / 3), 2.0});
        std::vector<PolygonTriangulator::Corners> out;
        QCOMPARE(PolygonTriangulator::triangulate(hex, out), Method::Fan);
        const std::vector<PolygonTriangulator::Corners> fan{{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
        QCOMPARE(out, fan);
        // Collinear corners on a square's side do not make it concave.
        const std::vector<glm::dvec3> square{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}};
        out.clear();
        QCOMPARE(PolygonTriangulator::triangulate(square, out), Method::Fan);
        QCOMPARE(out.size(), std::size_t(3));
    }

    void concaveLIsEarClipped_data()
    {
        QTest::addColumn<int>("start");
        for (int s = 0; s < 6; ++s)
            QTest::addRow("start at corner %d", s) << s;
    }
    void concaveLIsEarClipped()
    {
        QFETCH(int, start);
        const std::vector<glm::dvec2> l0{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
        std::vector<glm::dvec2> l;
        for (std::size_t k = 0; k < l0.size(); ++k)
            l.push_back(l0[(k + std::size_t(start)) % l0.size()]);
        const Plane plane{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
        std::vector<PolygonTriangulator::Corners> out;
        QCOMPARE(PolygonTriangulator::triangulate(plane.embed(l), out), Method::EarClip);
        checkCovers(l, plane, out);
        // Clockwise seen from +z (the same L facing -z): still exact.
        std::reverse(l.begin(), l.end());
        const Plane flipped{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}};
        std::vector<glm::dvec2> swapped;
        for (const glm::dvec2& q : l)
            swapped.push_back({q.y, q.x});
        out.clear();
        QCOMPARE(PolygonTriangulator::triangulate(flipped.embed(swapped), out), Method::EarClip);
        checkCovers(swapped, flipped, out);
    }

    void randomSimplePolygonsAreCoveredExactly_data()
    {
        QTest::addColumn<int>("corners");
        QTest::addColumn<double>("far");
        for (const int n : {4, 5, 7, 12, 33, 100, 513})
            for (const double far : {0.0, 1e6})
                QTest::addRow("n=%d far=%g", n, far) << n << far;
    }
    void randomSimplePolygonsAreCoveredExactly()
    {
        QFETCH(int, corners);
        QFETCH(double, far);
        std::mt19937_64 rng(std::uint64_t(corners) * 7919u + (far > 0 ? 1u : 0u));
        int concave = 0;
        for (int trial = 0; trial < 60; ++trial) {
            const std::vector<glm::dvec2> outline = randomStar(rng, std::size_t(corners));
            const Plane plane = randomPlane(rng, far);
            std::vector<PolygonTriangulator::Corners> out;
            const Method m = PolygonTriangulator::triangulate(plane.embed(outline), out);
            QVERIFY(m == Method::Fan || m == Method::EarClip);
            concave += m == Method::EarClip;
            checkCovers(outline, plane, out);
        }
        if (corners >= 7)
            QVERIFY(concave > 0); // the generator does make concave ones
    }

    void combWithManyReflexCorners()
    {
        // 400 teeth: 1602 corners, 800 of them reflex.
        std::vector<glm::dvec2> comb{{0, 0}};
        const int teeth = 400;
        comb.push_back({2.0 * teeth, 0});
        for (int t = teeth - 1; t >= 0; --t) {
            comb.push_back({2.0 * t + 2.0, 5});
            comb.push_back({2.0 * t + 1.0, 5});
            comb.push_back({2.0 * t + 1.0, 1});
            comb.push_back({2.0 * t, 1});
        }
        const Plane plane{{3, 4, 5}, {0, 0, 1}, {1, 0, 0}};
        std::vector<PolygonTriangulator::Corners> out;
        QCOMPARE(PolygonTriangulator::triangulate(plane.embed(comb), out), Method::EarClip);
        checkCovers(comb, plane, out);
    }

    void outlineTouchingItselfAtABridge()
    {
        // A square with a square hole, joined by a bridge along y = 0: the
        // bridge's two ends appear twice each.
        const std::vector<glm::dvec2> keyhole{{0, -3}, {3, -3},  {3, 3},  {-3, 3}, {-3, -3}, {0, -3},
                                              {0, -1}, {-1, -1}, {-1, 1}, {1, 1},  {1, -1},  {0, -1}};
        const Plane plane{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
        std::vector<PolygonTriangulator::Corners> out;
        const Method m = PolygonTriangulator::triangulate(plane.embed(keyhole), out);
        QVERIFY(m == Method::EarClip);
        QCOMPARE(out.size(), keyhole.size() - 2);
        double sum = 0.0;
        const auto c = plane.embed(keyhole);
        for (const auto& t : out)
            sum += 0.5 * glm::cross(c[t[1]] - c[t[0]], c[t[2]] - c[t[0]]).z;
        QCOMPARE(sum, 36.0 - 4.0);
    }

    void degenerateAndSelfIntersectingStillGiveNMinusTwo()
    {
        std::vector<PolygonTriangulator::Corners> out;
        // A bow-tie: zero vector area.
        const std::vector<glm::dvec3> bowtie{{0, 0, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}};
        QCOMPARE(PolygonTriangulator::triangulate(bowtie, out), Method::Fallback);
        QCOMPARE(out.size(), std::size_t(2));
        // All corners on one line.
        const std::vector<glm::dvec3> line{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {1, 1, 1}};
        out.clear();
        QCOMPARE(PolygonTriangulator::triangulate(line, out), Method::Fallback);
        QCOMPARE(out.size(), std::size_t(3));
        // A figure eight with one loop bigger than the other: not simple, and
        // concave at the crossing.
        const std::vector<glm::dvec3> eight{{0, 0, 0},  {2, 2, 0},  {2, -2, 0}, {0, 0, 0},
                                            {-1, 1, 0}, {-2, 0, 0}, {-1, -1, 0}};
        out.clear();
        const Method m = PolygonTriangulator::triangulate(eight, out);
        QVERIFY(m == Method::EarClip || m == Method::Fallback);
        QCOMPARE(out.size(), std::size_t(5));
        // A non-planar "polygon" (a crown): n - 2 triangles from its corners.
        std::vector<glm::dvec3> crown;
        for (int k = 0; k < 12; ++k)
            crown.push_back({std::cos(k * std::numbers::pi / 6) * (k % 2 ? 0.4 : 1.0),
                             std::sin(k * std::numbers::pi / 6) * (k % 2 ? 0.4 : 1.0), k % 2 ? 1.0 : 0.0});
        out.clear();
        PolygonTriangulator::triangulate(crown, out);
        QCOMPARE(out.size(), std::size_t(10));
        for (const auto& t : out)
            for (const std::uint32_t k : t)
                QVERIFY(k < crown.size());
    }

    void hugeConcavePolygonIsFannedNotClipped()
    {
        // Over kMaxEarClipCorners: a fan, in linear time (a hostile file
        // could otherwise make the quadratic clipper run for hours).
        const std::size_t n = PolygonTriangulator::kMaxEarClipCorners + 2;
        std::vector<glm::dvec3> zigzag;
        for (std::size_t k = 0; k < n - 2; ++k)
            zigzag.push_back({double(k), k % 2 ? 1.0 : 0.5, 0.0});
        zigzag.push_back({double(n), 3.0, 0.0});
        zigzag.push_back({-1.0, 3.0, 0.0});
        std::vector<PolygonTriangulator::Corners> out;
        QCOMPARE(PolygonTriangulator::triangulate(zigzag, out), Method::Fallback);
        QCOMPARE(out.size(), n - 2);
    }
};

QTEST_APPLESS_MAIN(TestPolygonTriangulator)
#include "TestPolygonTriangulator.moc"
