// Tests for editor/src/ChunkMesher.h: exposed faces per chunk against a
// brute-force count on random scenes (faces across chunk borders and on
// the grid boundary included), the geometry of every cell (tiling the
// exposed faces, watertight: no T-junctions), and which chunks
// an edit touches; the AO shade of every face (ChunkMesh::shades) against
// AmbientOcclusion::value, and the chunks near an edit (chunksNear).
#include "FaceCount.h"

#include <ChunkMesher.h>

#include <QTest>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <cmath>
#include <map>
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

/// Plateaus of random heights on 6x6 tiles: large flat rectangles meeting
/// steps, the case where greedy rectangles meet at T-junctions.
Octree terraces(int levels, unsigned seed)
{
    Octree tree(levels);
    std::mt19937 rng(seed);
    const std::int64_t n = tree.size();
    std::uniform_int_distribution<std::int64_t> height(1, n / 2);
    const std::int64_t tiles = (n + 5) / 6;
    std::vector<std::int64_t> heights(std::size_t(tiles * tiles));
    for (auto& h : heights)
        h = height(rng);
    for (std::int64_t z = 0; z < n; ++z)
        for (std::int64_t x = 0; x < n; ++x)
            tree.fillBox({{x, 0, z}, {x, heights[std::size_t((z / 6) * tiles + x / 6)], z}});
    return tree;
}

} // namespace

