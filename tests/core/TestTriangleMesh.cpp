// Tests voxtree/TriangleMesh.h: invariants, transforms (mirroring keeps
// the orientation), volume, degenerate triangles and edge topology.
#include <voxtree/Error.h>
#include <voxtree/TriangleMesh.h>

#include <QtTest>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <limits>

using namespace voxtree;

namespace {

/// Unit tetrahedron with outward faces.
TriangleMesh tetra()
{
    return TriangleMesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

} // namespace

class TestTriangleMesh : public QObject {
    Q_OBJECT

private slots:
    void refusesBrokenInvariants()
    {
        const double nan = std::numeric_limits<double>::quiet_NaN();
        QVERIFY_THROWS_EXCEPTION(Error, TriangleMesh({{0, 0, 0}, {nan, 0, 0}}, {}));
        QVERIFY_THROWS_EXCEPTION(Error, TriangleMesh({{0, 0, 0}}, {{0, 0, 1}}));
        TriangleMesh m;
        QVERIFY_THROWS_EXCEPTION(Error, m.addVertex({0, INFINITY, 0}));
        m.addVertex({0, 0, 0});
        QVERIFY_THROWS_EXCEPTION(Error, m.addTriangle(0, 0, 1));
        QVERIFY(m.empty());
        QVERIFY(m.bounds().empty());
    }

    void volumeAreaAndBounds()
    {
        const TriangleMesh t = tetra();
        QCOMPARE(t.signedVolume(), 1.0 / 6.0);
        QCOMPARE(t.area(), 1.5 + std::sqrt(3.0) / 2.0);
        QCOMPARE(t.bounds().min, glm::dvec3(0.0));
        QCOMPARE(t.bounds().max, glm::dvec3(1.0));
        QCOMPARE(t.bounds().size(), glm::dvec3(1.0));
    }

    void transformsKeepOrientation_data()
    {
        QTest::addColumn<int>("kind");
        QTest::addColumn<double>("volume");
        QTest::newRow("translate") << 0 << 1.0 / 6.0;
        QTest::newRow("scale 2") << 1 << 8.0 / 6.0;
        QTest::newRow("mirror x") << 2 << 1.0 / 6.0;
        QTest::newRow("mirror all") << 3 << 1.0 / 6.0;
        QTest::newRow("rotate") << 4 << 1.0 / 6.0;
    }
    void transformsKeepOrientation()
    {
        QFETCH(int, kind);
        QFETCH(double, volume);
        const glm::dmat4 id(1.0);
        const glm::dmat4 ms[5] = {glm::translate(id, {1e6, 2, 3}), glm::scale(id, glm::dvec3(2.0)),
                                  glm::scale(id, {-1, 1, 1}), glm::scale(id, glm::dvec3(-1.0)),
                                  glm::rotate(id, 0.7, glm::dvec3(1, 2, 3))};
        TriangleMesh t = tetra();
        t.transform(ms[kind]);
        QVERIFY(std::abs(t.signedVolume() - volume) < 1e-9);
        QVERIFY(t.topology().consistentlyOriented());
    }

    void refusesBadTransforms()
    {
        TriangleMesh t = tetra();
        glm::dmat4 p(1.0);
        p[2][3] = 1.0;
        QVERIFY_THROWS_EXCEPTION(Error, t.transform(p));
        glm::dmat4 huge = glm::scale(glm::dmat4(1.0), glm::dvec3(1e308));
        huge[3] = glm::dvec4(1e308, 0, 0, 1);
        QVERIFY_THROWS_EXCEPTION(Error, t.transform(huge * huge));
        QCOMPARE(t.signedVolume(), 1.0 / 6.0); // unchanged
    }

    void appendsWithTransform()
    {
        TriangleMesh a = tetra();
        a.append(tetra(), glm::translate(glm::dmat4(1.0), {5, 0, 0}));
        QCOMPARE(a.triangles().size(), std::size_t(8));
        QCOMPARE(a.vertices().size(), std::size_t(8));
        QCOMPARE(a.bounds().max.x, 6.0);
        QCOMPARE(a.signedVolume(), 2.0 / 6.0);
    }

