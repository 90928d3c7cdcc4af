// Tests voxtree/Voxelizer.h: the conservative mode against an independent
// brute-force reference, exact cube counts, far-from-origin shifts, thin
// mode without 6-connected leaks, solid volume convergence and the inside
// methods, budgets, progress, cancel and threads.
#include <voxtree/Error.h>
#include <voxtree/TriangleVoxelTest.h>
#include <voxtree/Voxelizer.h>

#include <QtTest>

#include "Icosphere.h"

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <array>
#include <cfloat>
#include <cmath>
#include <deque>
#include <random>
#include <set>

using namespace voxtree;
using voxtree::testing::icosphere;

namespace {

using VoxelSet = std::set<Index3>;

// ------------------------------------------------------------ mesh builders

TriangleMesh box(glm::dvec3 lo, glm::dvec3 hi)
{
    TriangleMesh m;
    for (int i = 0; i < 8; ++i)
        m.addVertex({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
    // Outward faces, two triangles each.
    const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {1, 3, 7, 5}, {0, 4, 6, 2}};
    for (const auto& f : q) {
        m.addTriangle(std::uint32_t(f[0]), std::uint32_t(f[1]), std::uint32_t(f[2]));
        m.addTriangle(std::uint32_t(f[0]), std::uint32_t(f[2]), std::uint32_t(f[3]));
    }
    return m;
}

TriangleMesh soup(int count, double extent, unsigned seed, double minSize, double maxSize)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(0.0, extent), size(minSize, maxSize), dir(-1.0, 1.0);
    TriangleMesh m;
    for (int i = 0; i < count; ++i) {
        const glm::dvec3 a{pos(rng), pos(rng), pos(rng)};
        const std::uint32_t ia = m.addVertex(a);
        const std::uint32_t ib = m.addVertex(a + glm::dvec3(dir(rng), dir(rng), dir(rng)) * size(rng));
        const std::uint32_t ic = m.addVertex(a + glm::dvec3(dir(rng), dir(rng), dir(rng)) * size(rng));
        m.addTriangle(ia, ib, ic);
    }
    return m;
}

TriangleMesh triangles(const std::vector<std::array<glm::dvec3, 3>>& ts)
{
    TriangleMesh m;
    for (const auto& t : ts)
        m.addTriangle(m.addVertex(t[0]), m.addVertex(t[1]), m.addVertex(t[2]));
    return m;
}

// ------------------------------------------------------- independent checks

/// Global indices of the solid voxels of a result.
VoxelSet globalVoxels(const Voxelizer::Result& r)
{
    VoxelSet s;
    const GridFrame& f = r.grid.frame();
    r.grid.tree().forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
        s.insert(f.toGlobal({x, y, z}));
    });
    return s;
}

/// Reference triangle/box overlap, written independently of the library:
/// world coordinates, the box given by its 8 corners, and all 13 axes
/// projected corner by corner. Exact for the dyadic sizes the tests use.
bool referenceOverlap(const std::array<glm::dvec3, 3>& t, const glm::dvec3& lo, const glm::dvec3& hi)
{
    std::vector<glm::dvec3> axes{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const glm::dvec3 e[3] = {t[1] - t[0], t[2] - t[1], t[0] - t[2]};
    axes.push_back(glm::cross(e[0], e[1]));
    for (const auto& ei : e)
        for (int k = 0; k < 3; ++k)
            axes.push_back(glm::cross(ei, glm::dvec3(k == 0, k == 1, k == 2)));
    for (const auto& a : axes) {
        double tmin = INFINITY, tmax = -INFINITY, bmin = INFINITY, bmax = -INFINITY;
        for (const auto& p : t) {
            tmin = std::min(tmin, glm::dot(a, p));
            tmax = std::max(tmax, glm::dot(a, p));
        }
        for (int c = 0; c < 8; ++c) {
            const glm::dvec3 q{c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z};
            bmin = std::min(bmin, glm::dot(a, q));
            bmax = std::max(bmax, glm::dot(a, q));
        }
        if (tmax < bmin || bmax < tmin)
            return false;
    }
    return true;
}

VoxelSet referenceConservative(const TriangleMesh& m, double s)
{
    VoxelSet out;
    const TriangleMesh::Bounds b = m.bounds();
    const auto lo = glm::floor(b.min / s) - 2.0, hi = glm::floor(b.max / s) + 2.0;
    for (double z = lo.z; z <= hi.z; ++z)
        for (double y = lo.y; y <= hi.y; ++y)
            for (double x = lo.x; x <= hi.x; ++x) {
                const glm::dvec3 vlo = glm::dvec3(x, y, z) * s, vhi = glm::dvec3(x + 1, y + 1, z + 1) * s;
                for (const auto& tri : m.triangles()) {
                    const std::array<glm::dvec3, 3> t{m.vertices()[tri[0]], m.vertices()[tri[1]], m.vertices()[tri[2]]};
                    if (referenceOverlap(t, vlo, vhi)) {
                        out.insert({std::int64_t(x), std::int64_t(y), std::int64_t(z)});
                        break;
                    }
                }
            }
    return out;
}

/// Thin mode by its definition: every voxel of each triangle's bounds
/// whose box the triangle meets and whose diamond it meets (1e-9 voxels of
/// slack), with the vertices in `r`'s local voxel units as the Voxelizer
/// puts them (a coordinate within 4 ulps of a voxel plane put on it).
VoxelSet referenceThin(const TriangleMesh& m, const Voxelizer::Result& r)
{
    const GridFrame& f = r.grid.frame();
    const double s = f.voxelSize();
    const glm::dvec3 o = f.originWorld();
    const std::int64_t og[3] = {f.origin().x, f.origin().y, f.origin().z};
    const auto local = [&](const glm::dvec3& p) {
        glm::dvec3 l;
        for (int k = 0; k < 3; ++k) {
            const double q = p[k] / s, n = std::nearbyint(q);
            l[k] = std::abs(q - n) <= 4.0 * DBL_EPSILON * std::max(1.0, std::abs(q)) && std::abs(n) < 0x1p52
                       ? double(std::int64_t(n) - og[k])
                       : (p[k] - o[k]) / s;
        }
        return l;
    };
    VoxelSet out;
    for (const auto& tri : m.triangles()) {
        const TriangleVoxelTest t(local(m.vertices()[tri[0]]), local(m.vertices()[tri[1]]),
                                  local(m.vertices()[tri[2]]));
        std::int64_t lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::int64_t(std::ceil(std::min({t.vertex(0)[k], t.vertex(1)[k], t.vertex(2)[k]}))) - 1;
            hi[k] = std::int64_t(std::floor(std::max({t.vertex(0)[k], t.vertex(1)[k], t.vertex(2)[k]})));
        }
        for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
            for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
                for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
                    const glm::dvec3 c{double(x) + 0.5, double(y) + 0.5, double(z) + 0.5};
                    if (t.overlapsBox(c) && t.overlapsDiamond(t.relative(c), 1e-9))
                        out.insert(f.toGlobal({x, y, z}));
                }
    }
    return out;
}