class TestChunkMesher : public QObject {
    Q_OBJECT
private slots:
    void facesMatchBruteForce_data();
    void facesMatchBruteForce();
    void cellsTileTheExposedFacesExactly_data();
    void cellsTileTheExposedFacesExactly();
    void surfaceIsWatertight_data();
    void surfaceIsWatertight();
    void fullChunkShowsOnlyItsSurface();
    void affectedChunks();
    void shadesAreTheAoValuesOfTheFaces();
    void facesTheAoDoesNotKnowBorrowNearbyShades();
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

void TestChunkMesher::cellsTileTheExposedFacesExactly_data()
{
    QTest::addColumn<bool>("terraced"); // else random
    QTest::addColumn<bool>("shaded");
    QTest::newRow("random, plain: greedy triangles") << false << false;
    QTest::newRow("terraces, plain: greedy triangles") << true << false;
    QTest::newRow("random, ao: unit quads") << false << true;
}

void TestChunkMesher::cellsTileTheExposedFacesExactly()
{
    // Every cell is flat, axis-aligned, counter-clockwise seen from outside
    // and not degenerate; each unit face's sample point is covered by
    // exactly one cell, that face is exposed, and the cells' area is the
    // number of exposed faces (so nothing is covered twice or outside).
    QFETCH(bool, terraced);
    QFETCH(bool, shaded);
    const Octree tree = terraced ? terraces(6, 5u) : randomTree(6, 0.3, 99u);
    AmbientOcclusion ao(AoSettings{AoMode::Sky});
    if (shaded)
        ao.compute(tree);
    Octree::Cursor cursor;
    std::map<std::pair<Index3, int>, int> covered; // (solid voxel, AO face index) -> cells over its sample point
    double area = 0.0;
    std::size_t cells = 0, faces = 0;
    for (const Index3& chunk : allChunks(tree)) {
        const ChunkMesh mesh = ChunkMesher::build(tree, cursor, chunk, shaded ? &ao : nullptr);
        QCOMPARE(mesh.points.size(), mesh.normals.size());
        QCOMPARE(mesh.cornersPerCell, shaded ? 4 : 3);
        QCOMPARE(mesh.cells.size() % std::size_t(mesh.cornersPerCell), std::size_t(0));
        cells += mesh.cellCount();
        faces += mesh.faceCount();
        const Index3 origin = ChunkMesher::chunkOrigin(chunk);
        for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
            const std::size_t k = std::size_t(mesh.cornersPerCell);
            std::vector<glm::dvec3> p(k);
            const std::uint32_t* ids = &mesh.cells[c * k];
            for (std::size_t i = 0; i < k; ++i)
                QVERIFY(ids[i] < mesh.points.size() / 3);
            const glm::dvec3 n(mesh.normals[3 * ids[0]], mesh.normals[3 * ids[0] + 1], mesh.normals[3 * ids[0] + 2]);
            QCOMPARE(glm::dot(n, n), 1.0);
            QCOMPARE(std::abs(n.x) + std::abs(n.y) + std::abs(n.z), 1.0);
            for (std::size_t i = 0; i < k; ++i) {
                p[i] = {mesh.points[3 * ids[i]], mesh.points[3 * ids[i] + 1], mesh.points[3 * ids[i] + 2]};
                QCOMPARE(
                    glm::dvec3(mesh.normals[3 * ids[i]], mesh.normals[3 * ids[i] + 1], mesh.normals[3 * ids[i] + 2]),
                    n);
                QCOMPARE(glm::dot(p[i] - p[0], n), 0.0); // flat, in the plane normal to n
            }
            // Convex and counter-clockwise seen from outside (+n): every
            // corner turns left; twice the area from the corners' fan.
            double twiceArea = 0.0;
            for (std::size_t i = 0; i < k; ++i) {
                const glm::dvec3 e1 = p[(i + 1) % k] - p[i], e2 = p[(i + 2) % k] - p[(i + 1) % k];
                QVERIFY(glm::dot(glm::cross(e1, e2), n) > 0.0);
                if (i >= 1 && i + 1 < k)
                    twiceArea += glm::dot(glm::cross(p[i] - p[0], p[i + 1] - p[0]), n);
            }
            area += 0.5 * twiceArea;
            // The unit faces whose sample point (generic, on no cell edge)
            // lies strictly inside the cell.
            const int axis = n.x != 0.0 ? 0 : n.y != 0.0 ? 1 : 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
            glm::dvec3 lo = p[0], hi = p[0];
            for (const glm::dvec3& q : p) {
                lo = glm::min(lo, q);
                hi = glm::max(hi, q);
            }
            for (int j = int(std::floor(lo[v])); j < int(std::ceil(hi[v])); ++j)
                for (int i = int(std::floor(lo[u])); i < int(std::ceil(hi[u])); ++i) {
                    glm::dvec3 sample = p[0];
                    sample[u] = i + 0.3183;
                    sample[v] = j + 0.4142;
                    bool inside = true;
                    for (std::size_t e = 0; e < k && inside; ++e)
                        inside = glm::dot(glm::cross(p[(e + 1) % k] - p[e], sample - p[e]), n) > 0.0;
                    if (!inside)
                        continue;
                    const glm::dvec3 in = sample - 0.5 * n, out = sample + 0.5 * n;
                    const Index3 vin{origin.x + std::int64_t(std::floor(in.x)),
                                     origin.y + std::int64_t(std::floor(in.y)),
                                     origin.z + std::int64_t(std::floor(in.z))};
                    const Index3 vout{origin.x + std::int64_t(std::floor(out.x)),
                                      origin.y + std::int64_t(std::floor(out.y)),
                                      origin.z + std::int64_t(std::floor(out.z))};
                    QVERIFY(tree.isSolid(vin.x, vin.y, vin.z));
                    QVERIFY(!tree.isSolid(vout.x, vout.y, vout.z));
                    ++covered[{vin, 2 * axis + (n[axis] < 0.0 ? 1 : 0)}];
                }
        }
    }
    const std::uint64_t exposed = test::bruteForceExposedFaces(tree);
    QCOMPARE(std::uint64_t(faces), exposed);
    QCOMPARE(std::uint64_t(covered.size()), exposed);
    for (const auto& [face, count] : covered)
        QCOMPARE(count, 1);
    QCOMPARE(area, double(exposed));
    if (shaded)
        QCOMPARE(std::uint64_t(cells), exposed); // one unit quad per face
    else if (terraced)
        QVERIFY(cells < exposed / 4); // merging happened (two triangles per face without it)
}

namespace {

/// A vertex in whole voxels of the grid (cells' positions are chunk local).
std::array<std::int64_t, 3> gridVertex(const ChunkMesh& mesh, std::uint32_t id, Index3 origin)
{
    const float* p = &mesh.points[3 * std::size_t(id)];
    for (int a = 0; a < 3; ++a)
        if (p[a] != std::floor(p[a]))
            qFatal("vertex %u is not on the voxel lattice", id);
    return {origin.x + std::int64_t(p[0]), origin.y + std::int64_t(p[1]), origin.z + std::int64_t(p[2])};
}

} // namespace

