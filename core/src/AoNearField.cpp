#include "AoNearField.h"

#include <voxtree/Error.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

namespace voxtree {

namespace {

/// Does the ray from c along d enter the unit box at o within (0, maxT]?
bool rayEntersBox(const glm::dvec3& c, const glm::dvec3& d, const glm::dvec3& o, double maxT)
{
    double enter = 0.0, exit = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (!(c[a] > o[a] && c[a] < o[a] + 1.0))
                return false;
            continue;
        }
        double t0 = (o[a] - c[a]) / d[a], t1 = (o[a] + 1.0 - c[a]) / d[a];
        if (t0 > t1)
            std::swap(t0, t1);
        enter = std::max(enter, t0);
        exit = std::min(exit, t1);
    }
    return enter < exit && enter <= maxT;
}

} // namespace

AoNearField::AoNearField(std::span<const glm::dvec3> directions, double distance)
{
    VOXTREE_ASSERT(directions.size() == std::size_t(kBins));
    for (int face = 0; face < 6; ++face) {
        const int axis = face / 2, sign = face % 2 == 0 ? 1 : -1, u = (axis + 1) % 3, w = (axis + 2) % 3;
        Stencil& s = mStencils[std::size_t(face)];
        for (int a = 0; a < 3; ++a) {
            s.lo[a] = a != axis ? -kRadius : (sign > 0 ? 1 : -kRadius);
            s.dims[a] = a != axis ? 2 * kRadius + 1 : kRadius;
        }
        s.masks.assign(std::size_t(s.dims[0] * s.dims[1] * s.dims[2]), Mask{});
        // The face's centre relative to its voxel's min corner.
        glm::dvec3 c(0.5);
        c[axis] = sign > 0 ? 1.0 : 0.0;
        std::vector<glm::dvec3> grid(directions.size());
        for (std::size_t i = 0; i < directions.size(); ++i) {
            grid[i][u] = directions[i].x;
            grid[i][w] = directions[i].y;
            grid[i][axis] = double(sign) * directions[i].z;
        }
        std::size_t at = 0;
        for (int z = 0; z < s.dims[2]; ++z)
            for (int y = 0; y < s.dims[1]; ++y)
                for (int x = 0; x < s.dims[0]; ++x, ++at) {
                    const glm::dvec3 o{double(s.lo[0] + x), double(s.lo[1] + y), double(s.lo[2] + z)};
                    for (std::size_t i = 0; i < grid.size(); ++i)
                        if (rayEntersBox(c, grid[i], o, distance))
                            s.masks[at].w[i / 64] |= std::uint64_t{1} << (i % 64);
                }
    }
}

void AoNearField::load(const Octree& tree, Octree::Cursor& cursor, Index3 v, Window& window)
{
    const Index3 b{v.x & ~std::int64_t{3}, v.y & ~std::int64_t{3}, v.z & ~std::int64_t{3}};
    if (b == window.brick)
        return;
    window.brick = b;
    for (auto& plane : window.rows)
        plane.fill(0);
    for (int dz = 0; dz < 3; ++dz)
        for (int dy = 0; dy < 3; ++dy)
            for (int dx = 0; dx < 3; ++dx) {
                const std::int64_t x = b.x + 4 * (dx - 1), y = b.y + 4 * (dy - 1), z = b.z + 4 * (dz - 1);
                if (!tree.inBounds(x, y, z))
                    continue;
                const std::uint64_t bits = tree.brickBits(cursor, std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
                if (bits == 0)
                    continue;
                for (int r = 0; r < 16; ++r) {
                    const auto row = std::uint16_t((bits >> (4 * r)) & 0xFu);
                    window.rows[std::size_t(4 * dz + r / 4)][std::size_t(4 * dy + r % 4)] |=
                        std::uint16_t(row << (4 * dx));
                }
            }
}

AoNearField::Mask AoNearField::blocked(const Window& window, Index3 v, int face) const
{
    VOXTREE_ASSERT(window.brick == (Index3{v.x & ~std::int64_t{3}, v.y & ~std::int64_t{3}, v.z & ~std::int64_t{3}}));
    const Stencil& s = mStencils[std::size_t(face)];
    // The box's min corner in window coordinates.
    const int x0 = int(v.x & 3) + 4 + s.lo[0], y0 = int(v.y & 3) + 4 + s.lo[1], z0 = int(v.z & 3) + 4 + s.lo[2];
    const unsigned rowMask = (1u << s.dims[0]) - 1u;
    Mask out;
    const Mask* m = s.masks.data();
    for (int z = 0; z < s.dims[2]; ++z)
        for (int y = 0; y < s.dims[1]; ++y, m += s.dims[0]) {
            unsigned bits = (unsigned(window.rows[std::size_t(z0 + z)][std::size_t(y0 + y)]) >> x0) & rowMask;
            while (bits) {
                out |= m[std::countr_zero(bits)];
                bits &= bits - 1;
            }
        }
    return out;
}

} // namespace voxtree
