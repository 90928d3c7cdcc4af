// Tests for editor/src/ChunkMesher.h: exposed faces per chunk against a
// brute-force count on random scenes (faces across chunk borders and on
// the grid boundary included), the geometry of every quad, and which chunks
// an edit touches.
#include <ChunkMesher.h>

#include <QTest>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <random>
#include <set>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

std::uint64_t bruteForceFaces(const Octree& tree)
{
    std::uint64_t faces = 0;
    tree.forEachVoxel([&](std::int64_t x, std::int64_t y, std::int64_t z) {
        faces += !tree.isSolid(x + 1, y, z) + !tree.isSolid(x - 1, y, z) + !tree.isSolid(x, y + 1, z) +
                 !tree.isSolid(x, y - 1, z) + !tree.isSolid(x, y, z + 1) + !tree.isSolid(x, y, z - 1);
    });
    return faces;
}

Octree randomTree(int levels, double density, unsigned seed)
{
    Octree tree(levels);
    std::mt19937 rng(seed);
    std::bernoulli_distribution solid(density);
    const std::int64_t n = tree.size();
    for (std::int64_t z = 0; z < n; ++z)
        for (std::int64_t y = 0; y < n; ++y)
            for (std::int64_t x = 0; x < n; ++x)
                if (solid(rng))
                    tree.setSolid(x, y, z, true);
    return tree;
}

std::vector<Index3> allChunks(const Octree& tree)
{
    const std::int64_t chunks = std::max<std::int64_t>(1, tree.size() / ChunkMesher::kChunkSize);
    std::vector<Index3> out;
    for (std::int64_t z = 0; z < chunks; ++z)
        for (std::int64_t y = 0; y < chunks; ++y)
            for (std::int64_t x = 0; x < chunks; ++x)
                out.push_back({x, y, z});
    return out;
}

} // namespace

class TestChunkMesher : public QObject {
    Q_OBJECT
private slots:
    void facesMatchBruteForce_data();
    void facesMatchBruteForce();
    void quadsAreOutwardUnitSquaresOnExposedFaces();
    void fullChunkShowsOnlyItsSurface();
    void affectedChunks();
};

void TestChunkMesher::facesMatchBruteForce_data()
{
    QTest::addColumn<int>("levels");
    QTest::addColumn<double>("density");
    QTest::newRow("2 levels (one clipped chunk)") << 2 << 0.5;
    QTest::newRow("5 levels, one chunk") << 5 << 0.3;
    QTest::newRow("6 levels, 8 chunks, sparse") << 6 << 0.05;
    QTest::newRow("6 levels, 8 chunks, dense") << 6 << 0.7;
}

void TestChunkMesher::facesMatchBruteForce()
{
    QFETCH(int, levels);
    QFETCH(double, density);
    const Octree tree = randomTree(levels, density, 7u + unsigned(levels));
    Octree::Cursor cursor;
    std::uint64_t counted = 0, built = 0;
    for (const Index3& c : allChunks(tree)) {
        counted += ChunkMesher::countFaces(tree, cursor, c);
        built += ChunkMesher::build(tree, cursor, c).faceCount();
    }
    const std::uint64_t expected = bruteForceFaces(tree);
    QCOMPARE(counted, expected);
    QCOMPARE(built, expected);
}

