#include <voxtree/PolygonTriangulator.h>

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include <cmath>

namespace voxtree {

namespace {

double cross2(const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c)
{
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

/// p inside or on the boundary of the counter-clockwise triangle abc.
bool insideOrOn(const glm::dvec2& p, const glm::dvec2& a, const glm::dvec2& b, const glm::dvec2& c)
{
    return cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 && cross2(c, a, p) >= 0.0;
}

/// Point-in-triangle tests one polygon may spend before the rest of it is
/// fanned: enough for any real outline (tests scale with corners times
/// reflex corners), a bound on what a hostile file can make it do.
std::uint64_t testBudget(std::size_t n)
{
    return 256 * std::uint64_t(n) + (std::uint64_t(1) << 20);
}

} // namespace

PolygonTriangulator::Method PolygonTriangulator::triangulate(std::span<const glm::dvec3> corners,
                                                             std::vector<Corners>& out)
{
    const std::size_t n = corners.size();
    if (n < 3)
        return Method::Fallback;
    if (n == 3) {
        out.push_back({0, 1, 2});
        return Method::Triangle;
    }
    const auto fanFrom = [&](std::uint32_t first) {
        for (std::uint32_t k = first + 1; k + 1 < n; ++k)
            out.push_back({0, k, k + 1});
    };

    // The polygon's normal (twice its vector area), relative to corner 0.
    glm::dvec3 normal(0.0);
    for (std::size_t k = 1; k + 1 < n; ++k)
        normal += glm::cross(corners[k] - corners[0], corners[k + 1] - corners[0]);
    bool convex = true;
    for (std::size_t k = 0; k < n && convex; ++k) {
        const glm::dvec3& a = corners[(k + n - 1) % n];
        const glm::dvec3& b = corners[k];
        const glm::dvec3& c = corners[(k + 1) % n];
        convex = glm::dot(glm::cross(b - a, c - b), normal) >= 0.0;
    }
    const bool flat = normal.x == 0.0 && normal.y == 0.0 && normal.z == 0.0;
    if (convex && !flat) {
        fanFrom(0);
        return Method::Fan;
    }
    if (flat || n > kMaxEarClipCorners) {
        fanFrom(0);
        return Method::Fallback;
    }

    // Project onto the plane of the normal's largest component, turned so
    // that the polygon runs counter-clockwise there.
    const glm::dvec3 an = glm::abs(normal);
    const int drop = an.x >= an.y && an.x >= an.z ? 0 : an.y >= an.z ? 1 : 2;
    int u = (drop + 1) % 3, v = (drop + 2) % 3;
    if (normal[drop] < 0.0)
        std::swap(u, v);
    std::vector<glm::dvec2> p(n);
    for (std::size_t k = 0; k < n; ++k)
        p[k] = {corners[k][u], corners[k][v]};

    std::vector<std::uint32_t> prev(n), next(n);
    std::vector<char> reflex(n);
    for (std::uint32_t k = 0; k < n; ++k) {
        prev[k] = std::uint32_t((k + n - 1) % n);
        next[k] = std::uint32_t((k + 1) % n);
    }
    const auto updateReflex = [&](std::uint32_t k) { reflex[k] = cross2(p[prev[k]], p[k], p[next[k]]) <= 0.0; };
    for (std::uint32_t k = 0; k < n; ++k)
        updateReflex(k);

    std::uint64_t budget = testBudget(n);
    bool complete = true;
    // An ear: a convex corner whose triangle holds no other remaining corner
    // (only reflex corners can lie in it; corners at the same position as
    // the ear's own, as where an outline touches itself, do not count).
    const auto isEar = [&](std::uint32_t k) {
        const std::uint32_t a = prev[k], c = next[k];
        if (reflex[k])
            return false;
        for (std::uint32_t q = next[c]; q != a; q = next[q]) {
            if (!reflex[q])
                continue;
            if (budget == 0)
                return false;
            --budget;
            if (p[q] == p[a] || p[q] == p[k] || p[q] == p[c])
                continue;
            if (insideOrOn(p[q], p[a], p[k], p[c]))
                return false;
        }
        return true;
    };
    const auto clip = [&](std::uint32_t k) {
        const std::uint32_t a = prev[k], c = next[k];
        out.push_back({a, k, c});
        next[a] = c;
        prev[c] = a;
        updateReflex(a);
        updateReflex(c);
        return c;
    };

    std::uint32_t k = 0;
    std::size_t remaining = n, sinceEar = 0;
    while (remaining > 3) {
        if (budget == 0) {
            // Out of budget: fan what is left from the current corner.
            complete = false;
            const std::uint32_t apex = k;
            for (std::uint32_t q = next[apex]; next[q] != apex; q = next[q])
                out.push_back({apex, q, next[q]});
            return Method::Fallback;
        }
        if (sinceEar >= remaining) {
            // A whole lap without an ear: not a simple polygon. Clip a convex
            // corner if there is one (else this one) and go on.
            complete = false;
            std::uint32_t q = k;
            for (std::size_t i = 0; i < remaining && reflex[q]; ++i)
                q = next[q];
            k = clip(reflex[q] ? k : q);
            --remaining;
            sinceEar = 0;
            continue;
        }
        if (isEar(k)) {
            k = clip(k);
            --remaining;
            sinceEar = 0;
        } else {
            k = next[k];
            ++sinceEar;
        }
    }
    out.push_back({prev[k], k, next[k]});
    return complete ? Method::EarClip : Method::Fallback;
}

} // namespace voxtree
