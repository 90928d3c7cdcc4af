#include "SolidFiller.h"

#include <algorithm>
#include <cmath>

namespace voxtree {

namespace {

std::int64_t get(const Index3& p, int k)
{
    return k == 0 ? p.x : k == 1 ? p.y : p.z;
}

/// Side of point p (2D) relative to the edge {a, b} seen in canonical
/// order, under the (eps, eps^2) perturbation of p: +1 left, -1 right,
/// never 0 unless the edge is a point. `flipped` says whether the
/// triangle's own direction runs against the canonical one.
int side(double au, double av, double bu, double bv, double pu, double pv)
{
    const bool flip = au > bu || (au == bu && av > bv);
    if (flip) {
        std::swap(au, bu);
        std::swap(av, bv);
    }
    const double du = bu - au, dv = bv - av;
    const double e = du * (pv - av) - dv * (pu - au);
    int s;
    if (e > 0)
        s = 1;
    else if (e < 0)
        s = -1;
    else
        s = dv != 0 ? (dv > 0 ? -1 : 1) : (du > 0 ? 1 : du < 0 ? -1 : 0);
    return flip ? -s : s;
}

} // namespace

SolidFiller::SolidFiller(int axis, const Box& region)
    : mA(axis), mU((axis + 1) % 3), mV((axis + 2) % 3), mRegion(region)
{
    mDu = get(region.max, mU) - get(region.min, mU) + 1;
    mDv = get(region.max, mV) - get(region.min, mV) + 1;
    mV0 = get(region.min, mV);
}

void SolidFiller::cross(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, std::vector<Crossing>& out) const
{
    const glm::dvec3 e1 = b - a, e2 = c - a;
    // Full normal; its a-component is the signed area of the projection.
    const glm::dvec3 n{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
    const double na = n[mA];
    if (na == 0.0)
        return; // seen edge-on: no ray (after perturbation) hits it
    const int orient = na > 0 ? 1 : -1;
    const int sign = na < 0 ? 1 : -1;
    const std::int64_t u0 = get(mRegion.min, mU), v0 = get(mRegion.min, mV);
    const double minU = std::min({a[mU], b[mU], c[mU]}), maxU = std::max({a[mU], b[mU], c[mU]});
    const double minV = std::min({a[mV], b[mV], c[mV]}), maxV = std::max({a[mV], b[mV], c[mV]});
    // Columns whose centre i + 1/2 lies in [min, max] (the perturbation
    // moves it by less than any gap between doubles matters here).
    const std::int64_t iu0 = std::max<std::int64_t>(std::int64_t(std::ceil(minU - 0.5)), u0);
    const std::int64_t iu1 = std::min<std::int64_t>(std::int64_t(std::floor(maxU - 0.5)), u0 + mDu - 1);
    const std::int64_t iv0 = std::max<std::int64_t>(std::int64_t(std::ceil(minV - 0.5)), v0);
    const std::int64_t iv1 = std::min<std::int64_t>(std::int64_t(std::floor(maxV - 0.5)), v0 + mDv - 1);
    for (std::int64_t iv = iv0; iv <= iv1; ++iv) {
        const double pv = double(iv) + 0.5;
        for (std::int64_t iu = iu0; iu <= iu1; ++iu) {
            const double pu = double(iu) + 0.5;
            if (side(a[mU], a[mV], b[mU], b[mV], pu, pv) != orient ||
                side(b[mU], b[mV], c[mU], c[mV], pu, pv) != orient ||
                side(c[mU], c[mV], a[mU], a[mV], pu, pv) != orient)
                continue;
            const double t = a[mA] - (n[mU] * (pu - a[mU]) + n[mV] * (pv - a[mV])) / na;
            out.push_back({std::uint64_t(iu - u0) + std::uint64_t(mDu) * std::uint64_t(iv - v0), t, sign});
        }
    }
}

void SolidFiller::runInto(std::int64_t u, std::int64_t v, std::int64_t a0, std::int64_t a1, std::int64_t ba0,
                          std::uint64_t* acc, std::int64_t& lo, std::int64_t& hi) const
{
    // brickBit: x in bits 0-1, y in 2-3, z in 4-5.
    const unsigned base = unsigned((u & 3) << (2 * mU)) | unsigned((v & 3) << (2 * mV));
    const unsigned stride = 1u << (2 * mA);
    const std::int64_t first = a0 >> 2, last = (a1 - 1) >> 2;
    lo = std::min(lo, first);
    hi = std::max(hi, last);
    for (std::int64_t b = first; b <= last; ++b) {
        const std::int64_t j0 = b == first ? (a0 & 3) : 0, j1 = b == last ? ((a1 - 1) & 3) : 3;
        std::uint64_t mask = 0;
        for (std::int64_t j = j0; j <= j1; ++j)
            mask |= std::uint64_t{1} << (base + unsigned(j) * stride);
        acc[b - ba0] |= mask;
    }
}

void SolidFiller::fill(const Crossing* begin, const Crossing* end, Rule rule, BrickMap& out) const
{
    const std::int64_t aLo = get(mRegion.min, mA), aHi = get(mRegion.max, mA) + 1;
    const std::int64_t u0 = get(mRegion.min, mU), v0 = get(mRegion.min, mV);
    const std::uint64_t du = std::uint64_t(mDu);
    // The runs of the 16 columns of one brick column (4 u by 4 v) are or'ed
    // into `acc` (one mask per brick along a) and then appended, so every
    // brick is written once.
    const std::int64_t ba0 = aLo >> 2;
    std::vector<std::uint64_t> acc(std::size_t(((aHi - 1) >> 2) - ba0 + 1), 0);
    const auto uOf = [&](const Crossing* c) { return u0 + std::int64_t(c->column % du); };
    for (const Crossing* row = begin; row != end;) {
        // One brick row: up to 4 lines of columns (one per v), each sorted by u.
        const std::uint64_t br = brickRow(row->column);
        const Crossing* cur[4];
        const Crossing* lineEnd[4];
        int lines = 0;
        const Crossing* c = row;
        while (c != end && brickRow(c->column) == br) {
            const std::uint64_t line = c->column / du;
            cur[lines] = c;
            while (c != end && c->column / du == line)
                ++c;
            lineEnd[lines++] = c;
        }
        row = c;
        while (true) {
            std::int64_t bu = INT64_MAX;
            for (int l = 0; l < lines; ++l)
                if (cur[l] != lineEnd[l])
                    bu = std::min(bu, uOf(cur[l]) >> 2);
            if (bu == INT64_MAX)
                break;
            std::int64_t lo = INT64_MAX, hi = INT64_MIN;
            for (int l = 0; l < lines; ++l) {
                const Crossing*& x = cur[l];
                while (x != lineEnd[l] && (uOf(x) >> 2) == bu) {
                    const std::uint64_t column = x->column;
                    const std::int64_t u = u0 + std::int64_t(column % du);
                    const std::int64_t v = v0 + std::int64_t(column / du);
                    int winding = 0;
                    // Voxel i's state is the one after every crossing with t <= i + 1/2.
                    std::int64_t from = aLo;
                    bool inside = false;
                    for (; x != lineEnd[l] && x->column == column; ++x) {
                        const double q = std::ceil(x->t - 0.5);
                        const std::int64_t first = std::int64_t(std::clamp(q, double(aLo), double(aHi)));
                        if (inside && first > from)
                            runInto(u, v, from, first, ba0, acc.data(), lo, hi);
                        winding += x->sign;
                        inside = rule == Rule::NonZero ? winding != 0 : (winding & 1) != 0;
                        from = std::max(from, first);
                    }
                    if (inside && aHi > from)
                        runInto(u, v, from, aHi, ba0, acc.data(), lo, hi); // an unclosed column: inside to the end
                }
            }
            std::uint32_t b[3];
            b[mU] = std::uint32_t(bu);
            b[mV] = std::uint32_t(br);
            for (std::int64_t ba = lo; ba <= hi; ++ba) {
                std::uint64_t& m = acc[std::size_t(ba - ba0)];
                if (m) {
                    b[mA] = std::uint32_t(ba);
                    out.orInto(BrickMap::mortonBrick(b[0], b[1], b[2]), m);
                    m = 0;
                }
            }
        }
    }
}

} // namespace voxtree