void TestChunkMesher::surfaceIsWatertight_data()
{
    QTest::addColumn<int>("scene"); // 0 random, 1 terraces
    QTest::addColumn<int>("levels");
    QTest::addColumn<double>("density"); // random scenes
    QTest::addColumn<bool>("shaded");
    QTest::newRow("random 64^3") << 0 << 6 << 0.3 << false;
    QTest::newRow("random 64^3, dense") << 0 << 6 << 0.7 << false;
    QTest::newRow("terraces 128^3") << 1 << 7 << 0.0 << false;
    QTest::newRow("terraces 32^3, one chunk") << 1 << 5 << 0.0 << false;
    QTest::newRow("terraces 16^3, a clipped chunk") << 1 << 4 << 0.0 << false;
    QTest::newRow("terraces 128^3, ao quads") << 1 << 7 << 0.0 << true;
}

void TestChunkMesher::surfaceIsWatertight()
{
    // A closed surface without T-junctions: every edge of every cell, over
    // all chunks, is used as often in one direction as in the other (a
    // T-junction leaves a long edge one way and two short ones the other;
    // rasterized, it shows cracks along silhouettes and chunk borders).
    QFETCH(int, scene);
    QFETCH(int, levels);
    QFETCH(double, density);
    QFETCH(bool, shaded);
    const Octree tree = scene == 0 ? randomTree(levels, density, 7u) : terraces(levels, 11u);
    AmbientOcclusion ao(AoSettings{AoMode::Sky});
    if (shaded)
        ao.compute(tree);
    Octree::Cursor cursor;
    std::map<std::pair<std::array<std::int64_t, 3>, std::array<std::int64_t, 3>>, int> edges;
    std::size_t triangles = 0;
    for (const Index3& chunk : allChunks(tree)) {
        const ChunkMesh mesh = ChunkMesher::build(tree, cursor, chunk, shaded ? &ao : nullptr);
        triangles += mesh.triangleCount();
        const Index3 origin = ChunkMesher::chunkOrigin(chunk);
        const std::size_t k = std::size_t(mesh.cornersPerCell);
        for (std::size_t c = 0; c < mesh.cellCount(); ++c)
            for (std::size_t i = 0; i < k; ++i) {
                auto a = gridVertex(mesh, mesh.cells[c * k + i], origin);
                auto b = gridVertex(mesh, mesh.cells[c * k + (i + 1) % k], origin);
                // +1 for a -> b, -1 for b -> a, keyed by the ordered pair.
                if (a < b)
                    ++edges[{a, b}];
                else
                    --edges[{b, a}];
            }
    }
    QVERIFY(triangles > 0);
    std::size_t unmatched = 0;
    for (const auto& [edge, balance] : edges)
        unmatched += balance != 0;
    QCOMPARE(unmatched, std::size_t(0));
}

