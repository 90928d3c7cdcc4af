#include "SurfaceRasterizer.h"

#include <glm/geometric.hpp>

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

/// What the linear form of one separating axis says about a voxel centre.
/// Ordered so that std::min combines the axes of one test.
enum class Verdict { Fail, Unsure, Pass };

/// One separating axis of TriangleVoxelTest as a linear form: with
/// p_j = vertex_j - o and g = a . (centre - o), the exact test computes
/// d_j = a . (vertex_j - centre) = a . p_j - g and passes when
/// min d_j <= rad and max d_j >= -rad, i.e. when g lies in [lo, hi] =
/// [min a . p_j - rad, max a . p_j + rad] in real arithmetic. `slack`
/// bounds the rounding of both computations (a few ulps of |a|_1 times the
/// extent of the numbers involved, taken 2^11 times over): outside
/// [lo - slack, hi + slack] the exact test surely fails, inside
/// (lo + slack, hi - slack) it surely passes, and in between only the
/// exact expression decides. An axis that is exactly zero always passes
/// (the exact test computes d_j = 0 against rad = 0).
struct LinearAxis {
    glm::dvec3 a{0.0};
    double lo = -INFINITY, hi = INFINITY, slack = 0.0;

    static LinearAxis make(const glm::dvec3& a, double rad, const glm::dvec3 p[3], double extent)
    {
        LinearAxis x;
        x.a = a;
        const double norm = std::abs(a.x) + std::abs(a.y) + std::abs(a.z);
        if (norm == 0.0)
            return x;
        const double d0 = glm::dot(a, p[0]), d1 = glm::dot(a, p[1]), d2 = glm::dot(a, p[2]);
        x.lo = std::min({d0, d1, d2}) - rad;
        x.hi = std::max({d0, d1, d2}) + rad;
        x.slack = norm * extent * 0x1p-40 + 0x1p-960;
        return x;
    }
    /// The axis edge x unit(axis) of TriangleVoxelTest::passesEdgeAxes<Axis>.
    template <int Axis> static LinearAxis edge(const glm::dvec3& e, const glm::dvec3 p[3], double extent)
    {
        constexpr int u = (Axis + 1) % 3, v = (Axis + 2) % 3;
        glm::dvec3 a{0.0};
        a[u] = e[v];
        a[v] = -e[u];
        return make(a, 0.5 * (std::abs(e[v]) + std::abs(e[u])), p, extent);
    }
    Verdict classify(double g) const
    {
        if (g > lo + slack && g < hi - slack)
            return Verdict::Pass;
        if (g < lo - slack || g > hi + slack)
            return Verdict::Fail;
        return Verdict::Unsure;
    }
};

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
    // Centres relative to the box corner `o` (exact: small half-integers).
    const glm::dvec3 o{double(lo[0]), double(lo[1]), double(lo[2])};
    const glm::dvec3 p[3] = {t.vertex(0) - o, t.vertex(1) - o, t.vertex(2) - o};
    double extent = 0.0;
    for (int k = 0; k < 3; ++k)
        extent = std::max(extent, std::max({p[0][k], p[1][k], p[2][k]}) - std::min({p[0][k], p[1][k], p[2][k]}));
    extent += 2.0; // every centre tested is within one voxel of the bounds
    // The plane and the three edge axes of W, u and v as linear forms.
    const LinearAxis plane = LinearAxis::make(n, radius, p, extent);
    LinearAxis col[3], inU[3], inV[3];
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3& e = t.edge(i);
        col[i] = LinearAxis::edge<W>(e, p, extent);
        inU[i] = LinearAxis::edge<u>(e, p, extent);
        inV[i] = LinearAxis::edge<v>(e, p, extent);
    }
    const double invNW = n[W] != 0.0 ? 1.0 / n[W] : 0.0;
    glm::dvec3 c;
    for (std::int64_t a = lo[u]; a <= hi[u]; ++a) {
        c[u] = double(a) + 0.5;
        const double cu = c[u] - o[u];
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
        double gCol[3], gU[3], gV[3];
        for (int i = 0; i < 3; ++i)
            gV[i] = inV[i].a[u] * cu; // the v axes do not depend on c[v]
        const double planeU = plane.a[u] * cu;
        for (std::int64_t b = b0; b <= b1; ++b) {
            c[v] = double(b) + 0.5;
            const double cv = c[v] - o[v];
            // The column's own test: certain from the linear forms except
            // within rounding distance of a boundary, where the exact
            // expression of TriangleVoxelTest decides.
            Verdict column = Verdict::Pass;
            for (int i = 0; i < 3 && column != Verdict::Fail; ++i) {
                gCol[i] = col[i].a[u] * cu + col[i].a[v] * cv;
                column = std::min(column, col[i].classify(gCol[i]));
            }
            if (column == Verdict::Fail)
                continue;
            if (column == Verdict::Unsure) {
                c[W] = double(lo[W]) + 0.5;
                if (!t.passesEdgeAxes<W>(t.relative(c)))
                    continue;
            }
            for (int i = 0; i < 3; ++i)
                gU[i] = inU[i].a[v] * cv;
            const double planeUV = planeU + plane.a[v] * cv;
            std::int64_t k0 = lo[W], k1 = hi[W];
            if (n[W] != 0.0) {
                // Centres along W that can pass the plane axis, widened.
                const double t1 = (plane.lo - plane.slack - planeUV) * invNW;
                const double t2 = (plane.hi + plane.slack - planeUV) * invNW;
                k0 = std::max(k0, clampIndex(std::ceil(o[W] + std::min(t1, t2) - kColumnMargin - 0.5)));
                k1 = std::min(k1, clampIndex(std::floor(o[W] + std::max(t1, t2) + kColumnMargin - 0.5)));
            }
            for (std::int64_t k = k0; k <= k1; ++k) {
                const double cw = double(k - lo[W]) + 0.5;
                Verdict verdict = plane.classify(planeUV + plane.a[W] * cw);
                for (int i = 0; i < 3; ++i) {
                    verdict = std::min(verdict, inU[i].classify(gU[i] + inU[i].a[W] * cw));
                    verdict = std::min(verdict, inV[i].classify(gV[i] + inV[i].a[W] * cw));
                }
                if (verdict == Verdict::Fail)
                    continue;
                if (verdict == Verdict::Unsure || mThin) {
                    c[W] = double(k) + 0.5;
                    const TriangleVoxelTest::Relative r = t.relative(c);
                    if (verdict == Verdict::Unsure &&
                        !(t.passesPlane(r) && t.passesEdgeAxes<u>(r) && t.passesEdgeAxes<v>(r)))
                        continue;
                    if (!accept(t, r))
                        continue;
                }
                std::int64_t idx[3];
                idx[u] = a;
                idx[v] = b;
                idx[W] = k;
                out.set(std::uint32_t(idx[0]), std::uint32_t(idx[1]), std::uint32_t(idx[2]));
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
