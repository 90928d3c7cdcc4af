// Tests for editor/src/ChunkMesher.h: exposed faces per chunk against a
// brute-force count on random scenes (faces across chunk borders and on
// the grid boundary included), the geometry of every quad, and which chunks
// an edit touches; the AO shade of every face (ChunkMesh::shades) against
// AmbientOcclusion::value, and the chunks near an edit (chunksNear).
#include "FaceCount.h"

#include <ChunkMesher.h>

#include <QTest>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <random>
#include <set>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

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
    void shadesAreTheAoValuesOfTheFaces();
    void facesTheAoDoesNotKnowAreUnshaded();
    void chunksNear();
};

void TestChunkMesher::facesMatchBruteForce_data()
{
    QTest::addColumn<int>("levels");
    QTest::addColumn<double>("density");
    QTest::newRow("1 level (inside one brick)") << 1 << 0.5;
    QTest::newRow("2 levels (one clipped chunk)") << 2 << 0.5;
    QTest::newRow("3 levels, dense") << 3 << 0.9;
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
    const std::uint64_t expected = test::bruteForceExposedFaces(tree);
    QCOMPARE(counted, expected);
    QCOMPARE(built, expected);
}

void TestChunkMesher::quadsAreOutwardUnitSquaresOnExposedFaces()
{
    // Plain meshes are greedy rectangles: expanded back into unit faces,
    // they must tile the exposed faces exactly (each once, none missing).
    const Octree tree = randomTree(6, 0.3, 99u);
    Octree::Cursor cursor;
    std::set<std::pair<Index3, Index3>> seen; // (solid voxel, normal)
    std::uint64_t quads = 0;
    for (const Index3& chunk : allChunks(tree)) {
        const ChunkMesh mesh = ChunkMesher::build(tree, cursor, chunk);
        QCOMPARE(mesh.points.size(), mesh.normals.size());
        quads += mesh.quadCount();
        const Index3 origin = ChunkMesher::chunkOrigin(chunk);
        for (std::size_t f = 0; f < mesh.quadCount(); ++f) {
            glm::dvec3 p[4];
            for (int k = 0; k < 4; ++k)
                p[k] = {mesh.points[12 * f + 3 * k], mesh.points[12 * f + 3 * k + 1], mesh.points[12 * f + 3 * k + 2]};
            const glm::dvec3 n(mesh.normals[12 * f], mesh.normals[12 * f + 1], mesh.normals[12 * f + 2]);
            for (int k = 0; k < 4; ++k)
                QCOMPARE(glm::dvec3(mesh.normals[12 * f + 3 * k], mesh.normals[12 * f + 3 * k + 1],
                                    mesh.normals[12 * f + 3 * k + 2]),
                         n);
            // An axis-aligned rectangle of whole voxels, counter-clockwise
            // seen from outside, in the plane normal to n.
            const glm::dvec3 lo = glm::min(glm::min(p[0], p[1]), glm::min(p[2], p[3]));
            const glm::dvec3 hi = glm::max(glm::max(p[0], p[1]), glm::max(p[2], p[3]));
            QCOMPARE(glm::dot(hi - lo, glm::abs(n)), 0.0);
            QCOMPARE(glm::length(p[2] - p[0]), glm::length(hi - lo)); // opposite corners
            QVERIFY(glm::dot(glm::cross(p[1] - p[0], p[2] - p[0]), n) > 0.0);
            QVERIFY(p[3] - p[0] == p[2] - p[1]); // a parallelogram
            const glm::dvec3 size = hi - lo + glm::abs(n);
            for (int k = 0; k < int(size.z); ++k)
                for (int j = 0; j < int(size.y); ++j)
                    for (int i = 0; i < int(size.x); ++i) {
                        // The unit face's centre, half a voxel inside, is a
                        // solid voxel; half a voxel outside, an empty one.
                        glm::dvec3 centre = lo + glm::dvec3(i, j, k) + 0.5 * (glm::dvec3(1.0) - glm::abs(n));
                        const glm::dvec3 inside = centre - 0.5 * n, outside = centre + 0.5 * n;
                        const Index3 in{origin.x + std::int64_t(std::floor(inside.x)),
                                        origin.y + std::int64_t(std::floor(inside.y)),
                                        origin.z + std::int64_t(std::floor(inside.z))};
                        const Index3 out{origin.x + std::int64_t(std::floor(outside.x)),
                                         origin.y + std::int64_t(std::floor(outside.y)),
                                         origin.z + std::int64_t(std::floor(outside.z))};
                        QVERIFY(tree.isSolid(in.x, in.y, in.z));
                        QVERIFY(!tree.isSolid(out.x, out.y, out.z));
                        QVERIFY(
                            seen.insert({in, Index3{std::int64_t(n.x), std::int64_t(n.y), std::int64_t(n.z)}}).second);
                    }
        }
    }
    QVERIFY(quads < seen.size()); // merging happened
    QCOMPARE(std::uint64_t(seen.size()), test::bruteForceExposedFaces(tree));
}

void TestChunkMesher::fullChunkShowsOnlyItsSurface()
{
    Octree tree(7);
    tree.fillBox({{32, 32, 32}, {63, 63, 63}}); // exactly chunk (1, 1, 1)
    Octree::Cursor cursor;
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {1, 1, 1}), std::uint64_t(6 * 32 * 32));
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {0, 1, 1}), std::uint64_t(0));
    const ChunkMesh cube = ChunkMesher::build(tree, cursor, {1, 1, 1});
    QCOMPARE(cube.quadCount(), std::size_t(6)); // one rectangle per side
    QCOMPARE(cube.faceCount(), std::uint64_t(6 * 32 * 32));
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

