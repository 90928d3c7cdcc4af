#pragma once
// Separating-axis tests between one triangle and voxels, in voxel units:
// the voxel with index (i, j, k) is the closed box [i, i+1] x [j, j+1] x
// [k, k+1] and its centre is (i, j, k) + 1/2. The triangle is given in the
// same units, relative to the grid (so the numbers stay small and exact).
//
// Every test works on the triangle's vertices minus the voxel centre, and
// always evaluates the same expressions in the same order, so a caller that
// prunes voxels (columns, ranges) gets bit-identical answers to one that
// tests every voxel of the bounding box.
//
// A degenerate triangle (segment or point) is handled: its zero axes cannot
// separate anything and the remaining ones still decide correctly.

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>

namespace voxtree {

class TriangleVoxelTest {
public:
    /// Vertices relative to a voxel centre.
    struct Relative {
        glm::dvec3 p[3];
    };

    TriangleVoxelTest(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c)
        : mV{a, b, c}, mE{b - a, c - b, a - c}, mN(glm::cross(mE[0], mE[1]))
    {
        mPlaneRadius = 0.5 * (std::abs(mN.x) + std::abs(mN.y) + std::abs(mN.z));
    }

    const glm::dvec3& vertex(int i) const { return mV[i]; }
    const glm::dvec3& edge(int i) const { return mE[i]; }
    /// (b - a) x (c - b); zero for a degenerate triangle.
    const glm::dvec3& normal() const { return mN; }
    /// Half the L1 norm of normal(): the plane axis' reach of the voxel box.
    double planeRadius() const { return mPlaneRadius; }

    Relative relative(const glm::dvec3& centre) const { return {{mV[0] - centre, mV[1] - centre, mV[2] - centre}}; }

    /// The three box-normal axes: the triangle's bounds against [-1/2, 1/2]^3.
    static bool passesBoxAxes(const Relative& r)
    {
        for (int k = 0; k < 3; ++k) {
            const double lo = std::min({r.p[0][k], r.p[1][k], r.p[2][k]});
            const double hi = std::max({r.p[0][k], r.p[1][k], r.p[2][k]});
            if (lo > 0.5 || hi < -0.5)
                return false;
        }
        return true;
    }

    /// The three axes edge_i x unit(axis), axis 0, 1 or 2. They depend only
    /// on the two other coordinates of the voxel centre.
    bool passesEdgeAxes(int axis, const Relative& r) const
    {
        return axis == 0 ? passesEdgeAxes<0>(r) : axis == 1 ? passesEdgeAxes<1>(r) : passesEdgeAxes<2>(r);
    }
    template <int Axis> bool passesEdgeAxes(const Relative& r) const
    {
        constexpr int u = (Axis + 1) % 3, v = (Axis + 2) % 3;
        for (int i = 0; i < 3; ++i) {
            const glm::dvec3& e = mE[i];
            // a = e x unit(axis): a[u] = e[v], a[v] = -e[u] (up to sign).
            const double d0 = e[v] * r.p[0][u] - e[u] * r.p[0][v];
            const double d1 = e[v] * r.p[1][u] - e[u] * r.p[1][v];
            const double d2 = e[v] * r.p[2][u] - e[u] * r.p[2][v];
            const double rad = 0.5 * (std::abs(e[v]) + std::abs(e[u]));
            if (std::min(std::min(d0, d1), d2) > rad || std::max(std::max(d0, d1), d2) < -rad)
                return false;
        }
        return true;
    }

    /// The triangle's normal axis. All three vertices are projected, not
    /// one: for a sliver the computed normal is rounding noise, and a full
    /// projection keeps the test a valid (if weaker) separating axis, so it
    /// never rejects a voxel the triangle touches.
    bool passesPlane(const Relative& r) const
    {
        const double d0 = mN.x * r.p[0].x + mN.y * r.p[0].y + mN.z * r.p[0].z;
        const double d1 = mN.x * r.p[1].x + mN.y * r.p[1].y + mN.z * r.p[1].z;
        const double d2 = mN.x * r.p[2].x + mN.y * r.p[2].y + mN.z * r.p[2].z;
        return !(std::min(std::min(d0, d1), d2) > mPlaneRadius || std::max(std::max(d0, d1), d2) < -mPlaneRadius);
    }

    /// Closed triangle against the closed voxel box with this centre: all 13 axes.
    bool overlapsBox(const glm::dvec3& centre) const
    {
        const Relative r = relative(centre);
        return passesBoxAxes(r) && passesEdgeAxes(0, r) && passesEdgeAxes(1, r) && passesEdgeAxes(2, r) &&
               passesPlane(r);
    }

    /// Closed triangle against the voxel's inscribed octahedron {x : |x - c|_1 <= 1/2},
    /// with `margin` (voxel units) of slack on every axis: all 23 axes.
    bool overlapsDiamond(const Relative& r, double margin = 1e-9) const
    {
        const auto axisPasses = [&](const glm::dvec3& a) {
            const double d0 = glm::dot(a, r.p[0]), d1 = glm::dot(a, r.p[1]), d2 = glm::dot(a, r.p[2]);
            const double inf = std::max({std::abs(a.x), std::abs(a.y), std::abs(a.z)});
            const double rad = 0.5 * inf + margin * (std::abs(a.x) + std::abs(a.y) + std::abs(a.z));
            return !(std::min({d0, d1, d2}) > rad || std::max({d0, d1, d2}) < -rad);
        };
        if (!axisPasses(mN))
            return false;
        for (const auto& f : kDiamondFaces)
            if (!axisPasses({f[0], f[1], f[2]}))
                return false;
        for (const glm::dvec3& e : mE)
            for (const auto& d : kDiamondEdges)
                if (!axisPasses(glm::cross(e, glm::dvec3(d[0], d[1], d[2]))))
                    return false;
        return true;
    }

    /// overlapsDiamond's axes besides the normal: the octahedron's face
    /// normals, and its edge directions (crossed with each triangle edge).
    static constexpr double kDiamondFaces[4][3] = {{1, 1, 1}, {1, 1, -1}, {1, -1, 1}, {-1, 1, 1}};
    static constexpr double kDiamondEdges[6][3] = {{1, 1, 0}, {1, -1, 0}, {1, 0, 1}, {1, 0, -1}, {0, 1, 1}, {0, 1, -1}};

private:
    glm::dvec3 mV[3];
    glm::dvec3 mE[3];
    glm::dvec3 mN;
    double mPlaneRadius = 0.0;
};

} // namespace voxtree
