#include "AoKernel.h"

#include <voxtree/Error.h>
#include <voxtree/LocalRay.h>
#include <voxtree/Raycaster.h>

#include <glm/geometric.hpp>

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

} // namespace

/// A face's local frame: normal axis and sign, the two tangent axes, the
/// centre of the face (on its plane) and the plane's coordinate.
struct AoKernel::FaceFrame {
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

namespace {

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

/// The far field's widest nodes: 8 voxels. Wider nodes average a thin
/// occluder (a ceiling 8 voxels thick, 12 above a floor) with the empty
/// space around it, and the value swung with the cone count (0.04 to 0.71
/// for a cosine integral of 0.14, with up to 32-voxel nodes at D = 32);
/// capped at 8, it stays between 0.02 and 0.06 for 1 to 24 cones, at the
/// same error on the bunny (0.024 with 3 cones).
constexpr int kMaxFarLevel = 3;
/// Opacity at which a cone counts as fully blocked.
constexpr double kOpaque = 0.999;

} // namespace

AoKernel::AoKernel(const Octree& tree, const OctreeSnapshot& snapshot, const AoSettings& settings)
    : mTree(tree), mSnapshot(snapshot), mSettings(settings), mUp(settings.up), mCones(coneSet(settings.cones)),
      mMaxConeLevel(std::min(maxConeLevel(settings), snapshot.levels()))
{
    if (settings.mode != AoMode::Cones)
        return;
    // Each near-field direction belongs to the cone whose axis is nearest.
    const std::vector<glm::dvec3> bins = binDirections();
    mNear.emplace(bins, settings.distance);
    mConeBins.assign(mCones.size(), AoNearField::Mask{});
    for (std::size_t i = 0; i < bins.size(); ++i) {
        std::size_t best = 0;
        for (std::size_t c = 1; c < mCones.size(); ++c)
            if (glm::dot(bins[i], mCones[c].axis) > glm::dot(bins[i], mCones[best].axis))
                best = c;
        mConeBins[best].w[i / 64] |= std::uint64_t{1} << (i % 64);
    }
    for (const AoNearField::Mask& m : mConeBins)
        mConeSize.push_back(m.countOpen(AoNearField::Mask{}));
}

std::vector<glm::dvec3> AoKernel::binDirections()
{
    std::vector<glm::dvec3> out;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < AoNearField::kBins; ++i) {
        const double r2 = (double(i) + 0.5) / double(AoNearField::kBins);
        const double r = std::sqrt(r2), phi = golden * double(i);
        out.push_back({r * std::cos(phi), r * std::sin(phi), std::sqrt(1.0 - r2)});
    }
    return out;
}

int AoKernel::maxConeLevel(const AoSettings& settings)
{
    // A cone never reads a node wider than D (beyond that the node's average
    // says little about what is within D), nor than kMaxFarLevel.
    int level = 0;
    while (level < kMaxFarLevel && double(nodeSize(level + 1)) <= settings.distance)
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
        return sky(v, face);
    case AoMode::Rays:
        return rays(v, face);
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

float AoKernel::sky(Index3 v, int face) const
{
    const glm::ivec3 n = AmbientOcclusion::faceNormal(face);
    const glm::dvec3 origin{double(v.x + n.x) + 0.5, double(v.y + n.y) + 0.5, double(v.z + n.z) + 0.5};
    return Raycaster::castLocalBesideSolid(mSnapshot, LocalRay(origin, mUp), mSettings.distance) ? 0.0f : 1.0f;
}

float AoKernel::rays(Index3 v, int face) const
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
        if (!Raycaster::castLocalBesideSolid(mSnapshot, LocalRay(f.centre, d), mSettings.distance))
            ++open;
    }
    return float(double(open) / double(k));
}