void TestChunkMesher::fullChunkShowsOnlyItsSurface()
{
    Octree tree(7);
    tree.fillBox({{32, 32, 32}, {63, 63, 63}}); // exactly chunk (1, 1, 1)
    Octree::Cursor cursor;
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {1, 1, 1}), std::uint64_t(6 * 32 * 32));
    QCOMPARE(ChunkMesher::countFaces(tree, cursor, {0, 1, 1}), std::uint64_t(0));
    const ChunkMesh cube = ChunkMesher::build(tree, cursor, {1, 1, 1});
    // One rectangle per side; its edges lie in the chunk's border planes,
    // so they are cut at every voxel: 128 points, 126 triangles.
    QCOMPARE(cube.triangleCount(), std::size_t(6 * (4 * 32 - 2)));
    tree.clear();
    tree.fillBox({{40, 40, 40}, {43, 43, 43}}); // a block inside the chunk: two triangles per side
    QCOMPARE(ChunkMesher::build(tree, cursor, {1, 1, 1}).triangleCount(), std::size_t(12));
    tree.clear();
    tree.fillBox({{32, 32, 32}, {63, 63, 63}});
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
        QCOMPARE(mesh.shades.size(), mesh.cellCount());
        QCOMPARE(mesh.cornersPerCell, 4);
        QCOMPARE(std::uint64_t(mesh.cellCount()), mesh.faceCount()); // with AO: one quad per face
        for (std::size_t f = 0; f < mesh.cellCount(); ++f) {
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

namespace {

/// The shade of every face of chunk 0 of `tree` with `ao` by (voxel, face),
/// after checking that the faces `ao` knows are drawn with their values.
std::map<std::pair<Index3, int>, float> shadesOfChunkZero(const Octree& tree, const AmbientOcclusion& ao)
{
    Octree::Cursor cursor;
    const ChunkMesh mesh = ChunkMesher::build(tree, cursor, {0, 0, 0}, &ao);
    std::map<std::pair<Index3, int>, float> shades;
    for (std::size_t f = 0; f < mesh.cellCount(); ++f) {
        const auto key = faceOf(mesh, f, {0, 0, 0});
        if (const std::optional<float> known = ao.value(key.first, key.second); known && *known != mesh.shades[f])
            return {}; // a known face drawn with another value: the caller's checks fail
        shades[key] = mesh.shades[f];
    }
    return shades;
}

} // namespace

void TestChunkMesher::facesTheAoDoesNotKnowBorrowNearbyShades()
{
    // Faces made after the AO was computed (its update still on its way)
    // are drawn with the values of the faces they cover or uncover, or of
    // the faces around the empty cell they face, not fully lit.
    const Octree before = floorAndTower();
    AmbientOcclusion ao;
    ao.compute(before);
    const auto value = [&](Index3 v, int face) { return ao.value(v, face).value(); };
    {
        // A voxel painted on the floor at the tower's foot (the tower's -x
        // side is x = 24): its +x side touches the tower.
        Octree tree = before;
        tree.setSolid(23, 2, 30, true);
        const auto shades = shadesOfChunkZero(tree, ao);
        QVERIFY(!shades.empty());
        const float top = value({23, 1, 30}, 2); // the floor face it covers
        QVERIFY(top < 0.9f);
        QCOMPARE(shades.at({{23, 2, 30}, 2}), top);
        QCOMPARE(shades.at({{23, 2, 30}, 1}), value({24, 2, 30}, 1)); // -x: the tower face it covers
        // +-z: the floor face and the tower face around the cell in front.
        QCOMPARE(shades.at({{23, 2, 30}, 4}), (value({23, 1, 31}, 2) + value({24, 2, 31}, 1)) / 2.0f);
        QCOMPARE(shades.at({{23, 2, 30}, 5}), (value({23, 1, 29}, 2) + value({24, 2, 29}, 1)) / 2.0f);
        QVERIFY(!shades.contains({{23, 2, 30}, 0})); // against the tower
        QVERIFY(!shades.contains({{23, 2, 30}, 3})); // on the floor
    }
    {
        // A floor voxel erased at the same place: the pit's five faces are
        // new, and the only known face around is the erased voxel's top.
        Octree tree = before;
        tree.setSolid(23, 1, 30, false);
        const auto shades = shadesOfChunkZero(tree, ao);
        QVERIFY(!shades.empty());
        const float erasedTop = value({23, 1, 30}, 2);
        const std::pair<Index3, int> pit[] = {
            {{23, 0, 30}, 2}, {{22, 1, 30}, 0}, {{24, 1, 30}, 1}, {{23, 1, 29}, 4}, {{23, 1, 31}, 5}};
        for (const auto& face : pit) {
            QVERIFY(!ao.value(face.first, face.second));
            QCOMPARE(shades.at(face), erasedTop);
        }
    }
    {
        // Nothing known around: fully lit.
        Octree tree = before;
        tree.setSolid(8, 20, 8, true); // floating in the open
        const auto shades = shadesOfChunkZero(tree, ao);
        for (int face = 0; face < 6; ++face)
            QCOMPARE(shades.at({{8, 20, 8}, face}), 1.0f);
    }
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