/// Flood fill over 6-neighbours from outside the grid; true when it reaches
/// any voxel in `inside` (local indices).
bool leaks(const Voxelizer::Result& r, const std::vector<Index3>& inside)
{
    const Octree& t = r.grid.tree();
    const std::int64_t n = t.size() + 2; // one empty layer all around
    std::vector<char> seen(std::size_t(n * n * n), 0);
    const auto at = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
        return std::size_t(((z + 1) * n + (y + 1)) * n + (x + 1));
    };
    std::deque<Index3> q{{-1, -1, -1}};
    seen[at(-1, -1, -1)] = 1;
    while (!q.empty()) {
        const Index3 p = q.front();
        q.pop_front();
        const Index3 d[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (const Index3& o : d) {
            const Index3 c = p + o;
            if (c.x < -1 || c.y < -1 || c.z < -1 || c.x > n - 2 || c.y > n - 2 || c.z > n - 2)
                continue;
            if (seen[at(c.x, c.y, c.z)] || t.isSolid(c.x, c.y, c.z))
                continue;
            seen[at(c.x, c.y, c.z)] = 1;
            q.push_back(c);
        }
    }
    for (const Index3& p : inside)
        if (seen[at(p.x, p.y, p.z)])
            return true;
    return false;
}

Voxelizer::Options opts(Voxelizer::Mode mode, double size, unsigned threads = 2)
{
    Voxelizer::Options o;
    o.mode = mode;
    o.voxelSize = size;
    o.threads = threads;
    return o;
}

std::uint64_t cubeConservative(double a, double b, double s)
{
    // Voxel i meets [a, b] iff ceil(a/s) - 1 <= i <= floor(b/s); it lies in
    // the open interior iff floor(a/s) + 1 <= i <= ceil(b/s) - 2. The
    // quotients are snapped as the library does for decimal input.
    const auto q = [&](double v) {
        const double x = v / s, n = std::nearbyint(x);
        return std::abs(x - n) <= 4 * DBL_EPSILON * std::max(1.0, std::abs(x)) ? n : x;
    };
    const double outer = std::floor(q(b)) - (std::ceil(q(a)) - 1) + 1;
    const double inner = std::max(0.0, (std::ceil(q(b)) - 2) - (std::floor(q(a)) + 1) + 1);
    return std::uint64_t(outer * outer * outer - inner * inner * inner);
}

} // namespace