    void degenerateTriangles()
    {
        TriangleMesh m({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}}, {{0, 1, 3}, {0, 1, 2}, {3, 3, 1}, {0, 3, 1}});
        QVERIFY(!m.isDegenerate(0));
        QVERIFY(m.isDegenerate(1)); // collinear
        QVERIFY(m.isDegenerate(2)); // repeated index
        QCOMPARE(m.removeDegenerate(), std::size_t(2));
        QCOMPARE(m.triangles().size(), std::size_t(2));
    }

    void topologyCounts()
    {
        TriangleMesh::Topology t = tetra().topology();
        QCOMPARE(t.edges, std::uint64_t(6));
        QVERIFY(t.consistentlyOriented());

        // Split vertices (as STL has) are welded by position.
        TriangleMesh split;
        const TriangleMesh base = tetra();
        for (const auto& tri : base.triangles())
            split.addTriangle(split.addVertex(base.vertices()[tri[0]]), split.addVertex(base.vertices()[tri[1]]),
                              split.addVertex(base.vertices()[tri[2]]));
        QVERIFY(split.topology().consistentlyOriented());

        // One face flipped: closed but inconsistent on its three edges.
        TriangleMesh flipped({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                             {{0, 1, 2}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
        t = flipped.topology();
        QVERIFY(t.watertight());
        QCOMPARE(t.inconsistentEdges, std::uint64_t(3));
        QVERIFY(!t.consistentlyOriented());

        // One face removed: three boundary edges; a fin: one non-manifold edge.
        TriangleMesh open({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}});
        QCOMPARE(open.topology().boundaryEdges, std::uint64_t(3));
        TriangleMesh fin = tetra();
        fin.addTriangle(fin.addVertex({0.5, -1, 0}), 0, 1);
        QCOMPARE(fin.topology().nonManifoldEdges, std::uint64_t(1));
        QVERIFY(!fin.topology().watertight());
    }

    void topologyIsRecomputedAfterEveryChange()
    {
        // topology() is cached: each edit must drop what was known.
        TriangleMesh m = tetra();
        QVERIFY(m.topology().watertight());
        m.addTriangle(m.addVertex({0.5, -1, 0}), 0, 1); // a fin
        QCOMPARE(m.topology().nonManifoldEdges, std::uint64_t(1));
        QCOMPARE(m.removeDegenerate(), std::size_t(0));
        QCOMPARE(m.topology().nonManifoldEdges, std::uint64_t(1));

        TriangleMesh sliver = tetra();
        QVERIFY(sliver.topology().watertight());
        sliver.addTriangle(0, 0, 1); // degenerate: two edges, one of them non-manifold
        QVERIFY(!sliver.topology().watertight());
        QCOMPARE(sliver.removeDegenerate(), std::size_t(1));
        QVERIFY(sliver.topology().watertight());

        // A transform that welds two vertices (scaling x to 0 flattens the
        // tetrahedron onto x = 0, where (0,0,0) and (1,0,0) become one).
        TriangleMesh flat = tetra();
        QCOMPARE(flat.topology().edges, std::uint64_t(6));
        flat.transform(glm::scale(glm::dmat4(1.0), glm::dvec3(0.0, 1.0, 1.0)));
        QVERIFY(flat.topology().edges != 6);

        TriangleMesh joined = tetra();
        QVERIFY(joined.topology().watertight());
        TriangleMesh open({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
        joined.append(open, glm::translate(glm::dmat4(1.0), glm::dvec3(5, 0, 0)));
        QCOMPARE(joined.topology().boundaryEdges, std::uint64_t(3));

        // Copies carry the topology and stay independent; a moved-from mesh
        // is empty and has none.
        TriangleMesh a = tetra();
        QVERIFY(a.topology().watertight());
        TriangleMesh b = a;
        b.addTriangle(b.addVertex({0.5, -1, 0}), 0, 1);
        QVERIFY(a.topology().watertight());
        QVERIFY(!b.topology().watertight());
        TriangleMesh c = std::move(a);
        QVERIFY(c.topology().watertight());
        QCOMPARE(a.topology().edges, std::uint64_t(0)); // NOLINT(bugprone-use-after-move): moved-from is empty
        a = c;
        QCOMPARE(a.topology().edges, std::uint64_t(6));
        a = std::move(b);
        QCOMPARE(a.topology().nonManifoldEdges, std::uint64_t(1));
    }
};

QTEST_APPLESS_MAIN(TestTriangleMesh)
#include "TestTriangleMesh.moc"
