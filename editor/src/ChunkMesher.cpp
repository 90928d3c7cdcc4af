#include "ChunkMesher.h"

#include <algorithm>
#include <array>
#include <bit>
#include <memory>
#include <tuple>

namespace voxtree::editor {

namespace {

constexpr int kPadded = int(ChunkMesher::kChunkSize) + 2; ///< chunk plus a one-voxel border on each side
constexpr std::uint64_t kInterior = (std::uint64_t{1} << ChunkMesher::kChunkSize) - 1;

/// The chunk's voxels and their border as bits: row (y, z) of the padded
/// block, bit x, all indices shifted by one (bit 0 is local x = -1).
struct Occupancy {
    std::array<std::uint64_t, kPadded * kPadded> rows{};
    std::uint64_t& row(int y, int z) { return rows[std::size_t(z * kPadded + y)]; }
    std::uint64_t row(int y, int z) const { return rows[std::size_t(z * kPadded + y)]; }
};

/// Reads the padded block; false when the chunk itself has no solid voxel.
bool readOccupancy(const Octree& tree, Octree::Cursor& cursor, Index3 origin, Occupancy& occ)
{
    // The grid clips the block: voxels outside it read as empty (isSolid is
    // false there), so faces on the grid boundary are exposed.
    const std::int64_t last = tree.size() - 1;
    const Index3 lo{std::max<std::int64_t>(origin.x - 1, 0), std::max<std::int64_t>(origin.y - 1, 0),
                    std::max<std::int64_t>(origin.z - 1, 0)};
    const Index3 hi{std::min(origin.x + ChunkMesher::kChunkSize, last),
                    std::min(origin.y + ChunkMesher::kChunkSize, last),
                    std::min(origin.z + ChunkMesher::kChunkSize, last)};
    // Brick by brick (the octree's 4x4x4 leaves, voxtree/Coord.h): one
    // probe answers all 64 voxels, spread into the rows' bits.
    for (std::int64_t bz = lo.z & ~std::int64_t{3}; bz <= hi.z; bz += 4)
        for (std::int64_t by = lo.y & ~std::int64_t{3}; by <= hi.y; by += 4)
            for (std::int64_t bx = lo.x & ~std::int64_t{3}; bx <= hi.x; bx += 4) {
                const std::uint64_t brick =
                    tree.brickBits(cursor, std::uint32_t(bx), std::uint32_t(by), std::uint32_t(bz));
                if (brick == 0)
                    continue;
                // Bits of x in [lo.x, hi.x] of this brick, then placed at
                // padded bit x - origin.x + 1 (bx - origin.x + 1 >= -3).
                const int x0 = int(std::max(bx, lo.x) - bx), x1 = int(std::min(bx + 3, hi.x) - bx);
                const std::uint64_t keep = ((std::uint64_t{1} << (x1 + 1)) - 1) & ~((std::uint64_t{1} << x0) - 1);
                const std::int64_t shift = bx - origin.x + 1;
                for (std::int64_t z = std::max(bz, lo.z); z <= std::min(bz + 3, hi.z); ++z)
                    for (std::int64_t y = std::max(by, lo.y); y <= std::min(by + 3, hi.y); ++y) {
                        const std::uint64_t four = (brick >> (((y & 3) << 2) | ((z & 3) << 4))) & keep;
                        if (four != 0)
                            occ.row(int(y - origin.y + 1), int(z - origin.z + 1)) |=
                                shift >= 0 ? four << shift : four >> -shift;
                    }
            }
    for (int pz = 1; pz <= ChunkMesher::kChunkSize; ++pz)
        for (int py = 1; py <= ChunkMesher::kChunkSize; ++py)
            if ((occ.row(py, pz) >> 1) & kInterior)
                return true;
    return false;
}

/// Masks (bit x = chunk-local voxel x) of the exposed faces of row (y, z),
/// in the order +x, -x, +y, -y, +z, -z.
std::array<std::uint64_t, 6> exposedFaces(const Occupancy& occ, int y, int z)
{
    const int py = y + 1, pz = z + 1;
    const std::uint64_t r = occ.row(py, pz);
    const std::uint64_t solid = (r >> 1) & kInterior;
    return {solid & ~((r >> 2) & kInterior),
            solid & ~(r & kInterior),
            solid & ~((occ.row(py + 1, pz) >> 1) & kInterior),
            solid & ~((occ.row(py - 1, pz) >> 1) & kInterior),
            solid & ~((occ.row(py, pz + 1) >> 1) & kInterior),
            solid & ~((occ.row(py, pz - 1) >> 1) & kInterior)};
}

struct FaceShape {
    std::array<std::array<float, 3>, 4> corners; ///< offsets from the voxel's min corner, CCW from outside
    std::array<float, 3> normal;
};

// Corner order checked by (c1 - c0) x (c2 - c0) == normal.
constexpr std::array<FaceShape, 6> kFaces = {{
    {{{{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}}, {1, 0, 0}},
    {{{{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}}}, {-1, 0, 0}},
    {{{{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}}}, {0, 1, 0}},
    {{{{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}}}, {0, -1, 0}},
    {{{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}}, {0, 0, 1}},
    {{{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}}, {0, 0, -1}},
}};

} // namespace

std::vector<Index3> ChunkMesher::affectedChunks(const Octree& tree, Index3 v)
{
    const Index3 own = chunkOf(v);
    std::vector<Index3> chunks{own};
    const std::int64_t c[3] = {v.x, v.y, v.z};
    for (int axis = 0; axis < 3; ++axis) {
        const std::int64_t inChunk = c[axis] & (kChunkSize - 1);
        for (int side : {-1, 1}) {
            if ((side < 0 && inChunk != 0) || (side > 0 && inChunk != kChunkSize - 1))
                continue;
            Index3 n = v;
            (axis == 0 ? n.x : axis == 1 ? n.y : n.z) += side;
            if (tree.inBounds(n.x, n.y, n.z))
                chunks.push_back(chunkOf(n));
        }
    }
    return chunks;
}

std::vector<Index3> ChunkMesher::chunksNear(const Octree& tree, std::span<const Box> boxes, std::int64_t radius)
{
    const std::int64_t last = tree.size() - 1;
    const std::int64_t r = std::clamp<std::int64_t>(radius, 0, tree.size()); // max() for an infinite distance
    std::vector<Index3> out;
    for (const Box& b : boxes) {
        const Index3 lo =
            chunkOf({std::clamp<std::int64_t>(b.min.x - r, 0, last), std::clamp<std::int64_t>(b.min.y - r, 0, last),
                     std::clamp<std::int64_t>(b.min.z - r, 0, last)});
        const Index3 hi =
            chunkOf({std::clamp<std::int64_t>(b.max.x + r, 0, last), std::clamp<std::int64_t>(b.max.y + r, 0, last),
                     std::clamp<std::int64_t>(b.max.z + r, 0, last)});
        for (std::int64_t z = lo.z; z <= hi.z; ++z)
            for (std::int64_t y = lo.y; y <= hi.y; ++y)
                for (std::int64_t x = lo.x; x <= hi.x; ++x)
                    out.push_back({x, y, z});
    }
    std::sort(out.begin(), out.end(),
              [](const Index3& a, const Index3& b) { return std::tie(a.z, a.y, a.x) < std::tie(b.z, b.y, b.x); });
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

namespace {

using Lattice = std::array<int, 3>; ///< a voxel corner, chunk-local

/// One greedy rectangle: face direction f, corners in the order of f's
/// template (counter-clockwise seen from outside).
struct Rect {
    std::size_t f;
    std::array<Lattice, 4> corners;
};

/// Rectangle of face `f`'s unit template at voxel `v`, stretched to
/// `extent` voxels per axis (1 along the normal).
Rect makeRect(std::size_t f, const Lattice& v, const Lattice& extent)
{
    Rect r{f, {}};
    for (std::size_t k = 0; k < 4; ++k)
        for (std::size_t a = 0; a < 3; ++a)
            r.corners[k][a] = v[a] + int(kFaces[f].corners[k][a]) * extent[a];
    return r;
}

/// The lattice points of a chunk (0..kChunkSize per axis) as bits.
class LatticeSet {
public:
    void insert(const Lattice& p) { mBits[index(p) >> 6] |= std::uint64_t{1} << (index(p) & 63); }
    bool contains(const Lattice& p) const { return (mBits[index(p) >> 6] >> (index(p) & 63)) & 1; }

private:
    static constexpr std::size_t kSide = std::size_t(ChunkMesher::kChunkSize) + 1;
    static std::size_t index(const Lattice& p)
    {
        return (std::size_t(p[2]) * kSide + std::size_t(p[1])) * kSide + std::size_t(p[0]);
    }
    std::array<std::uint64_t, (kSide * kSide * kSide + 63) / 64> mBits{};
};

/// True when the segment a-b (axis-aligned) lies in a plane of the chunk's
/// border, where cells of the neighbouring chunk can share it.
bool inBorderPlane(const Lattice& a, const Lattice& b)
{
    for (std::size_t axis = 0; axis < 3; ++axis)
        if (a[axis] == b[axis] && (a[axis] == 0 || a[axis] == int(ChunkMesher::kChunkSize)))
            return true;
    return false;
}

/// A rectangle's boundary with the points its edges must carry: its
/// corners, the ends of other rectangles' edges along the same line, and
/// every lattice point of an edge in a border plane (see ChunkMesh).
struct Outline {
    std::uint32_t first = 0;    ///< into the shared point list, corner 0 first, counter-clockwise
    std::uint32_t count = 0;    ///< points, at least the 4 corners
    std::uint32_t opposite = 0; ///< index (within the outline) of corner 2

    std::uint32_t triangles() const { return count - 2; }
};

/// Walks `r`'s edges; `ends[a]` holds the ends of the chunk's rectangle
/// edges along axis a. Another rectangle can share a stretch of r's edge
/// only along that edge's line, so only its edges' ends along that axis
/// matter (a rectangle across the line touches it in a point, not an edge).
Outline outline(const Rect& r, const std::array<LatticeSet, 3>& ends, std::vector<Lattice>& points)
{
    Outline o;
    o.first = std::uint32_t(points.size());
    for (std::size_t k = 0; k < 4; ++k) {
        const Lattice& a = r.corners[k];
        const Lattice& b = r.corners[(k + 1) % 4];
        if (k == 2)
            o.opposite = std::uint32_t(points.size()) - o.first;
        points.push_back(a);
        const std::size_t axis = a[0] != b[0] ? 0 : a[1] != b[1] ? 1 : 2;
        const int step = b[axis] > a[axis] ? 1 : -1;
        const bool border = inBorderPlane(a, b);
        for (Lattice p = a; (p[axis] += step) != b[axis];)
            if (border || ends[axis].contains(p))
                points.push_back(p);
    }
    o.count = std::uint32_t(points.size()) - o.first;
    return o;
}

/// Writes outline `o` of rectangle `r` as count - 2 triangles, none
/// degenerate: a zipper between chain A (corner 0 to corner 2 through
/// corner 1) and chain B (corner 0 to corner 2 through corner 3). Each
/// triangle has two consecutive points of one chain, on one side's line,
/// and one of the other chain, which lies on that line only if it is
/// corner 0 or corner 2; corner 0 is used by the first triangle only and
/// neither chain reaches corner 2 before the last. (No other cell reaches
/// inside a rectangle: a face that meets its plane does so where exposure
/// changes, i.e. on its boundary; so the inner edges touch no other cell.)
void writeTriangles(const Rect& r, const Outline& o, const Lattice* points, std::uint32_t base, float* xyz,
                    float* normals, std::uint32_t* cells)
{
    const std::array<float, 3>& normal = kFaces[r.f].normal;
    for (std::uint32_t i = 0; i < o.count; ++i) {
        float* p = xyz + 3 * (base + i);
        float* n = normals + 3 * (base + i);
        p[0] = float(points[i][0]), p[1] = float(points[i][1]), p[2] = float(points[i][2]);
        n[0] = normal[0], n[1] = normal[1], n[2] = normal[2];
    }
    auto triangle = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
        cells[0] = base + a, cells[1] = base + b, cells[2] = base + c;
        cells += 3;
    };
    // Chain A is 0, 1, ..., opposite; chain B is 0, count - 1, ..., opposite.
    const std::uint32_t n = o.count, last = o.opposite;
    std::uint32_t a = 1, b = n - 1; // the chains' current points
    triangle(0, a, b);
    while (a + 1 != last || b - 1 != last) {
        // Advance the chain with more points left (never onto corner 2).
        const std::uint32_t leftA = last - a, leftB = b - last;
        if (a + 1 != last && (leftA >= leftB || b - 1 == last)) {
            triangle(a, a + 1, b);
            ++a;
        } else {
            triangle(a, b - 1, b);
            --b;
        }
    }
    triangle(a, last, b);
}

/// Greedy rectangles of one slice: rows[v] holds bit u for each exposed
/// face at (u, v); emits each rectangle through `out(u, v, width, height)`
/// and clears the rows.
template <class Out> void greedySlice(std::array<std::uint64_t, ChunkMesher::kChunkSize>& rows, Out&& out)
{
    constexpr int n = int(ChunkMesher::kChunkSize);
    for (int v = 0; v < n; ++v)
        while (rows[std::size_t(v)] != 0) {
            const std::uint64_t row = rows[std::size_t(v)];
            const int u = std::countr_zero(row);
            const int w = std::countr_one(row >> u);
            const std::uint64_t run = (w == 64 ? ~std::uint64_t{0} : ((std::uint64_t{1} << w) - 1)) << u;
            int h = 1;
            while (v + h < n && (rows[std::size_t(v + h)] & run) == run)
                ++h;
            for (int k = 0; k < h; ++k)
                rows[std::size_t(v + k)] &= ~run;
            out(u, v, w, h);
        }
}

/// Every exposed face of the chunk as greedy rectangles, slice by slice,
/// then each rectangle as watertight triangles.
void buildGreedy(const Occupancy& occ, ChunkMesh& mesh)
{
    constexpr int n = int(ChunkMesher::kChunkSize);
    using Slice = std::array<std::uint64_t, ChunkMesher::kChunkSize>;
    // Slices per face direction: +-y faces in slice y (rows z, bits x), +-z
    // in slice z (rows y, bits x), +-x in slice x (rows z, bits y: the
    // exposed masks are rows along x, so those are transposed).
    std::array<std::array<Slice, ChunkMesher::kChunkSize>, 6> slices{};
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y) {
            const auto exposed = exposedFaces(occ, y, z);
            for (std::size_t f : {2u, 3u})
                slices[f][std::size_t(y)][std::size_t(z)] = exposed[f];
            for (std::size_t f : {4u, 5u})
                slices[f][std::size_t(z)][std::size_t(y)] = exposed[f];
            for (std::size_t f : {0u, 1u})
                for (std::uint64_t m = exposed[f]; m != 0; m &= m - 1)
                    slices[f][std::size_t(std::countr_zero(m))][std::size_t(z)] |= std::uint64_t{1} << y;
        }
    std::vector<Rect> rects;
    auto ends = std::make_unique<std::array<LatticeSet, 3>>();
    for (std::size_t f = 0; f < 6; ++f)
        for (int s = 0; s < n; ++s)
            greedySlice(slices[f][std::size_t(s)], [&](int u, int v, int w, int h) {
                mesh.faces += std::uint64_t(w) * std::uint64_t(h);
                if (f < 2) // x = s, y = u, z = v
                    rects.push_back(makeRect(f, {s, u, v}, {1, w, h}));
                else if (f < 4) // y = s, x = u, z = v
                    rects.push_back(makeRect(f, {u, s, v}, {w, 1, h}));
                else // z = s, x = u, y = v
                    rects.push_back(makeRect(f, {u, v, s}, {w, h, 1}));
                // Each corner ends an edge along each axis of the plane.
                for (std::size_t axis = 0; axis < 3; ++axis)
                    if (axis != f / 2)
                        for (const Lattice& c : rects.back().corners)
                            (*ends)[axis].insert(c);
            });
    std::vector<Lattice> points;
    points.reserve(rects.size() * 6);
    std::vector<Outline> outlines;
    outlines.reserve(rects.size());
    std::size_t triangles = 0;
    for (const Rect& r : rects) {
        outlines.push_back(outline(r, *ends, points));
        triangles += outlines.back().triangles();
    }
    const std::size_t vertices = points.size();
    mesh.points.resize(3 * vertices);
    mesh.normals.resize(3 * vertices);
    mesh.cells.resize(3 * triangles);
    std::uint32_t* cells = mesh.cells.data();
    for (std::size_t i = 0; i < rects.size(); ++i) {
        const Outline& o = outlines[i];
        writeTriangles(rects[i], o, points.data() + o.first, o.first, mesh.points.data(), mesh.normals.data(), cells);
        cells += 3 * o.triangles();
    }
}

/// What to draw for face `face` of voxel v: its AO value, or, for a face
/// the AO does not know yet (painted or uncovered after the values were
/// computed, while their update is on its way), a known value of the same
/// place, so new faces do not flash fully lit for the update's duration:
/// the face it covers or uncovers in the same direction (v - n, v + n: the
/// values are those of the tree before the edit), else the mean of the known
/// faces around the empty cell it faces (the faces bounding a = v + n, and
/// those of a itself when a was just erased), else 1.
float shadeOf(const AmbientOcclusion& ao, Index3 v, int face)
{
    if (const std::optional<float> known = ao.value(v, face))
        return *known;
    const glm::ivec3 n = AmbientOcclusion::faceNormal(face);
    const Index3 step{n.x, n.y, n.z};
    for (const Index3 w : {v - step, v + step})
        if (const std::optional<float> known = ao.value(w, face))
            return *known;
    const Index3 a = v + step;
    float sum = 0.0f;
    int count = 0;
    for (int g = 0; g < 6; ++g) {
        const glm::ivec3 m = AmbientOcclusion::faceNormal(g);
        for (const Index3 w : {a - Index3{m.x, m.y, m.z}, a})
            if (const std::optional<float> known = ao.value(w, g)) {
                sum += *known;
                ++count;
            }
    }
    return count > 0 ? sum / float(count) : 1.0f;
}

} // namespace

ChunkMesh ChunkMesher::build(const Octree& tree, Octree::Cursor& cursor, Index3 chunk, const AmbientOcclusion* ao)
{
    ChunkMesh mesh;
    mesh.cornersPerCell = ao ? 4 : 3;
    Occupancy occ;
    if (!readOccupancy(tree, cursor, chunkOrigin(chunk), occ))
        return mesh;
    if (!ao) {
        buildGreedy(occ, mesh); // counts the faces as the rectangles' areas
        return mesh;
    }
    std::size_t faces = 0;
    for (int z = 0; z < kChunkSize; ++z)
        for (int y = 0; y < kChunkSize; ++y)
            for (std::uint64_t m : exposedFaces(occ, y, z))
                faces += std::size_t(std::popcount(m));
    mesh.faces = faces;
    mesh.points.reserve(faces * 12);
    mesh.normals.reserve(faces * 12);
    mesh.cells.reserve(faces * 4);
    mesh.shades.reserve(faces);
    const Index3 origin = chunkOrigin(chunk);
    for (int z = 0; z < kChunkSize; ++z)
        for (int y = 0; y < kChunkSize; ++y) {
            const auto exposed = exposedFaces(occ, y, z);
            for (std::size_t f = 0; f < 6; ++f)
                for (std::uint64_t m = exposed[f]; m != 0; m &= m - 1) {
                    const int x = std::countr_zero(m);
                    const FaceShape& shape = kFaces[f];
                    for (const auto& c : shape.corners) {
                        mesh.cells.push_back(std::uint32_t(mesh.points.size() / 3));
                        mesh.points.insert(mesh.points.end(), {float(x) + c[0], float(y) + c[1], float(z) + c[2]});
                        mesh.normals.insert(mesh.normals.end(), shape.normal.begin(), shape.normal.end());
                    }
                    mesh.shades.push_back(shadeOf(*ao, origin + Index3{x, y, z}, int(f)));
                }
        }
    return mesh;
}

std::uint64_t ChunkMesher::countFaces(const Octree& tree, Octree::Cursor& cursor, Index3 chunk)
{
    Occupancy occ;
    if (!readOccupancy(tree, cursor, chunkOrigin(chunk), occ))
        return 0;
    std::uint64_t faces = 0;
    for (int z = 0; z < kChunkSize; ++z)
        for (int y = 0; y < kChunkSize; ++y)
            for (std::uint64_t m : exposedFaces(occ, y, z))
                faces += std::uint64_t(std::popcount(m));
    return faces;
}

} // namespace voxtree::editor
