#include "SurfaceRasterizer.h"

#include "CpuFeatures.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <optional>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define VOXTREE_SMALL_BOX_AVX512 1
#endif

namespace voxtree {

namespace {

/// Slack, in voxels, on an index range computed from a linear form: far
/// above the rounding of the division (relative 2^-50 of coordinates below
/// 2^23), far below the distance between voxel centres.
constexpr double kIndexMargin = 1e-6;

/// floor and ceil of a value clamped to +-4e15 (local coordinates are
/// within a few 2^21; anything wild is clamped), without the libm calls.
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
    // ceilIndex / floorIndex: clampIndex(std::ceil(a)), clampIndex(std::floor(b)) without the libm calls.
    lo = std::max(ceilIndex(a) - 1, clipLo);
    hi = std::min(floorIndex(b), clipHi);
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
#ifdef VOXTREE_SMALL_BOX_AVX512
    if (hi[0] - lo[0] < kSmallBox && hi[1] - lo[1] < kSmallBox && hi[2] - lo[2] < kSmallBox && smallBoxEnabled()) {
        smallBox(t, lo, hi, out);
        return;
    }
#endif
    const glm::dvec3 an = glm::abs(t.normal());
    if (an.x >= an.y && an.x >= an.z)
        sweep<0>(t, lo, hi, out);
    else if (an.y >= an.z)
        sweep<1>(t, lo, hi, out);
    else
        sweep<2>(t, lo, hi, out);
}

#ifdef VOXTREE_SMALL_BOX_AVX512

namespace {

/// 8 doubles: 8 voxels of a row (smallBox) or 8 separating axes (DiamondAxes).
using Lanes = __m512d;

/// Voxels of one row passing one separating axis, as 8 lane bits: d_j are
/// the three vertices' values of the axis (TriangleVoxelTest computes the
/// same doubles), and the test fails when all three exceed rad or all
/// three are below -rad (for finite values the same as its min > rad ||
/// max < -rad).
__attribute__((target("avx512f"))) inline unsigned passes(Lanes d0, Lanes d1, Lanes d2, Lanes rad, Lanes negRad)
{
    const __mmask8 le = _mm512_cmp_pd_mask(d0, rad, _CMP_LE_OQ) | _mm512_cmp_pd_mask(d1, rad, _CMP_LE_OQ) |
                        _mm512_cmp_pd_mask(d2, rad, _CMP_LE_OQ);
    const __mmask8 ge = _mm512_cmp_pd_mask(d0, negRad, _CMP_GE_OQ) | _mm512_cmp_pd_mask(d1, negRad, _CMP_GE_OQ) |
                        _mm512_cmp_pd_mask(d2, negRad, _CMP_GE_OQ);
    return unsigned(le & ge);
}

/// The 23 axes of TriangleVoxelTest::overlapsDiamond (and one zero axis,
/// which always passes) in three groups of 8 lanes, with their radii.
struct DiamondAxes {
    alignas(64) double a[3][24];
    alignas(64) double rad[24];

    DiamondAxes(const TriangleVoxelTest& t, double margin)
    {
        glm::dvec3 axes[24];
        int k = 0;
        axes[k++] = t.normal();
        for (const auto& f : TriangleVoxelTest::kDiamondFaces)
            axes[k++] = {f[0], f[1], f[2]};
        for (int i = 0; i < 3; ++i)
            for (const auto& d : TriangleVoxelTest::kDiamondEdges)
                axes[k++] = glm::cross(t.edge(i), glm::dvec3(d[0], d[1], d[2]));
        axes[k++] = glm::dvec3(0.0);
        for (k = 0; k < 24; ++k) {
            const glm::dvec3& x = axes[k];
            const double inf = std::max({std::abs(x.x), std::abs(x.y), std::abs(x.z)});
            rad[k] = 0.5 * inf + margin * (std::abs(x.x) + std::abs(x.y) + std::abs(x.z));
            for (int c = 0; c < 3; ++c)
                a[c][k] = x[c];
        }
    }

    /// overlapsDiamond(r, margin): d_j = glm::dot(axis, r.p[j]), i.e.
    /// (a.x * p.x + a.y * p.y) + a.z * p.z, for all axes at once.
    __attribute__((target("avx512f"))) bool passes(const TriangleVoxelTest::Relative& r) const
    {
        unsigned all = 0xFFFFFFu, bits = 0;
        for (int g = 0; g < 3; ++g) {
            const Lanes ax = _mm512_load_pd(a[0] + 8 * g), ay = _mm512_load_pd(a[1] + 8 * g),
                        az = _mm512_load_pd(a[2] + 8 * g);
            Lanes d[3];
            for (int j = 0; j < 3; ++j)
                d[j] = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(ax, _mm512_set1_pd(r.p[j].x)),
                                                   _mm512_mul_pd(ay, _mm512_set1_pd(r.p[j].y))),
                                     _mm512_mul_pd(az, _mm512_set1_pd(r.p[j].z)));
            const Lanes vr = _mm512_load_pd(rad + 8 * g);
            bits |= voxtree::passes(d[0], d[1], d[2], vr, _mm512_sub_pd(_mm512_setzero_pd(), vr)) << (8 * g);
        }
        return bits == all;
    }
};

} // namespace

