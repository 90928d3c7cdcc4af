#include <voxtree/Error.h>
#include <voxtree/LocalRay.h>

#include <cfloat>
#include <cmath>
#include <sstream>

namespace voxtree {

namespace {

std::string describe(glm::dvec3 v)
{
    std::ostringstream s;
    s.precision(17);
    s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return s.str();
}

/// Coord.h's boundary tolerance: within 4 ulps of an integer counts as on it.
double snapToBoundary(double q)
{
    const double n = std::nearbyint(q);
    return std::abs(q - n) <= 4.0 * DBL_EPSILON * std::max(1.0, std::abs(q)) ? n : q;
}

} // namespace

LocalRay::LocalRay(glm::dvec3 origin, glm::dvec3 direction)
{
    if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z))
        throw Error(Error::Kind::InvalidArgument, "ray origin " + describe(origin) + " is not a finite position");
    if (!std::isfinite(direction.x) || !std::isfinite(direction.y) || !std::isfinite(direction.z))
        throw Error(Error::Kind::InvalidArgument, "ray direction " + describe(direction) + " is not finite");
    const double largest = std::max({std::abs(direction.x), std::abs(direction.y), std::abs(direction.z)});
    if (largest == 0.0)
        throw Error(Error::Kind::InvalidArgument, "ray direction is zero; give a direction with a nonzero length");
    for (int a = 0; a < 3; ++a)
        if (std::abs(origin[a]) > kMaxOrigin)
            throw Error(Error::Kind::OutOfRange, "ray origin " + describe(origin) +
                                                     " (in voxels of the grid) is too far from the grid; at most " +
                                                     describe(glm::dvec3(kMaxOrigin)) + " is supported");
    // Scale before normalising so that huge or tiny components neither
    // overflow nor underflow the length.
    glm::dvec3 d = direction / largest;
    d /= std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    mOrigin = origin;
    for (int a = 0; a < 3; ++a) {
        const auto i = std::size_t(a);
        if (std::abs(d[a]) < DBL_MIN) { // its reciprocal could overflow
            d[a] = 0.0;
            mInverse[i] = 0.0;
            mStep[i] = 0;
        } else {
            mInverse[i] = 1.0 / d[a];
            mStep[i] = d[a] > 0 ? 1 : -1;
        }
    }
    mDirection = d;
}

LocalRay LocalRay::fromWorld(const GridFrame& frame, glm::dvec3 origin, glm::dvec3 direction)
{
    if (!std::isfinite(origin.x) || !std::isfinite(origin.y) || !std::isfinite(origin.z))
        throw Error(Error::Kind::InvalidArgument, "ray origin " + describe(origin) + " m is not a finite position");
    const Index3 o = frame.origin();
    const double s = frame.voxelSize();
    const glm::dvec3 local{snapToBoundary(origin.x / s) - double(o.x), snapToBoundary(origin.y / s) - double(o.y),
                           snapToBoundary(origin.z / s) - double(o.z)};
    return LocalRay(local, direction);
}

std::int64_t LocalRay::voxelAfter(int axis, double t, std::int64_t lo, std::int64_t hi) const
{
    const auto i = std::size_t(axis);
    const double o = mOrigin[axis];
    const auto clamp = [&](double v) {
        return !(v > double(lo)) ? lo : v >= double(hi) ? hi : std::int64_t(v); // NaN -> lo
    };
    if (mStep[i] == 0)
        return clamp(std::floor(o));
    std::int64_t g = clamp(std::floor(o + t * mDirection[axis]));
    if (mStep[i] > 0) {
        // The largest v with crossing(v) <= t.
        while (g < hi && crossing(axis, g + 1) <= t)
            ++g;
        while (g > lo && crossing(axis, g) > t)
            --g;
    } else {
        // The smallest v with crossing(v + 1) <= t.
        while (g < hi && crossing(axis, g + 1) > t)
            ++g;
        while (g > lo && crossing(axis, g) <= t)
            --g;
    }
    return g;
}

} // namespace voxtree
