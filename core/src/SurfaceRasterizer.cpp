#include "SurfaceRasterizer.h"

#include <algorithm>
#include <cmath>

namespace voxtree {

namespace {

/// Slack, in voxels, on the plane's reach along a column: far above the
/// rounding of the range computation, far below one voxel.
constexpr double kColumnMargin = 1e-6;
/// The same along a row of columns, where the slope can be 1000 times
/// steeper (edges whose slope is steeper still are not used to prune).
constexpr double kRowMargin = 1e-4;

std::int64_t clampIndex(double v)
{
    // Local coordinates are within a few 2^21; clamp anything wild.
    return std::int64_t(std::clamp(v, -4e15, 4e15));
}

} // namespace

void SurfaceRasterizer::range(double a, double b, std::int64_t clipLo, std::int64_t clipHi, std::int64_t& lo,
                              std::int64_t& hi)
{
    // Voxel i = [i, i+1] meets [a, b] iff i <= b and i + 1 >= a.
    lo = std::max(clampIndex(std::ceil(a)) - 1, clipLo);
    hi = std::min(clampIndex(std::floor(b)), clipHi);
}

bool SurfaceRasterizer::clippedBounds(const TriangleVoxelTest& t, std::int64_t lo[3], std::int64_t hi[3]) const
{
    const std::int64_t clipLo[3] = {mClip.min.x, mClip.min.y, mClip.min.z};
    const std::int64_t clipHi[3] = {mClip.max.x, mClip.max.y, mClip.max.z};
    for (int k = 0; k < 3; ++k) {
        const double a = std::min({t.vertex(0)[k], t.vertex(1)[k], t.vertex(2)[k]});
        const double b = std::max({t.vertex(0)[k], t.vertex(1)[k], t.vertex(2)[k]});
        range(a, b, clipLo[k], clipHi[k], lo[k], hi[k]);
        if (lo[k] > hi[k])
            return false;
    }
    return true;
}

void SurfaceRasterizer::rasterize(const TriangleVoxelTest& t, BrickMap& out) const
{
    std::int64_t lo[3], hi[3];
    if (!clippedBounds(t, lo, hi))
        return;
    const glm::dvec3 an = glm::abs(t.normal());
    if (an.x >= an.y && an.x >= an.z)
        sweep<0>(t, lo, hi, out);
    else if (an.y >= an.z)
        sweep<1>(t, lo, hi, out);
    else
        sweep<2>(t, lo, hi, out);
}

template <int W>
void SurfaceRasterizer::sweep(const TriangleVoxelTest& t, const std::int64_t lo[3], const std::int64_t hi[3],
                              BrickMap& out) const
{
    // Columns along W, the axis of the normal's largest component.
    constexpr int u = (W + 1) % 3, v = (W + 2) % 3;
    const glm::dvec3& n = t.normal();
    const double radius = 0.5 * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
    glm::dvec3 c;
    for (std::int64_t a = lo[u]; a <= hi[u]; ++a) {
        c[u] = double(a) + 0.5;
        // The columns of this row that can pass the three edge axes of W
        // form an interval of b: each axis is linear in c[v] for fixed c[u].
        // Computed with a margin; passesEdgeAxes<W> still decides.
        double vLo = -INFINITY, vHi = INFINITY;
        for (int k = 0; k < 3; ++k) {
            const glm::dvec3& e = t.edge(k);
            const double A = e[v], B = e[u];
            if (!(std::abs(B) >= 1e-3 * (std::abs(A) + std::abs(B))))
                continue; // nearly independent of c[v]: no pruning from this edge
            const double rad = 0.5 * (std::abs(A) + std::abs(B));
            double kMin = INFINITY, kMax = -INFINITY;
            for (int i = 0; i < 3; ++i) {
                const double K = A * (t.vertex(i)[u] - c[u]) - B * t.vertex(i)[v];
                kMin = std::min(kMin, K);
                kMax = std::max(kMax, K);
            }
            const double x1 = (rad - kMin) / B, x2 = (-rad - kMax) / B;
            vLo = std::max(vLo, std::min(x1, x2));
            vHi = std::min(vHi, std::max(x1, x2));
        }
        const std::int64_t b0 = std::max(lo[v], clampIndex(std::ceil(vLo - kRowMargin - 0.5)));
        const std::int64_t b1 = std::min(hi[v], clampIndex(std::floor(vHi + kRowMargin - 0.5)));
        for (std::int64_t b = b0; b <= b1; ++b) {
            c[v] = double(b) + 0.5;
            c[W] = double(lo[W]) + 0.5;
            if (!t.passesEdgeAxes<W>(t.relative(c)))
                continue;
            std::int64_t k0 = lo[W], k1 = hi[W];
            if (n[W] != 0.0) {
                // Centres along W where |n . (v_i - c)| <= radius for some
                // vertex i (a superset of what passesPlane accepts), widened.
                double cMin = INFINITY, cMax = -INFINITY;
                for (int i = 0; i < 3; ++i) {
                    const glm::dvec3& vi = t.vertex(i);
                    const double s = n[u] * (vi[u] - c[u]) + n[v] * (vi[v] - c[v]);
                    const double t1 = vi[W] + (s - radius) / n[W], t2 = vi[W] + (s + radius) / n[W];
                    cMin = std::min(cMin, std::min(t1, t2));
                    cMax = std::max(cMax, std::max(t1, t2));
                }
                k0 = std::max(k0, clampIndex(std::ceil(cMin - kColumnMargin - 0.5)));
                k1 = std::min(k1, clampIndex(std::floor(cMax + kColumnMargin - 0.5)));
            }
            for (std::int64_t k = k0; k <= k1; ++k) {
                c[W] = double(k) + 0.5;
                const TriangleVoxelTest::Relative r = t.relative(c);
                if (t.passesPlane(r) && t.passesEdgeAxes<u>(r) && t.passesEdgeAxes<v>(r) && accept(t, r)) {
                    std::int64_t idx[3];
                    idx[u] = a;
                    idx[v] = b;
                    idx[W] = k;
                    out.set(std::uint32_t(idx[0]), std::uint32_t(idx[1]), std::uint32_t(idx[2]));
                }
            }
        }
    }
}

void SurfaceRasterizer::rasterizeBruteForce(const TriangleVoxelTest& t, BrickMap& out) const
{
    std::int64_t lo[3], hi[3];
    if (!clippedBounds(t, lo, hi))
        return;
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
        for (std::int64_t y = lo[1]; y <= hi[1]; ++y)
            for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
                const TriangleVoxelTest::Relative r = t.relative({double(x) + 0.5, double(y) + 0.5, double(z) + 0.5});
                if (t.passesEdgeAxes<0>(r) && t.passesEdgeAxes<1>(r) && t.passesEdgeAxes<2>(r) && t.passesPlane(r) &&
                    accept(t, r))
                    out.set(std::uint32_t(x), std::uint32_t(y), std::uint32_t(z));
            }
}

} // namespace voxtree
