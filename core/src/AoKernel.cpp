#include "AoKernel.h"

#include <voxtree/Error.h>
#include <voxtree/LocalRay.h>
#include <voxtree/Raycaster.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

namespace voxtree {

namespace {

/// splitmix64: a small, fast generator with a 64-bit state; good enough for
/// sampling directions and fixed by its definition on every platform.
struct SplitMix64 {
    std::uint64_t state;
    std::uint64_t next()
    {
        std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    /// Uniform in [0, 1), 53 bits.
    double uniform() { return double(next() >> 11) * 0x1.0p-53; }
};

/// A face's local frame: normal axis and sign, the two tangent axes, the
/// centre of the face (on its plane) and the plane's coordinate.
struct FaceFrame {
    int axis, sign, u, w;
    glm::dvec3 centre;
    std::int64_t plane;

    FaceFrame(Index3 v, int face)
        : axis(face / 2), sign(face % 2 == 0 ? 1 : -1), u((face / 2 + 1) % 3), w((face / 2 + 2) % 3)
    {
        const std::int64_t c[3] = {v.x, v.y, v.z};
        plane = c[axis] + (sign > 0 ? 1 : 0);
        for (int a = 0; a < 3; ++a)
            centre[a] = double(c[a]) + 0.5;
        centre[axis] = double(plane);
    }
    /// A direction given in the face's frame (z along the outward normal).
    glm::dvec3 toGrid(const glm::dvec3& local) const
    {
        glm::dvec3 d;
        d[u] = local.x;
        d[w] = local.y;
        d[axis] = double(sign) * local.z;
        return d;
    }
};

/// floor() without the library call (|x| < 2^62).
inline double floorFast(double x)
{
    const double t = double(std::int64_t(x));
    return t > x ? t - 1.0 : t;
}

/// x^r for x in (0, 1], r > 0, to about 1e-6 relative, without the library
/// (std::pow was a sixth of the cone mode's time): x = m 2^e with m in
/// [1, 2), log2 m by its atanh series, 2^y by splitting off the integer part.
inline double powUnit(double x, double r)
{
    const auto bits = std::bit_cast<std::uint64_t>(x);
    const int e = int((bits >> 52) & 0x7FF) - 1023;
    const double m = std::bit_cast<double>((bits & 0xFFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
    const double t = (m - 1.0) / (m + 1.0), t2 = t * t; // t in [0, 1/3)
    const double log2m = 2.0 * std::numbers::log2e * t *
                         (1.0 + t2 * (1.0 / 3 + t2 * (1.0 / 5 + t2 * (1.0 / 7 + t2 * (1.0 / 9 + t2 / 11)))));
    const double y = r * (double(e) + log2m); // <= 0
    if (y < -1000.0)
        return 0.0;
    const double i = floorFast(y), f = (y - i) * std::numbers::ln2; // 2^(y - i) = e^f, f in [0, ln 2)
    const double ef =
        1.0 + f * (1.0 + f * (0.5 + f * (1.0 / 6 + f * (1.0 / 24 + f * (1.0 / 120 + f * (1.0 / 720 + f / 5040))))));
    return ef * std::bit_cast<double>(std::uint64_t(std::int64_t(i) + 1023) << 52);
}

/// Nearest level for a sample of width w >= 1: round(log2(w)).
int levelForWidth(double w)
{
    const double scaled = w * std::numbers::sqrt2;
    return int((std::bit_cast<std::uint64_t>(scaled) >> 52) & 0x7FF) - 1023;
}

/// First sample of a cone, in voxels from the face centre: inside the empty
/// neighbour for the cones near the normal, in the side neighbours for the
/// grazing ones (where inside corners occlude).
constexpr double kConeStart = 0.5;
/// Opacity at which a cone counts as fully blocked.
constexpr double kOpaque = 0.999;

} // namespace

AoKernel::AoKernel(const OctreeSnapshot& snapshot, const AoSettings& settings)
    : mSnapshot(snapshot), mSettings(settings), mUp(settings.up), mCones(coneSet(settings.cones)),
      mMaxConeLevel(std::min(maxConeLevel(settings), snapshot.levels()))
{
}

int AoKernel::maxConeLevel(const AoSettings& settings)
{
    // A cone never reads a node wider than D: beyond that the node's
    // average says little about what is within D.
    if (!std::isfinite(settings.distance))
        return kMaxLevels;
    int level = 0;
    while (level < kMaxLevels && double(nodeSize(level + 1)) <= settings.distance)
        ++level;
    return level;
}

std::vector<AoKernel::Cone> AoKernel::coneSet(int count)
{
    if (count == 1)
        return {{{0.0, 0.0, 1.0}, std::tan(std::numbers::pi / 3)}}; // one 60-degree cone along the normal
    std::vector<Cone> cones;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        // Equal areas of Malley's disk are equal cosine-weighted measures.
        const double r2 = (double(i) + 0.5) / double(count);
        const double r = std::sqrt(r2), phi = golden * double(i);
        const glm::dvec3 axis{r * std::cos(phi), r * std::sin(phi), std::sqrt(1.0 - r2)};
        // The solid angle of the cell: its disk area over cos(theta).
        const double omega = std::min(std::numbers::pi / double(count) / axis.z, std::numbers::pi);
        const double cosHalf = 1.0 - omega / (2.0 * std::numbers::pi);
        cones.push_back({axis, std::tan(std::acos(cosHalf))});
    }
    return cones;
}

float AoKernel::evaluate(Index3 v, int face, Scratch& scratch) const
{
    switch (mSettings.mode) {
    case AoMode::Sky:
        return sky(v, face, scratch.cursor);
    case AoMode::Rays:
        return rays(v, face, scratch.cursor);
    case AoMode::Cones:
        return cones(v, face, scratch);
    }
    return 1.0f;
}

float AoKernel::nodeDensity(const std::int64_t k[3], int level, Scratch& scratch) const
{
    const std::uint64_t key = (std::uint64_t(k[0]) | (std::uint64_t(k[1]) << 21) | (std::uint64_t(k[2]) << 42)) ^
                              (std::uint64_t(level) << 59);
    const std::uint64_t h = (key * 0x9E3779B97F4A7C15ull) >> 52; // 12 bits
    Scratch::Entry& e = scratch.cache[std::size_t(h)];
    if (e.key != key) {
        const std::int64_t s = nodeSize(level);
        e.key = key;
        e.value = mSnapshot.density(scratch.cursor, std::uint32_t(k[0] * s), std::uint32_t(k[1] * s),
                                    std::uint32_t(k[2] * s), level);
    }
    return e.value;
}

float AoKernel::sky(Index3 v, int face, OctreeSnapshot::Cursor& cursor) const
{
    const glm::ivec3 n = AmbientOcclusion::faceNormal(face);
    const glm::dvec3 origin{double(v.x + n.x) + 0.5, double(v.y + n.y) + 0.5, double(v.z + n.z) + 0.5};
    return Raycaster::castLocal(mSnapshot, LocalRay(origin, mUp), mSettings.distance, cursor) ? 0.0f : 1.0f;
}

float AoKernel::rays(Index3 v, int face, OctreeSnapshot::Cursor& cursor) const
{
    const FaceFrame f(v, face);
    // The face's own stream: the seed and the face, mixed.
    SplitMix64 rng{mSettings.seed ^
                   (mortonKey(std::uint32_t(v.x), std::uint32_t(v.y), std::uint32_t(v.z)) * 6 + std::uint64_t(face)) *
                       0xD1B54A32D192ED03ull};
    rng.next();
    const int k = mSettings.rays;
    int open = 0;
    for (int i = 0; i < k; ++i) {
        // Cosine-weighted (Malley), stratified in r^2 = sin^2(theta); z stays
        // positive so the ray always leaves the face's plane.
        const double r2 = std::min((double(i) + rng.uniform()) / double(k), 1.0 - 0x1.0p-30);
        const double r = std::sqrt(r2), phi = 2.0 * std::numbers::pi * rng.uniform();
        const glm::dvec3 d = f.toGrid({r * std::cos(phi), r * std::sin(phi), std::sqrt(1.0 - r2)});
        if (!Raycaster::castLocal(mSnapshot, LocalRay(f.centre, d), mSettings.distance, cursor))
            ++open;
    }
    return float(double(open) / double(k));
}

double AoKernel::sampleDensity(const glm::dvec3& p, int level, int axis, std::int64_t plane, int sign,
                               Scratch& scratch) const
{
    // Trilinear interpolation between the centres of the level's nodes:
    // the mean density of a box of the node's size centred on p, if each
    // node's solid voxels were spread evenly through it.
    const std::int64_t s = nodeSize(level);
    const std::int64_t nodes = std::max<std::int64_t>(mSnapshot.size() >> level, 1); // per axis
    std::int64_t k[3][2];
    double w[3][2];
    for (int a = 0; a < 3; ++a) {
        const double g = p[a] / double(s) - 0.5;
        const double f = floorFast(g);
        k[a][0] = std::int64_t(f);
        k[a][1] = k[a][0] + 1;
        w[a][1] = g - f;
        w[a][0] = 1.0 - w[a][1];
        for (int i = 0; i < 2; ++i) {
            // Outside the grid nodes are empty; so are, for this face, the
            // nodes wholly behind its plane: they cannot occlude it.
            const std::int64_t lo = k[a][i] * s;
            if (k[a][i] < 0 || k[a][i] >= nodes || (a == axis && (sign > 0 ? lo + s <= plane : lo >= plane)))
                w[a][i] = 0.0;
        }
    }
    double sum = 0.0;
    std::int64_t c[3];
    for (int iz = 0; iz < 2; ++iz) {
        if (w[2][iz] == 0.0)
            continue;
        c[2] = k[2][iz];
        for (int iy = 0; iy < 2; ++iy) {
            if (w[1][iy] == 0.0)
                continue;
            c[1] = k[1][iy];
            const double wyz = w[1][iy] * w[2][iz];
            for (int ix = 0; ix < 2; ++ix) {
                if (w[0][ix] == 0.0)
                    continue;
                c[0] = k[0][ix];
                sum += w[0][ix] * wyz * double(nodeDensity(c, level, scratch));
            }
        }
    }
    return sum;
}

float AoKernel::cones(Index3 v, int face, Scratch& scratch) const
{
    const FaceFrame f(v, face);
    const double size = double(mSnapshot.size());
    const double maxT = mSettings.distance;
    double sum = 0.0;
    for (const Cone& cone : mCones) {
        const glm::dvec3 d = f.toGrid(cone.axis);
        double transmit = 1.0;
        for (double t = kConeStart; t <= maxT;) {
            const double width = std::max(1.0, 2.0 * t * cone.tanHalfAngle);
            const glm::dvec3 p = f.centre + t * d;
            if (!(p.x >= 0.0 && p.y >= 0.0 && p.z >= 0.0 && p.x < size && p.y < size && p.z < size))
                break; // left the grid, which it cannot re-enter
            int level = std::min(levelForWidth(width), mMaxConeLevel);
            // No node read may straddle the face's plane: shrink until the
            // node layer holding the plane (if the plane is inside one) is
            // not among the two the interpolation reads along the normal.
            while (level > 0) {
                const std::int64_t s = nodeSize(level);
                if (f.plane % s == 0)
                    break;
                const std::int64_t straddling = f.plane / s;
                const auto k0 = std::int64_t(floorFast(p[f.axis] / double(s) - 0.5));
                if (straddling != k0 && straddling != k0 + 1)
                    break;
                --level;
            }
            // Inside an empty node bigger than the sample's nodes, with the
            // 2x2x2 nodes read inside it, the sample is 0: skip the reads.
            const std::uint32_t q[3] = {std::uint32_t(p.x), std::uint32_t(p.y), std::uint32_t(p.z)};
            const OctreeSnapshot::Probe here = mSnapshot.probe(scratch.cursor, q[0], q[1], q[2]);
            if (!here.solid && here.level > level) {
                const std::int64_t s = nodeSize(level), big = ~(nodeSize(here.level) - 1);
                bool inside = true;
                for (int a = 0; a < 3 && inside; ++a) {
                    const auto k0 = std::int64_t(floorFast(p[a] / double(s) - 0.5));
                    inside = ((k0 * s) & big) == (std::int64_t(q[a]) & big) &&
                             (((k0 + 2) * s - 1) & big) == (std::int64_t(q[a]) & big);
                }
                if (inside) {
                    t += width;
                    continue;
                }
            }
            const double rho = sampleDensity(p, level, f.axis, f.plane, f.sign, scratch);
            if (rho > 0.0) {
                // Opacity of a path of length `width` through a box of the
                // node's size with that solid fraction.
                const double ratio = width / double(nodeSize(level));
                transmit *= rho >= 1.0 ? 0.0 : powUnit(1.0 - rho, ratio);
                if (transmit <= 1.0 - kOpaque)
                    break;
            }
            t += width;
        }
        sum += transmit > 1.0 - kOpaque ? transmit : 0.0;
    }
    return float(std::clamp(sum / double(mCones.size()), 0.0, 1.0));
}

} // namespace voxtree