void TestChunkMesher::quadsAreOutwardUnitSquaresOnExposedFaces()
{
    const Octree tree = randomTree(6, 0.3, 99u);
    Octree::Cursor cursor;
    std::set<std::pair<Index3, Index3>> seen; // (solid voxel, normal)
    for (const Index3& chunk : allChunks(tree)) {
        const ChunkMesh mesh = ChunkMesher::build(tree, cursor, chunk);
        QCOMPARE(mesh.points.size(), mesh.normals.size());
        const Index3 origin = ChunkMesher::chunkOrigin(chunk);
        for (std::size_t f = 0; f < mesh.faceCount(); ++f) {
            glm::dvec3 p[4];
            for (int k = 0; k < 4; ++k)
                p[k] = {mesh.points[12 * f + 3 * k], mesh.points[12 * f + 3 * k + 1], mesh.points[12 * f + 3 * k + 2]};
            const glm::dvec3 n(mesh.normals[12 * f], mesh.normals[12 * f + 1], mesh.normals[12 * f + 2]);
            for (int k = 0; k < 4; ++k) {
                QCOMPARE(glm::length(p[(k + 1) % 4] - p[k]), 1.0);
                QCOMPARE(glm::dvec3(mesh.normals[12 * f + 3 * k], mesh.normals[12 * f + 3 * k + 1],
                                    mesh.normals[12 * f + 3 * k + 2]),
                         n);
            }
            QVERIFY(glm::cross(p[1] - p[0], p[2] - p[0]) == n); // counter-clockwise seen from outside
            // The face's centre, half a voxel inside, is a solid voxel; half
            // a voxel outside, an empty one.
            const glm::dvec3 centre = (p[0] + p[2]) * 0.5;
            const glm::dvec3 inside = centre - 0.5 * n, outside = centre + 0.5 * n;
            const Index3 in{origin.x + std::int64_t(std::floor(inside.x)),
                            origin.y + std::int64_t(std::floor(inside.y)),
                            origin.z + std::int64_t(std::floor(inside.z))};
            const Index3 out{origin.x + std::int64_t(std::floor(outside.x)),
                             origin.y + std::int64_t(std::floor(outside.y)),
                             origin.z + std::int64_t(std::floor(outside.z))};
            QVERIFY(tree.isSolid(in.x, in.y, in.z));
            QVERIFY(!tree.isSolid(out.x, out.y, out.z));
            QVERIFY(seen.insert({in, Index3{std::int64_t(n.x), std::int64_t(n.y), std::int64_t(n.z)}}).second);
        }
    }
    QCOMPARE(std::uint64_t(seen.size()), bruteForceFaces(tree));
}

void TestChunkMesher::fullChunkShowsOnlyItsSurface()
{
    Octree tree(7);
    tree.fillBox({{32, 32, 32}, {63, 63, 63}}); // exactly chunk (1, 1, 1)
    Octree::Cursor cursor;
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {1, 1, 1}), std::uint64_t(6 * 32 * 32));
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {0, 1, 1}), std::uint64_t(0));
    tree.fillBox({{64, 32, 32}, {95, 63, 63}}); // its +x neighbour: the shared wall disappears
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {1, 1, 1}), std::uint64_t(5 * 32 * 32));
    // The grid's own boundary is a wall too.
    Octree whole(5);
    whole.fillBox(whole.bounds());
    QCOMPARE(ChunkMesher::countFaces(whole, cursor, {0, 0, 0}), std::uint64_t(6 * 32 * 32));
}

void TestChunkMesher::affectedChunks()
{
    const Octree tree(7); // 4 x 4 x 4 chunks
    auto sorted = [&](Index3 v) {
        std::vector<Index3> c = ChunkMesher::affectedChunks(tree, v);
        std::sort(c.begin(), c.end());
        return c;
    };
    QCOMPARE(sorted({40, 40, 40}), (std::vector<Index3>{{1, 1, 1}}));
    QCOMPARE(sorted({32, 40, 40}), (std::vector<Index3>{{0, 1, 1}, {1, 1, 1}}));
    QCOMPARE(sorted({63, 40, 40}), (std::vector<Index3>{{1, 1, 1}, {2, 1, 1}}));
    QCOMPARE(sorted({31, 31, 31}), (std::vector<Index3>{{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {1, 0, 0}}));
    QCOMPARE(sorted({0, 0, 0}), (std::vector<Index3>{{0, 0, 0}})); // nothing outside the grid
    QCOMPARE(sorted({127, 127, 127}), (std::vector<Index3>{{3, 3, 3}}));
}

QTEST_APPLESS_MAIN(TestChunkMesher)
#include "TestChunkMesher.moc"