#endif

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
#ifdef VOXTREE_SMALL_BOX_AVX512
    std::optional<DiamondAxes> wide;
    if (mThin && smallBoxEnabled())
        wide.emplace(t, kDiamondMargin);
    const auto thinPasses = [&](const TriangleVoxelTest::Relative& r) { return wide ? wide->passes(r) : accept(t, r); };
#else
    const auto thinPasses = [&](const TriangleVoxelTest::Relative& r) { return accept(t, r); };
#endif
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
                    if (!thinPasses(r))
                        continue;
                }
                idx[W] = k;
                out.set(std::uint32_t(idx[0]), std::uint32_t(idx[1]), std::uint32_t(idx[2]));
            }
        }
    }
}

bool SurfaceRasterizer::smallBoxEnabled()
{
#ifdef VOXTREE_SMALL_BOX_AVX512
    return CpuFeatures::avx512();
#else
    return false;
#endif
}

#ifdef VOXTREE_SMALL_BOX_AVX512

namespace {

/// passesEdgeAxes<Axis> for every voxel of the box, by rows: rows[row]
/// holds the bits of the lanes that pass the three edge axes, with
/// LanesOnU choosing which of the two coordinates the axes depend on runs
/// along the lanes (u = Axis + 1, v = Axis + 2, mod 3). r[k][j] holds
/// vertex_j[k] - centre_k for the voxels along axis k.
template <int Axis, bool LanesOnU>
__attribute__((target("avx512f"))) void edgeRows(const TriangleVoxelTest& t, const Lanes (&r)[3][3], const int n[3],
                                                 unsigned rows[8])
{
    constexpr int u = (Axis + 1) % 3, v = (Axis + 2) % 3;
    constexpr int laneAxis = LanesOnU ? u : v, rowAxis = LanesOnU ? v : u;
    for (int row = 0; row < 8; ++row)
        rows[row] = row < n[rowAxis] ? (1u << n[laneAxis]) - 1 : 0u;
    for (int i = 0; i < 3; ++i) {
        const glm::dvec3& e = t.edge(i);
        const double rad = 0.5 * (std::abs(e[v]) + std::abs(e[u]));
        // d_j = e[v] * (vertex_j - centre)[u] - e[u] * (vertex_j - centre)[v].
        const Lanes fu = _mm512_set1_pd(e[v]), fv = _mm512_set1_pd(e[u]);
        const Lanes pu[3] = {_mm512_mul_pd(fu, r[u][0]), _mm512_mul_pd(fu, r[u][1]), _mm512_mul_pd(fu, r[u][2])};
        const Lanes pv[3] = {_mm512_mul_pd(fv, r[v][0]), _mm512_mul_pd(fv, r[v][1]), _mm512_mul_pd(fv, r[v][2])};
        alignas(64) double rowValue[3][8];
        for (int j = 0; j < 3; ++j)
            _mm512_store_pd(rowValue[j], LanesOnU ? pv[j] : pu[j]);
        const Lanes vRad = _mm512_set1_pd(rad), vNeg = _mm512_set1_pd(-rad);
        for (int row = 0; row < n[rowAxis]; ++row) {
            Lanes d[3];
            for (int j = 0; j < 3; ++j) {
                const Lanes other = _mm512_set1_pd(rowValue[j][row]);
                d[j] = LanesOnU ? _mm512_sub_pd(pu[j], other) : _mm512_sub_pd(other, pv[j]);
            }
            rows[row] &= passes(d[0], d[1], d[2], vRad, vNeg);
        }
    }
}

/// The 4 bits z = 0..3 of brick column (0, 0) for each 4-bit pattern.
constexpr std::uint64_t columnBits(unsigned nibble)
{
    std::uint64_t m = 0;
    for (unsigned z = 0; z < 4; ++z)
        if (nibble >> z & 1u)
            m |= std::uint64_t{1} << (16 * z);
    return m;
}
constexpr std::uint64_t kColumnBits[16] = {columnBits(0),  columnBits(1),  columnBits(2),  columnBits(3),
                                           columnBits(4),  columnBits(5),  columnBits(6),  columnBits(7),
                                           columnBits(8),  columnBits(9),  columnBits(10), columnBits(11),
                                           columnBits(12), columnBits(13), columnBits(14), columnBits(15)};

} // namespace

