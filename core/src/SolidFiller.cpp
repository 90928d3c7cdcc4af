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

void SolidFiller::setRun(std::int64_t u, std::int64_t v, std::int64_t a0, std::int64_t a1, BrickMap& out) const
{
    std::int64_t idx[3];
    idx[mU] = u;
    idx[mV] = v;
    for (std::int64_t i = a0; i < a1;) {
        const std::int64_t end = std::min(a1, (i | 3) + 1);
        std::uint64_t mask = 0;
        for (std::int64_t j = i; j < end; ++j) {
            idx[mA] = j;
            mask |= std::uint64_t{1} << brickBit(std::uint32_t(idx[0]), std::uint32_t(idx[1]), std::uint32_t(idx[2]));
        }
        idx[mA] = i;
        out.orInto(
            BrickMap::mortonBrick(std::uint32_t(idx[0] >> 2), std::uint32_t(idx[1] >> 2), std::uint32_t(idx[2] >> 2)),
            mask);
        i = end;
    }
}

void SolidFiller::fill(const Crossing* begin, const Crossing* end, Rule rule, BrickMap& out) const
{
    const std::int64_t aLo = get(mRegion.min, mA), aHi = get(mRegion.max, mA) + 1;
    const std::int64_t u0 = get(mRegion.min, mU), v0 = get(mRegion.min, mV);
    for (const Crossing* c = begin; c != end;) {
        const std::uint64_t column = c->column;
        const std::int64_t u = u0 + std::int64_t(column % std::uint64_t(mDu));
        const std::int64_t v = v0 + std::int64_t(column / std::uint64_t(mDu));
        int winding = 0;
        // Voxel i's state is the one after every crossing with t <= i + 1/2.
        std::int64_t from = aLo;
        bool inside = false;
        for (; c != end && c->column == column; ++c) {
            const double q = std::ceil(c->t - 0.5);
            const std::int64_t first = std::int64_t(std::clamp(q, double(aLo), double(aHi)));
            if (inside && first > from)
                setRun(u, v, from, first, out);
            winding += c->sign;
            inside = rule == Rule::NonZero ? winding != 0 : (winding & 1) != 0;
            from = std::max(from, first);
        }
        if (inside && aHi > from)
            setRun(u, v, from, aHi, out); // an unclosed column: inside to the end
    }
}

} // namespace voxtree