double AoKernel::farField(const FaceFrame& f, const glm::dvec3& axis, double tanHalf, Scratch& scratch) const
{
    const glm::dvec3 d = f.toGrid(axis);
    const double maxT = mSettings.distance;
    const std::int64_t size = mSnapshot.size();
    // Start where the axis leaves the near box: kRadius + 1/2 voxels to each
    // side of the face's centre, kRadius in front.
    constexpr double side = AoNearField::kRadius + 0.5, front = AoNearField::kRadius;
    double start = front / axis.z;
    if (axis.x != 0.0)
        start = std::min(start, side / std::abs(axis.x));
    if (axis.y != 0.0)
        start = std::min(start, side / std::abs(axis.y));
    double transmit = 1.0;
    for (double t = start; t < maxT;) {
        // A segment as long as the cone is wide where it starts, but no
        // longer than the node read (no gaps between samples), cut at D;
        // sampled at its middle.
        const double width = std::max(1.0, 2.0 * t * tanHalf);
        const int level = std::min(levelForWidth(width), mMaxConeLevel);
        const std::int64_t s = nodeSize(level);
        const double length = std::min({width, double(s), maxT - t}), step = length;
        const glm::dvec3 p = f.centre + (t + 0.5 * length) * d;
        std::int64_t k[3];
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
            k[a] = std::int64_t(floorFast(p[a] / double(s)));
            inside = inside && k[a] >= 0 && k[a] * s < size;
        }
        // The node nearest p wholly in front of the face's plane: nothing
        // behind it can occlude the face (so a flat floor is exactly 1).
        if (f.sign > 0)
            k[f.axis] = std::max(k[f.axis], (f.plane + s - 1) / s);
        else
            k[f.axis] = std::min(k[f.axis], f.plane / s - 1);
        if (!inside || k[f.axis] < 0 || k[f.axis] * s >= size)
            break; // left the grid, which it cannot re-enter
        const double rho = nodeDensity(k, level, scratch);
        if (rho > 0.0) {
            // Opacity of the segment: (1 - rho)^(length / sqrt(s)). The
            // exponent length / s would spread the node's solid voxels
            // evenly through it (a thin wall across the cone, of density
            // its thickness / s, would barely dim it), length alone would make each voxel
            // along the path solid independently with probability rho (a
            // surface's own node, beside it, would darken it twice).
            // Measured between the two (with nodes up to 32 voxels, before
            // kMaxFarLevel): on the bunny at 256 the mean absolute error
            // against the rays reference is 0.021 (s), 0.024 (sqrt s) and
            // 0.042 (1) with 6 cones, and a floor under a ceiling 12 voxels
            // up (cosine integral 0.141) is 0.66 (s), 0.31 (sqrt s) and
            // 0.18 (1).
            const double ratio = length / std::sqrt(double(s));
            transmit *= rho >= 1.0 ? 0.0 : powUnit(1.0 - rho, ratio);
            if (transmit <= 1.0 - kOpaque)
                return 0.0;
        }
        t += step;
    }
    return transmit;
}

float AoKernel::cones(Index3 v, int face, Scratch& scratch) const
{
    AoNearField::load(mTree, scratch.treeCursor, v, scratch.window);
    const AoNearField::Mask blocked = mNear->blocked(scratch.window, v, face);
    if (blocked.full())
        return 0.0f;
    const FaceFrame f(v, face);
    double sum = 0.0;
    for (std::size_t c = 0; c < mCones.size(); ++c) {
        const int open = mConeBins[c].countOpen(blocked);
        if (open == 0)
            continue;
        if (open == mConeSize[c]) {
            sum += double(open) * farField(f, mCones[c].axis, mCones[c].tanHalfAngle, scratch);
            continue;
        }
        // Partly blocked: no far field. Its samples would see again the
        // surface the near field found (the mip chain cannot tell on which
        // side of a node's solid voxels the open directions pass) and darken
        // it twice; measured, counting it that way (along the open
        // directions' mean, in a cone of their measure) doubled the bunny's
        // error against the rays reference.
        sum += double(open);
    }
    return float(std::clamp(sum / double(AoNearField::kBins), 0.0, 1.0));
}

} // namespace voxtree