class TestVoxelizer : public QObject {
    Q_OBJECT

private slots:
    void conservativeMatchesBruteForce_data()
    {
        QTest::addColumn<int>("kind");
        QTest::addColumn<double>("size");
        QTest::newRow("single triangle, 1 m") << 0 << 1.0;
        QTest::newRow("single triangle, 0.25 m") << 0 << 0.25;
        QTest::newRow("soup of 12 big triangles") << 1 << 1.0;
        QTest::newRow("soup of 40 small triangles") << 2 << 0.5;
        QTest::newRow("slivers") << 3 << 1.0;
        QTest::newRow("vertices and edges on voxel planes") << 4 << 1.0;
        QTest::newRow("zero-area triangles") << 5 << 0.5;
        QTest::newRow("sphere, 80 triangles") << 6 << 0.5;
        QTest::newRow("box thinner than a voxel") << 7 << 1.0;
        QTest::newRow("axis-aligned faces on planes") << 8 << 0.25;
        // The rasterizer's ranges: ends exactly on voxel centres and planes,
        // tiny triangles, and axes that do not vary along a row or column.
        QTest::newRow("soup on a quarter-voxel lattice") << 9 << 0.5;
        QTest::newRow("150 tiny triangles") << 10 << 0.5;
        QTest::newRow("axis-parallel edges") << 11 << 1.0;
        QTest::newRow("planes just off voxel corners") << 12 << 1.0;
        // Triangles spanning 1 to 10 voxels (both sides of the small-box
        // path's 8), at 0.5 m, tiny (2^-20 m) and huge (2^10 m) voxels.
        QTest::newRow("spans of 1 to 10 voxels") << 13 << 0.5;
        QTest::newRow("spans of 1 to 10 voxels, 2^-20 m") << 13 << 0x1p-20;
        QTest::newRow("spans of 1 to 10 voxels, 2^10 m") << 13 << 1024.0;
        QTest::newRow("small triangles on the half-voxel lattice") << 14 << 0.5;
    }
    void conservativeMatchesBruteForce()
    {
        QFETCH(int, kind);
        QFETCH(double, size);
        TriangleMesh m;
        switch (kind) {
        case 0:
            m = triangles({{{{0.3, 0.7, 1.1}, {5.9, 2.2, 3.4}, {2.5, 6.1, 0.4}}}});
            break;
        case 1:
            m = soup(12, 10.0, 1, 2.0, 6.0);
            break;
        case 2:
            m = soup(40, 8.0, 2, 0.1, 1.5);
            break;
        case 3:
            m = triangles({{{{0.1, 0.2, 0.3}, {9.7, 3.3, 4.4}, {9.7001, 3.3002, 4.4}}},
                           {{{1.5, 1.5, 1.5}, {1.5, 8.5, 1.5000001}, {1.50000001, 8.5, 1.5}}},
                           {{{0.0, 0.0, 0.0}, {6.0, 6.0, 6.0}, {6.0, 6.0, 6.0000001}}}});
            break;
        case 4:
            m = triangles({{{{1, 1, 1}, {5, 1, 1}, {1, 5, 1}}},
                           {{{2, 2, 2}, {2, 6, 2}, {2, 2, 6}}},
                           {{{3, 0, 3}, {7, 4, 3}, {3, 4, 7}}},
                           {{{0.5, 0.5, 0.5}, {4.5, 0.5, 0.5}, {0.5, 4.5, 0.5}}}});
            break;
        case 5:
            m = triangles({{{{0.2, 0.3, 0.4}, {3.7, 2.1, 1.9}, {1.95, 1.2, 1.15}}}, // collinear
                           {{{1.1, 2.2, 3.3}, {1.1, 2.2, 3.3}, {1.1, 2.2, 3.3}}},   // a point
                           {{{2, 2, 2}, {2, 2, 2}, {2, 2, 2}}}});                   // a point on a corner
            break;
        case 6:
            m = icosphere(1, 3.3, {4.1, 3.9, 4.05});
            break;
        case 7:
            m = box({0.3, 0.2, 1.45}, {6.7, 5.9, 1.6});
            break;
        case 8:
            m = box({0.5, 0.25, 1.0}, {2.0, 1.75, 1.25});
            break;
        case 9: {
            // Every vertex a multiple of 1/8 m (a quarter of a 0.5 m voxel).
            m = soup(30, 6.0, 9, 0.3, 3.0);
            std::vector<glm::dvec3> v = m.vertices();
            for (glm::dvec3& p : v)
                p = glm::round(p * 8.0) / 8.0;
            m = TriangleMesh(v, m.triangles());
            break;
        }
        case 10:
            m = soup(150, 7.0, 10, 0.05, 0.8);
            break;
        case 11: {
            std::mt19937 rng(11);
            std::uniform_real_distribution<double> pos(0.5, 6.5), len(0.2, 4.0);
            std::vector<std::array<glm::dvec3, 3>> ts;
            for (int i = 0; i < 24; ++i) {
                // Right triangles with two legs along axes (i % 3, (i + 1) % 3), some on half-voxel planes.
                const glm::dvec3 a{i % 4 == 0 ? 2.5 : pos(rng), pos(rng), i % 5 == 0 ? 3.0 : pos(rng)};
                glm::dvec3 b = a, c = a;
                b[i % 3] += len(rng);
                c[(i + 1) % 3] += i % 2 ? len(rng) : -len(rng);
                c[(i + 2) % 3] += i % 3 == 0 ? 0.0 : 0.37 * len(rng);
                ts.push_back({a, b, c});
            }
            m = triangles(ts);
            break;
        }
        case 12: {
            // Slanted planes 3e-7 voxels beyond a voxel corner or edge (and
            // just inside): the near misses must stay out, the near hits in.
            std::vector<std::array<glm::dvec3, 3>> ts;
            for (double off : {3e-7, -3e-7}) {
                const double d = 3.0 + off;
                ts.push_back({{{d, 0.2, 0.3}, {0.1, d, 0.4}, {0.2, 0.3, d}}});
                ts.push_back({{{6.0 + d, 4.0, 0.0}, {4.0, 4.0 + d, 1.5}, {4.0, 4.0, 0.0}}});
                ts.push_back({{{1.0, 7.0 + off, 2.0}, {5.0, 7.0 + off, 2.0}, {3.0, 9.0, 2.0 + 2.0 * (1.0 + off)}}});
            }
            m = triangles(ts);
            break;
        }
        case 13: {
            // In voxel units: for each span s, triangles whose bounds cover
            // about s voxels per axis, then scaled to the voxel size.
            std::mt19937 rng(13);
            std::uniform_real_distribution<double> pos(0.0, 12.0), unit(0.0, 1.0);
            std::vector<std::array<glm::dvec3, 3>> ts;
            for (int span = 1; span <= 10; ++span)
                for (int i = 0; i < 6; ++i) {
                    const glm::dvec3 a{pos(rng), pos(rng), pos(rng)};
                    const double w = span - 0.999 * unit(rng);
                    const glm::dvec3 b = a + glm::dvec3(w, w * unit(rng), -w * unit(rng));
                    const glm::dvec3 c = a + glm::dvec3(-w * unit(rng), w, w * unit(rng));
                    ts.push_back({a * size, b * size, c * size});
                }
            m = triangles(ts);
            break;
        }
        case 14: {
            // Vertices on multiples of half a voxel: faces, edges and
            // vertices on voxel planes and through voxel centres.
            std::mt19937 rng(14);
            std::uniform_int_distribution<int> pos(0, 20), step(-6, 6);
            std::vector<std::array<glm::dvec3, 3>> ts;
            for (int i = 0; i < 60; ++i) {
                const glm::dvec3 a{pos(rng) * 0.25, pos(rng) * 0.25, pos(rng) * 0.25};
                const glm::dvec3 b = a + glm::dvec3(step(rng), step(rng), i % 3 == 0 ? 0 : step(rng)) * 0.25;
                const glm::dvec3 c = a + glm::dvec3(step(rng), i % 4 == 0 ? 0 : step(rng), step(rng)) * 0.25;
                if (glm::cross(b - a, c - a) != glm::dvec3(0.0))
                    ts.push_back({a, b, c});
            }
            m = triangles(ts);
            break;
        }
        }
        const Voxelizer::Result r = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Conservative, size));
        QVERIFY(r.grid.tree().validate());
        const VoxelSet mine = globalVoxels(r);
        const VoxelSet ref = referenceConservative(m, size);
        QCOMPARE(mine.size(), ref.size());
        QVERIFY(mine == ref);
        QCOMPARE(r.grid.tree().solidVoxelCount(), std::uint64_t(ref.size()));
        // Zero-area triangles are counted (by the workers) in every mode.
        std::uint64_t zeroArea = 0;
        for (std::size_t t = 0; t < m.triangles().size(); ++t)
            zeroArea += m.isDegenerate(t) ? 1 : 0;
        QCOMPARE(zeroArea > 0, kind == 5); // the two points (the collinear one rounds to a sliver)
        QCOMPARE(r.degenerateTriangles, zeroArea);
        for (auto mode : {Voxelizer::Mode::Thin, Voxelizer::Mode::Solid})
            for (unsigned threads : {1u, 3u})
                QCOMPARE(Voxelizer::voxelize(m, opts(mode, size, threads)).degenerateTriangles, zeroArea);
    }

    void cubeCountsAreExact_data()
    {
        QTest::addColumn<double>("a");
        QTest::addColumn<double>("b");
        QTest::addColumn<double>("size");
        QTest::newRow("faces on planes, 1 m") << 0.0 << 8.0 << 1.0;
        QTest::newRow("faces on planes, 0.25 m") << 0.5 << 2.75 << 0.25;
        QTest::newRow("faces on decimal planes, 0.1 m") << 0.3 << 1.2 << 0.1;
        QTest::newRow("faces on decimal planes, 0.01 m") << -0.07 << 0.13 << 0.01;
        QTest::newRow("faces through centres") << 0.5 << 6.5 << 1.0;
        QTest::newRow("faces anywhere") << 0.37 << 5.93 << 1.0;
        QTest::newRow("negative side") << -7.25 << -1.0 << 0.5;
        QTest::newRow("one voxel, on planes") << 3.0 << 4.0 << 1.0;
        QTest::newRow("inside one voxel") << 3.1 << 3.9 << 1.0;
        QTest::newRow("big") << 0.0 << 100.0 << 1.0;
    }
    void cubeCountsAreExact()
    {
        QFETCH(double, a);
        QFETCH(double, b);
        QFETCH(double, size);
        const TriangleMesh m = box({a, a, a}, {b, b, b});
        const auto surface = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Conservative, size));
        QCOMPARE(surface.grid.tree().solidVoxelCount(), cubeConservative(a, b, size));
        // Solid: voxels whose centre c satisfies a <= c < b on each axis.
        const auto solid = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Solid, size));
        QCOMPARE(solid.insideMethod, Voxelizer::InsideMethod::WindingX);
        const auto q = [&](double v) {
            const double x = v / size, n = std::nearbyint(x);
            return std::abs(x - n) <= 4 * DBL_EPSILON * std::max(1.0, std::abs(x)) ? n : x;
        };
        const double per = std::ceil(q(b) - 0.5) - std::ceil(q(a) - 0.5);
        QCOMPARE(solid.grid.tree().solidVoxelCount(), std::uint64_t(per * per * per));
        // Thin is never more than conservative and keeps the cube closed.
        const auto thin = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Thin, size));
        QVERIFY(thin.grid.tree().solidVoxelCount() <= surface.grid.tree().solidVoxelCount());
    }

    void worldAlignedFrames()
    {
        // The frame origin is a whole number of voxels, whatever the bounds,
        // so separately voxelized meshes line up with the scene of both.
        const TriangleMesh a = icosphere(2, 0.37, {0.123, 0.456, 0.789});
        const TriangleMesh b = box({0.61, 0.02, 0.33}, {0.97, 0.41, 0.52});
        TriangleMesh both = a;
        both.append(b);
        const double s = 0.013;
        const auto ra = Voxelizer::voxelize(a, opts(Voxelizer::Mode::Conservative, s));
        const auto rb = Voxelizer::voxelize(b, opts(Voxelizer::Mode::Conservative, s));
        const auto rab = Voxelizer::voxelize(both, opts(Voxelizer::Mode::Conservative, s));
        QCOMPARE(ra.grid.frame().voxelSize(), s);
        VoxelSet u = globalVoxels(ra);
        const VoxelSet vb = globalVoxels(rb);
        u.insert(vb.begin(), vb.end());
        QVERIFY(u == globalVoxels(rab));
        // The mesh's min corner lies in local voxel 1 (one voxel of room below).
        const glm::dvec3 lo = a.bounds().min;
        QCOMPARE(ra.grid.frame().localIndex(lo)->x, std::int64_t(1));
    }

    void farFromOriginShiftsExactly_data()
    {
        QTest::addColumn<int>("mode");
        QTest::newRow("conservative") << int(Voxelizer::Mode::Conservative);
        QTest::newRow("thin") << int(Voxelizer::Mode::Thin);
        QTest::newRow("solid") << int(Voxelizer::Mode::Solid);
    }
    void farFromOriginShiftsExactly()
    {
        // 1 mm voxels one million metres out: the same voxels, shifted by
        // exactly 1e9 voxels on each axis.
        QFETCH(int, mode);
        const glm::dvec3 shift{1e6, -1e6, 1e6};
        const TriangleMesh near = icosphere(2, 0.0071, {0.00123, 0.00456, -0.00789});
        TriangleMesh far = near;
        far.transform(glm::translate(glm::dmat4(1.0), shift));
        const auto o = opts(Voxelizer::Mode(mode), 0.001);
        const VoxelSet a = globalVoxels(Voxelizer::voxelize(near, o));
        const VoxelSet b = globalVoxels(Voxelizer::voxelize(far, o));
        QVERIFY(!a.empty());
        QCOMPARE(a.size(), b.size());
        VoxelSet moved;
        for (const Index3& p : a)
            moved.insert(p + Index3{1000000000, -1000000000, 1000000000});
        QVERIFY(moved == b);
    }

    void thinMatchesDefinition_data()
    {
        QTest::addColumn<int>("kind");
        QTest::newRow("sphere of 1280 small triangles") << 0;
        QTest::newRow("spans of 1 to 12 voxels") << 1;
        QTest::newRow("half-voxel lattice") << 2;
        QTest::newRow("far from the origin") << 3;
    }
    void thinMatchesDefinition()
    {
        // Small triangles take the AVX-512 path (where the CPU has it),
        // larger ones the range sweep; both must be the definition.
        QFETCH(int, kind);
        TriangleMesh m;
        double size = 0.5;
        if (kind == 0) {
            m = icosphere(3, 9.3, {10.1, 9.7, 10.3});
        } else if (kind == 1) {
            std::mt19937 rng(21);
            std::uniform_real_distribution<double> pos(0.0, 12.0), unit(0.0, 1.0);
            std::vector<std::array<glm::dvec3, 3>> ts;
            for (int span = 1; span <= 12; ++span)
                for (int i = 0; i < 5; ++i) {
                    const glm::dvec3 a{pos(rng), pos(rng), pos(rng)};
                    const double w = 0.5 * (span - 0.999 * unit(rng));
                    ts.push_back({a, a + glm::dvec3(w, w * unit(rng), -w * unit(rng)),
                                  a + glm::dvec3(-w * unit(rng), w, w * unit(rng))});
                }
            m = triangles(ts);
        } else if (kind == 2) {
            std::mt19937 rng(22);
            std::uniform_int_distribution<int> pos(0, 20), step(-6, 6);
            std::vector<std::array<glm::dvec3, 3>> ts;
            for (int i = 0; i < 60; ++i) {
                const glm::dvec3 a{pos(rng) * 0.25, pos(rng) * 0.25, pos(rng) * 0.25};
                ts.push_back({a, a + glm::dvec3(step(rng), step(rng), i % 3 == 0 ? 0 : step(rng)) * 0.25,
                              a + glm::dvec3(step(rng), i % 4 == 0 ? 0 : step(rng), step(rng)) * 0.25});
            }
            m = triangles(ts);
        } else {
            m = icosphere(2, 0.0071, {1e6 + 0.00123, -1e6 + 0.00456, 1e6 - 0.00789});
            size = 0.001;
        }
        const Voxelizer::Result r = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Thin, size));
        QVERIFY(r.grid.tree().validate());
        const VoxelSet mine = globalVoxels(r);
        const VoxelSet ref = referenceThin(m, r);
        QVERIFY(!ref.empty());
        QCOMPARE(mine.size(), ref.size());
        QVERIFY(mine == ref);
    }

    void thinHasNoSixConnectedLeaks_data()
    {
        QTest::addColumn<int>("levels");
        QTest::addColumn<double>("radius");
        QTest::addColumn<double>("angle");
        QTest::newRow("coarse sphere") << 1 << 6.3 << 0.0;
        QTest::newRow("fine sphere") << 3 << 9.7 << 0.0;
        QTest::newRow("fine sphere, rotated") << 3 << 11.2 << 0.7;
        QTest::newRow("many tiny triangles") << 4 << 5.05 << 1.3;
        QTest::newRow("rotated cube") << -1 << 9.0 << 0.45;
    }
    void thinHasNoSixConnectedLeaks()
    {
        QFETCH(int, levels);
        QFETCH(double, radius);
        QFETCH(double, angle);
        const glm::dvec3 c{20.3, 19.8, 20.1};
        TriangleMesh m = levels >= 0 ? icosphere(levels, radius) : box(glm::dvec3(-radius), glm::dvec3(radius));
        m.transform(glm::translate(glm::dmat4(1.0), c) * glm::rotate(glm::dmat4(1.0), angle, glm::dvec3(1, 2, 3)));
        const auto thin = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Thin, 1.0));
        const auto cons = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Conservative, 1.0));
        QVERIFY(thin.grid.tree().solidVoxelCount() < cons.grid.tree().solidVoxelCount());
        // Every thin voxel is a conservative one.
        const VoxelSet t = globalVoxels(thin), k = globalVoxels(cons);
        QVERIFY(std::includes(k.begin(), k.end(), t.begin(), t.end()));
        // Voxels well inside must not be reached from outside.
        std::vector<Index3> inside;
        const GridFrame& f = thin.grid.frame();
        const double r = radius * (levels < 0 ? 0.95 : levels <= 1 ? 0.8 : 0.9); // inscribed
        for (double z = -r; z <= r; z += 1)
            for (double y = -r; y <= r; y += 1)
                for (double x = -r; x <= r; x += 1)
                    if (glm::length(glm::dvec3(x, y, z)) < r - 1.0)
                        inside.push_back(*f.localIndex(c + glm::dvec3(x, y, z)));
        QVERIFY(!inside.empty());
        QVERIFY(!leaks(thin, inside));
    }

    void solidVolumeConverges()
    {
        const TriangleMesh m = icosphere(4, 1.0, {0.1, -0.2, 0.3});
        const double volume = m.signedVolume();
        std::vector<double> errors;
        for (int res : {16, 32, 64, 128}) {
            Voxelizer::Options o = opts(Voxelizer::Mode::Solid, 0.0);
            o.resolution = res;
            const auto r = Voxelizer::voxelize(m, o);
            const double s = r.grid.frame().voxelSize();
            const double v = double(r.grid.tree().solidVoxelCount()) * s * s * s;
            const double err = std::abs(v - volume) / volume;
            qInfo("resolution %d: volume %.6f vs mesh %.6f, error %.4f%%", res, v, volume, 100 * err);
            errors.push_back(err);
        }
        QVERIFY(errors.back() < errors.front());
        QVERIFY(errors.back() < 2e-3);
    }

    void insideMethods()
    {
        const TriangleMesh m = icosphere(3, 7.5, {10.2, 9.9, 10.1});
        const auto exact = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Solid, 1.0));
        QCOMPARE(exact.insideMethod, Voxelizer::InsideMethod::WindingX);

        // Inconsistent orientation, still closed: parity gives the same voxels.
        std::vector<TriangleMesh::Triangle> flipped = m.triangles();
        for (std::size_t i = 0; i < flipped.size(); i += 3)
            std::swap(flipped[i][1], flipped[i][2]);
        const auto parity = Voxelizer::voxelize(TriangleMesh(m.vertices(), flipped), opts(Voxelizer::Mode::Solid, 1.0));
        QCOMPARE(parity.insideMethod, Voxelizer::InsideMethod::ParityX);
        QVERIFY(parity.grid.tree() == exact.grid.tree());

        // A few triangles missing: the vote over three axes still fills it.
        std::vector<TriangleMesh::Triangle> holed(m.triangles().begin() + 5, m.triangles().end());
        const auto vote = Voxelizer::voxelize(TriangleMesh(m.vertices(), holed), opts(Voxelizer::Mode::Solid, 1.0));
        QCOMPARE(vote.insideMethod, Voxelizer::InsideMethod::ParityVoteXYZ);
        const double a = double(exact.grid.tree().solidVoxelCount()), b = double(vote.grid.tree().solidVoxelCount());
        QVERIFY2(std::abs(a - b) / a < 0.01, qPrintable(QString("%1 vs %2").arg(a).arg(b)));

        // Two overlapping spheres: non-zero winding gives their union.
        const TriangleMesh other = icosphere(3, 6.0, {15.3, 10.4, 9.6});
        TriangleMesh both = m;
        both.append(other);
        const auto u = Voxelizer::voxelize(both, opts(Voxelizer::Mode::Solid, 1.0));
        QCOMPARE(u.insideMethod, Voxelizer::InsideMethod::WindingX);
        VoxelSet expected = globalVoxels(exact);
        const VoxelSet o = globalVoxels(Voxelizer::voxelize(other, opts(Voxelizer::Mode::Solid, 1.0)));
        expected.insert(o.begin(), o.end());
        QVERIFY(globalVoxels(u) == expected);
    }

    void thinnerThanOneVoxel()
    {
        // A closed sheet 0.2 voxels thick: the conservative surface still
        // covers every column of its footprint.
        const TriangleMesh m = box({0.3, 0.4, 2.45}, {9.6, 8.7, 2.65});
        const auto r = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Conservative, 1.0));
        const GridFrame& f = r.grid.frame();
        for (int y = 0; y <= 8; ++y)
            for (int x = 0; x <= 9; ++x) {
                const Index3 l = *f.localIndex({x + 0.5, y + 0.5, 2.5});
                QVERIFY(r.grid.tree().isSolid(l.x, l.y, l.z));
            }
        QCOMPARE(r.grid.tree().solidVoxelCount(), std::uint64_t(10 * 9));
    }

    void threadsGiveIdenticalResults_data()
    {
        QTest::addColumn<int>("mode");
        QTest::addColumn<int>("inside");
        QTest::newRow("conservative") << int(Voxelizer::Mode::Conservative) << int(Voxelizer::InsideMethod::None);
        QTest::newRow("thin") << int(Voxelizer::Mode::Thin) << int(Voxelizer::InsideMethod::None);
        QTest::newRow("solid, winding") << int(Voxelizer::Mode::Solid) << int(Voxelizer::InsideMethod::WindingX);
        QTest::newRow("solid, parity") << int(Voxelizer::Mode::Solid) << int(Voxelizer::InsideMethod::ParityX);
        QTest::newRow("solid, parity vote")
            << int(Voxelizer::Mode::Solid) << int(Voxelizer::InsideMethod::ParityVoteXYZ);
    }
    void threadsGiveIdenticalResults()
    {
        QFETCH(int, mode);
        QFETCH(int, inside);
        TriangleMesh m = icosphere(4, 30.0, {0.5, 0.25, -0.125});
        if (inside == int(Voxelizer::InsideMethod::ParityX)) {
            std::vector<TriangleMesh::Triangle> flipped = m.triangles();
            for (std::size_t i = 0; i < flipped.size(); i += 3)
                std::swap(flipped[i][1], flipped[i][2]);
            m = TriangleMesh(m.vertices(), flipped);
        } else if (inside == int(Voxelizer::InsideMethod::ParityVoteXYZ)) {
            m = TriangleMesh(m.vertices(),
                             std::vector<TriangleMesh::Triangle>(m.triangles().begin() + 7, m.triangles().end()));
        }
        // Far from the origin too, so bricks and bands start off the grid's corner.
        m.transform(glm::translate(glm::dmat4(1.0), glm::dvec3(1234.5, -77.7, 901.1)));
        const auto one = Voxelizer::voxelize(m, opts(Voxelizer::Mode(mode), 0.7, 1));
        QCOMPARE(int(one.insideMethod), inside);
        QVERIFY(one.grid.tree().solidVoxelCount() > 0);
        for (unsigned t : {2u, 3u, 8u}) {
            const auto many = Voxelizer::voxelize(m, opts(Voxelizer::Mode(mode), 0.7, t));
            QCOMPARE(many.threads, t);
            QVERIFY(many.grid == one.grid);
        }
        QVERIFY(one.grid.tree().validate());
    }

    void estimatesAndBudgets()
    {
        const TriangleMesh m = icosphere(3, 10.0, {0, 0, 0});
        Voxelizer::Options o = opts(Voxelizer::Mode::Conservative, 0.5);
        const Voxelizer::Estimate e = Voxelizer::estimate(m, o);
        const auto r = Voxelizer::voxelize(m, o);
        QCOMPARE(e.levels, r.grid.levels());
        QVERIFY(r.grid.frame() == e.frame);
        const double actual = double(r.grid.tree().solidVoxelCount());
        QVERIFY2(double(e.voxels) >= actual && double(e.voxels) < 3 * actual,
                 qPrintable(QString("estimate %1, actual %2").arg(e.voxels).arg(actual)));
        QVERIFY(e.bytes > r.grid.tree().bytes());
        // Levels fit the mesh: 20 m of 0.5 m voxels plus room = 42 -> 64.
        QCOMPARE(e.levels, 6);

        o.maxVoxels = e.voxels / 2;
        try {
            Voxelizer::voxelize(m, o);
            QFAIL("no budget error");
        } catch (const Error& err) {
            QCOMPARE(err.kind(), Error::Kind::Budget);
            QVERIFY2(QString(err.what()).contains(QString::number(e.voxels)), err.what());
        }
        o.maxVoxels = 0;
        o.maxBytes = 1000;
        QVERIFY_THROWS_EXCEPTION(Error, Voxelizer::voxelize(m, o));

        // Resolution: the longest side divided into N voxels.
        Voxelizer::Options byRes = opts(Voxelizer::Mode::Conservative, 0.0);
        byRes.resolution = 40;
        const glm::dvec3 size = m.bounds().size();
        QCOMPARE(Voxelizer::voxelSizeFor(m, byRes), std::max({size.x, size.y, size.z}) / 40.0);
        byRes.resolution = 0;
        QVERIFY_THROWS_EXCEPTION(Error, Voxelizer::voxelSizeFor(m, byRes));
        // A resolution whose voxels would fall outside the supported sizes
        // is refused with the range that fits, never silently changed.
        // (true when voxelSizeFor, estimate and voxelize all refuse it with
        // an InvalidArgument whose message contains `expected`)
        const auto refused = [&](const TriangleMesh& mesh, int resolution, const char* expected) {
            Voxelizer::Options r = opts(Voxelizer::Mode::Conservative, 0.0);
            r.resolution = resolution;
            const auto says = [&](auto&& call) {
                try {
                    call();
                } catch (const Error& err) {
                    return err.kind() == Error::Kind::InvalidArgument && QString(err.what()).contains(expected);
                }
                return false;
            };
            return says([&] { Voxelizer::voxelSizeFor(mesh, r); }) && says([&] { Voxelizer::estimate(mesh, r); }) &&
                   says([&] { Voxelizer::voxelize(mesh, r); });
        };
        // Sides chosen away from exact quotients, so the ranges do not hang
        // on a rounding: 1.00005e13 m fits resolutions 10001 .. 2^21,
        // 155.5 nm fits 1 .. 155.
        const TriangleMesh huge = box({0, 0, 0}, {1.00005e13, 1, 1});
        QVERIFY(refused(huge, 10000, "use a resolution from 10001 to 2097152"));
        byRes.resolution = 10001;
        QVERIFY(Voxelizer::voxelSizeFor(huge, byRes) <= GridFrame::kMaxVoxelSize);
        const TriangleMesh tiny = box({0, 0, 0}, {1.555e-7, 1e-8, 1e-8});
        QVERIFY(refused(tiny, 156, "use a resolution from 1 to 155"));
        byRes.resolution = 155;
        QVERIFY(Voxelizer::voxelSizeFor(tiny, byRes) >= GridFrame::kMinVoxelSize);
        QVERIFY(refused(box({0, 0, 0}, {1e16, 1, 1}), 2097152, "scale the mesh")); // fits no resolution
        // Too fine for 21 levels.
        QVERIFY_THROWS_EXCEPTION(Error, Voxelizer::estimate(m, opts(Voxelizer::Mode::Conservative, 1e-6)));
        QVERIFY_THROWS_EXCEPTION(Error, Voxelizer::voxelize(TriangleMesh(), o));
    }

    void progressAndCancel()
    {
        const TriangleMesh m = icosphere(5, 40.0, {0, 0, 0});
        std::vector<double> seen;
        const auto r = Voxelizer::voxelize(m, opts(Voxelizer::Mode::Conservative, 0.25), [&](double f) {
            seen.push_back(f);
            return true;
        });
        QVERIFY(seen.size() >= 2);
        QCOMPARE(seen.front(), 0.0);
        QCOMPARE(seen.back(), 1.0);
        QVERIFY(std::is_sorted(seen.begin(), seen.end()));

        // The three modes, and solid mode's vote over three axes (an open mesh).
        const TriangleMesh open(m.vertices(),
                                std::vector<TriangleMesh::Triangle>(m.triangles().begin() + 3, m.triangles().end()));
        for (int mode = 0; mode < 4; ++mode)
            for (double stop : {1e-9, 0.5, 0.99}) {
                // Cancelled at the first report at or after `stop`: early, in
                // the middle, and after the last worker phase.
                VoxelGrid target(10, GridFrame(0.25, {-512, -512, -512}));
                target.tree().fillBox({{0, 0, 0}, {3, 3, 3}});
                const VoxelGrid before = target;
                double last = -1.0;
                try {
                    Voxelizer::voxelizeInto(target, mode == 3 ? open : m,
                                            opts(Voxelizer::Mode(std::min(mode, 2)), 0.25), [&](double f) {
                                                last = f;
                                                return f < stop;
                                            });
                    QFAIL("not cancelled");
                } catch (const Error& e) {
                    QCOMPARE(e.kind(), Error::Kind::Cancelled);
                }
                QVERIFY(last >= stop && last < 1.0);
                QVERIFY(target == before);
            }
    }

    void voxelizeIntoClipsAndUnites()
    {
        const TriangleMesh m = box({0.5, 0.5, 0.5}, {20.5, 20.5, 20.5});
        VoxelGrid target(4, GridFrame(1.0, {0, 0, 0})); // 16 voxels per axis
        target.tree().setSolid(15, 15, 15, true);
        const auto r = Voxelizer::voxelizeInto(target, m, opts(Voxelizer::Mode::Solid, 1.0));
        // Centres 0.5 .. 15.5 are inside [0.5, 20.5): the whole grid.
        QCOMPARE(target.tree().solidVoxelCount(), std::uint64_t(16 * 16 * 16));
        QVERIFY(r.grid == target);
        VoxelGrid shell(4, GridFrame(1.0, {0, 0, 0}));
        Voxelizer::voxelizeInto(shell, m, opts(Voxelizer::Mode::Conservative, 1.0));
        // Faces at 0.5 on three sides: voxels 0 on those sides, clipped elsewhere.
        QCOMPARE(shell.tree().solidVoxelCount(), std::uint64_t(16 * 16 * 16 - 15 * 15 * 15));
    }

    void voxelizeIntoClipsSmallTriangles_data()
    {
        QTest::addColumn<int>("mode");
        QTest::newRow("conservative") << int(Voxelizer::Mode::Conservative);
        QTest::newRow("thin") << int(Voxelizer::Mode::Thin);
    }
    void voxelizeIntoClipsSmallTriangles()
    {
        // 1280 triangles about 1.4 voxels across, cut by all six faces of
        // a 16^3 grid: the grid gets exactly the full result's voxels inside it.
        QFETCH(int, mode);
        const TriangleMesh m = icosphere(3, 9.3, {8.2, 7.9, 8.1});
        VoxelGrid target(4, GridFrame(1.0, {0, 0, 0}));
        Voxelizer::voxelizeInto(target, m, opts(Voxelizer::Mode(mode), 1.0));
        const VoxelSet all = globalVoxels(Voxelizer::voxelize(m, opts(Voxelizer::Mode(mode), 1.0)));
        VoxelSet inside, got;
        for (const Index3& p : all)
            if (p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x < 16 && p.y < 16 && p.z < 16)
                inside.insert(p);
        target.tree().forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) { got.insert({x, y, z}); });
        QVERIFY(!inside.empty());
        QVERIFY(inside.size() < all.size());
        QCOMPARE(got.size(), inside.size());
        QVERIFY(got == inside);
    }
};

QTEST_GUILESS_MAIN(TestVoxelizer)
#include "TestVoxelizer.moc"