__attribute__((target("avx512f"))) void SurfaceRasterizer::smallBox(const TriangleVoxelTest& t,
                                                                    const std::int64_t lo[3], const std::int64_t hi[3],
                                                                    BrickMap& out) const
{
    // r[k][j], lane i: vertex_j[k] - (lo[k] + i + 1/2), as TriangleVoxelTest::relative computes it
    // (lo[k] + i and the half are exact in double).
    int n[3];
    Lanes r[3][3];
    const Lanes iota = _mm512_set_pd(7, 6, 5, 4, 3, 2, 1, 0), half = _mm512_set1_pd(0.5);
    for (int k = 0; k < 3; ++k) {
        n[k] = int(hi[k] - lo[k] + 1);
        const Lanes c = _mm512_add_pd(_mm512_add_pd(_mm512_set1_pd(double(lo[k])), iota), half);
        for (int j = 0; j < 3; ++j)
            r[k][j] = _mm512_sub_pd(_mm512_set1_pd(t.vertex(j)[k]), c);
    }
    // Edge axes: of x per y (lanes z), of y per x (lanes z), of z per x (lanes y).
    unsigned xRows[8], yRows[8], zRows[8];
    edgeRows<0, false>(t, r, n, xRows); // u = y (rows), v = z (lanes)
    edgeRows<1, true>(t, r, n, yRows);  // u = z (lanes), v = x (rows)
    edgeRows<2, false>(t, r, n, zRows); // u = x (rows), v = y (lanes)
    // The plane: d_j = (n.x * r_x + n.y * r_y) + n.z * r_z.
    const glm::dvec3& nrm = t.normal();
    alignas(64) double px[3][8], py[3][8];
    Lanes pz[3];
    for (int j = 0; j < 3; ++j) {
        _mm512_store_pd(px[j], _mm512_mul_pd(_mm512_set1_pd(nrm.x), r[0][j]));
        _mm512_store_pd(py[j], _mm512_mul_pd(_mm512_set1_pd(nrm.y), r[1][j]));
        pz[j] = _mm512_mul_pd(_mm512_set1_pd(nrm.z), r[2][j]);
    }
    const Lanes vRad = _mm512_set1_pd(t.planeRadius()), vNeg = _mm512_set1_pd(-t.planeRadius());
    std::optional<DiamondAxes> diamondAxes;
    if (mThin)
        diamondAxes.emplace(t, kDiamondMargin);
    const DiamondAxes* diamond = diamondAxes ? &*diamondAxes : nullptr;
    // The bricks touched (at most 3 per axis), their Morton key parts.
    constexpr int kBricks = (kSmallBox + 6) / 4;
    const std::int64_t b0[3] = {lo[0] >> 2, lo[1] >> 2, lo[2] >> 2};
    std::uint64_t masks[kBricks][kBricks][kBricks] = {};
    const unsigned zShift = unsigned(lo[2] & 3);
    for (int x = 0; x < n[0]; ++x) {
        const std::int64_t gx = lo[0] + x;
        for (unsigned ys = zRows[x]; ys; ys &= ys - 1) {
            const int y = std::countr_zero(ys);
            const unsigned zs = xRows[y] & yRows[x];
            if (!zs)
                continue;
            const Lanes s[3] = {_mm512_set1_pd(px[0][x] + py[0][y]), _mm512_set1_pd(px[1][x] + py[1][y]),
                                _mm512_set1_pd(px[2][x] + py[2][y])};
            unsigned z = zs & passes(_mm512_add_pd(s[0], pz[0]), _mm512_add_pd(s[1], pz[1]), _mm512_add_pd(s[2], pz[2]),
                                     vRad, vNeg);
            const std::int64_t gy = lo[1] + y;
            if (diamond) {
                for (unsigned bits = z; bits; bits &= bits - 1) {
                    const int iz = std::countr_zero(bits);
                    const glm::dvec3 c{double(gx) + 0.5, double(gy) + 0.5, double(lo[2] + iz) + 0.5};
                    if (!diamond->passes(t.relative(c)))
                        z &= ~(1u << iz);
                }
            }
            // Lane iz is voxel z = lo + iz: bit (lo & 3) + iz of the bricks' columns from b0.
            z <<= zShift;
            const unsigned shift = brickBit(std::uint32_t(gx), std::uint32_t(gy), 0);
            std::uint64_t(&col)[kBricks] = masks[(gx >> 2) - b0[0]][(gy >> 2) - b0[1]];
            for (int k = 0; k < kBricks; ++k)
                col[k] |= kColumnBits[(z >> (4 * k)) & 15u] << shift;
        }
    }
    std::uint64_t key[3][kBricks];
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < kBricks; ++i)
            key[k][i] =
                BrickMap::mortonBrick(k == 0 ? std::uint32_t(b0[0] + i) : 0, k == 1 ? std::uint32_t(b0[1] + i) : 0,
                                      k == 2 ? std::uint32_t(b0[2] + i) : 0);
    const int nb[3] = {int((hi[0] >> 2) - b0[0] + 1), int((hi[1] >> 2) - b0[1] + 1), int((hi[2] >> 2) - b0[2] + 1)};
    for (int i = 0; i < nb[0]; ++i)
        for (int j = 0; j < nb[1]; ++j)
            for (int k = 0; k < nb[2]; ++k)
                if (masks[i][j][k])
                    out.orInto(key[0][i] | key[1][j] | key[2][k], masks[i][j][k]);
}

#endif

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