namespace {

/// A floor slab and a tower across the chunk borders at 32: the floor
/// around the tower's foot is occluded, the tower's top is open sky.
Octree floorAndTower()
{
    Octree tree(6);
    tree.fillBox({{0, 0, 0}, {63, 1, 63}});
    tree.fillBox({{24, 2, 24}, {40, 30, 40}});
    return tree;
}

/// (voxel, AO face index) of face f of `mesh`, from its geometry alone.
std::pair<Index3, int> faceOf(const ChunkMesh& mesh, std::size_t f, Index3 origin)
{
    const float* p = &mesh.points[12 * f];
    const float* n = &mesh.normals[12 * f];
    Index3 v = origin;
    // The centre of the quad (corners 0 and 2 are opposite), half a voxel inside.
    v.x += std::int64_t(std::floor((p[0] + p[6]) * 0.5 - 0.5 * n[0]));
    v.y += std::int64_t(std::floor((p[1] + p[7]) * 0.5 - 0.5 * n[1]));
    v.z += std::int64_t(std::floor((p[2] + p[8]) * 0.5 - 0.5 * n[2]));
    const int axis = n[0] != 0.0f ? 0 : n[1] != 0.0f ? 1 : 2;
    return {v, 2 * axis + (n[axis] < 0.0f ? 1 : 0)};
}

} // namespace

void TestChunkMesher::shadesAreTheAoValuesOfTheFaces()
{
    const Octree tree = floorAndTower();
    AmbientOcclusion ao;
    ao.compute(tree);
    Octree::Cursor cursor;
    std::size_t faces = 0, darker = 0, open = 0;
    for (const Index3& chunk : allChunks(tree)) {
        QVERIFY(ChunkMesher::build(tree, cursor, chunk).shades.empty()); // no AO, no shades
        const ChunkMesh mesh = ChunkMesher::build(tree, cursor, chunk, &ao);
        QCOMPARE(mesh.shades.size(), mesh.quadCount());
        QCOMPARE(std::uint64_t(mesh.quadCount()), mesh.faceCount()); // with AO: one quad per face
        for (std::size_t f = 0; f < mesh.quadCount(); ++f) {
            const auto [voxel, face] = faceOf(mesh, f, ChunkMesher::chunkOrigin(chunk));
            const std::optional<float> expected = ao.value(voxel, face);
            QVERIFY(expected.has_value()); // every drawn face is an exposed face of the AO
            QCOMPARE(mesh.shades[f], *expected);
            darker += mesh.shades[f] < 0.9f;
            open += mesh.shades[f] == 1.0f;
        }
        faces += mesh.faceCount();
    }
    QCOMPARE(faces, ao.faceCount()); // and every exposed face is drawn
    QVERIFY(darker > 0);
    QVERIFY(open > 0);
    // The floor right at the tower's foot is darker than the open floor far away.
    QVERIFY(*ao.value({23, 1, 30}, 2) < *ao.value({2, 1, 2}, 2));
}

void TestChunkMesher::facesTheAoDoesNotKnowAreUnshaded()
{
    Octree tree = floorAndTower();
    AmbientOcclusion ao;
    ao.compute(tree);
    tree.setSolid(10, 2, 10, true); // after the AO: its faces are unknown to it
    Octree::Cursor cursor;
    const ChunkMesh mesh = ChunkMesher::build(tree, cursor, {0, 0, 0}, &ao);
    std::size_t unknown = 0;
    for (std::size_t f = 0; f < mesh.quadCount(); ++f) {
        const auto [voxel, face] = faceOf(mesh, f, {0, 0, 0});
        if (voxel == Index3{10, 2, 10}) {
            QCOMPARE(mesh.shades[f], 1.0f);
            ++unknown;
        }
    }
    QCOMPARE(unknown, std::size_t(5)); // its bottom face rests on the floor
}

void TestChunkMesher::chunksNear()
{
    const Octree tree(7); // 4^3 chunks
    const auto near = [&](Box b, std::int64_t r) {
        return ChunkMesher::chunksNear(tree, std::span<const Box>(&b, 1), r);
    };
    QCOMPARE(near({{64, 64, 64}, {64, 64, 64}}, 0), (std::vector<Index3>{{2, 2, 2}}));
    QCOMPARE(near({{64, 64, 64}, {64, 64, 64}}, 1).size(), std::size_t(8)); // 63 is in chunk 1
    QCOMPARE(near({{0, 0, 0}, {0, 0, 0}}, 40).size(), std::size_t(8));      // clipped at 0; 40 is in chunk 1
    QCOMPARE(near({{0, 0, 0}, {0, 0, 0}}, 1000).size(), std::size_t(64));   // clipped to the grid
    QCOMPARE(near({{10, 0, 0}, {70, 0, 0}}, 0), (std::vector<Index3>{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}));
    const std::vector<Box> two{{{0, 0, 0}, {0, 0, 0}}, {{1, 1, 1}, {1, 1, 1}}};
    QCOMPARE(ChunkMesher::chunksNear(tree, two, 0), (std::vector<Index3>{{0, 0, 0}})); // no duplicates
}

QTEST_APPLESS_MAIN(TestChunkMesher)
#include "TestChunkMesher.moc"
