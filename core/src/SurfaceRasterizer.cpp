#include "SurfaceRasterizer.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace voxtree {

namespace {

/// Slack, in voxels, on an index range computed from a linear form: far
/// above the rounding of the division (relative 2^-50 of coordinates below
/// 2^23), far below the distance between voxel centres.
constexpr double kIndexMargin = 1e-6;

std::int64_t clampIndex(double v)
{
    // Local coordinates are within a few 2^21; clamp anything wild.
    return std::int64_t(std::clamp(v, -4e15, 4e15));
}

/// floor and ceil of a clamped value, without the libm rounding sequence.
std::int64_t floorIndex(double v)
{
    v = std::clamp(v, -4e15, 4e15);
    const std::int64_t i = std::int64_t(v);
    return i - (double(i) > v ? 1 : 0);
}
std::int64_t ceilIndex(double v)
{
    v = std::clamp(v, -4e15, 4e15);
    const std::int64_t i = std::int64_t(v);
    return i + (double(i) < v ? 1 : 0);
}

/// What the linear form of one separating axis says about a voxel centre.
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

/// Along one line of centres x (voxel units relative to the box corner):
/// the x that may pass every axis narrowed in so far ([mayLo, mayHi]) and
/// those that surely pass them all ([sureLo, sureHi]).
struct LineRange {
    double mayLo = -INFINITY, mayHi = INFINITY, sureLo = -INFINITY, sureHi = INFINITY;
    bool fail = false;

    /// Index range [first, last] of the centres x = i - lo + 1/2, i in [lo, hi].
    void may(std::int64_t lo, std::int64_t hi, std::int64_t& first, std::int64_t& last) const
    {
        first = std::max(lo, lo + ceilIndex(mayLo - 0.5 - kIndexMargin));
        last = std::min(hi, lo + floorIndex(mayHi - 0.5 + kIndexMargin));
    }
    void sure(std::int64_t lo, std::int64_t hi, std::int64_t& first, std::int64_t& last) const
    {
        first = std::max(lo, lo + ceilIndex(sureLo - 0.5 + kIndexMargin));
        last = std::min(hi, lo + floorIndex(sureHi - 0.5 - kIndexMargin));
    }
};

/// A LinearAxis along a line of centres: g = base + slope * x. Where g is
/// within twice the slack of [lo, hi]'s ends, LineRange leaves the verdict
/// to the exact test; the doubled slack covers the rounding of the
/// division (its numerator's rounding is far below the slack).
struct LineAxis {
    LinearAxis axis;
    double slope = 0.0, inv = 0.0;
    double may0 = 0.0, may1 = 0.0, sure0 = 0.0, sure1 = 0.0; ///< bounds on g, in the order x grows

    static LineAxis along(const LinearAxis& a, int k)
    {
        LineAxis l;
        l.axis = a;
        l.slope = a.a[k];
        if (l.slope == 0.0)
            return l;
        l.inv = 1.0 / l.slope;
        const double s2 = 2.0 * a.slack;
        const bool up = l.slope > 0.0;
        l.may0 = up ? a.lo - s2 : a.hi + s2;
        l.may1 = up ? a.hi + s2 : a.lo - s2;
        l.sure0 = up ? a.lo + s2 : a.hi - s2;
        l.sure1 = up ? a.hi - s2 : a.lo + s2;
        return l;
    }
    void narrow(double base, LineRange& r) const
    {
        if (slope == 0.0) {
            const Verdict v = axis.classify(base);
            if (v == Verdict::Fail)
                r.fail = true;
            else if (v == Verdict::Unsure)
                r.sureLo = INFINITY;
            return;
        }
        r.mayLo = std::max(r.mayLo, (may0 - base) * inv);
        r.mayHi = std::min(r.mayHi, (may1 - base) * inv);
        r.sureLo = std::max(r.sureLo, (sure0 - base) * inv);
        r.sureHi = std::min(r.sureHi, (sure1 - base) * inv);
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
    // Rows along u, columns along v within a row, voxels along W (the axis
    // of the normal's largest component) within a column.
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
    // The ten axes other than the box normals as linear forms, each along
    // the line where it varies: the three edge axes of W (independent of
    // the centre's W) along a row, the plane and the edge axes of u and v
    // along a column. The v ones do not depend on the column, so their
    // range is computed once per row.
    LineAxis col[3], inU[3], inV[3];
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3& e = t.edge(i);
        col[i] = LineAxis::along(LinearAxis::edge<W>(e, p, extent), v);
        inU[i] = LineAxis::along(LinearAxis::edge<u>(e, p, extent), W);
        inV[i] = LineAxis::along(LinearAxis::edge<v>(e, p, extent), W);
    }
    const LineAxis plane = LineAxis::along(LinearAxis::make(n, radius, p, extent), W);
    glm::dvec3 c;
    for (std::int64_t a = lo[u]; a <= hi[u]; ++a) {
        c[u] = double(a) + 0.5;
        const double cu = c[u] - o[u];
        LineRange row, inRow;
        for (int i = 0; i < 3; ++i) {
            col[i].narrow(col[i].axis.a[u] * cu, row);
            inV[i].narrow(inV[i].axis.a[u] * cu, inRow);
        }
        if (row.fail || inRow.fail)
            continue;
        std::int64_t b0, b1, sb0, sb1;
        row.may(lo[v], hi[v], b0, b1);
        row.sure(lo[v], hi[v], sb0, sb1);
        const double planeU = plane.axis.a[u] * cu;
        for (std::int64_t b = b0; b <= b1; ++b) {
            c[v] = double(b) + 0.5;
            const double cv = c[v] - o[v];
            if (b < sb0 || b > sb1) {
                // Near an edge of the projection along W: the exact edge
                // axes of W decide the whole column.
                c[W] = double(lo[W]) + 0.5;
                if (!t.passesEdgeAxes<W>(t.relative(c)))
                    continue;
            }
            LineRange column = inRow;
            plane.narrow(planeU + plane.axis.a[v] * cv, column);
            for (int i = 0; i < 3; ++i)
                inU[i].narrow(inU[i].axis.a[v] * cv, column);
            if (column.fail)
                continue;
            std::int64_t k0, k1, sk0, sk1;
            column.may(lo[W], hi[W], k0, k1);
            column.sure(lo[W], hi[W], sk0, sk1);
            std::int64_t idx[3];
            idx[u] = a;
            idx[v] = b;
            for (std::int64_t k = k0; k <= k1; ++k) {
                const bool sure = k >= sk0 && k <= sk1;
                if (!sure || mThin) {
                    c[W] = double(k) + 0.5;
                    const TriangleVoxelTest::Relative r = t.relative(c);
                    if (!sure && !(t.passesPlane(r) && t.passesEdgeAxes<u>(r) && t.passesEdgeAxes<v>(r)))
                        continue;
                    if (!accept(t, r))
                        continue;
                }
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
