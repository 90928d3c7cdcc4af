#pragma once
// A plain triangle mesh: world positions (double, metres) and triangles as
// three vertex indices. This is what the importer produces and what the
// voxelizer consumes; it knows nothing of file formats or OpenMesh.
//
// Invariants (enforced by every function that adds data):
// - every index of every triangle is < vertices().size();
// - every vertex is finite (no NaN or infinity).
// Degenerate triangles (repeated indices, zero area) are allowed here; the
// importer counts and drops them, the voxelizer copes with them.

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <vector>

namespace voxtree {

class TriangleMesh {
public:
    using Triangle = std::array<std::uint32_t, 3>;

    /// Most vertices (and triangles) one mesh may hold: indices are 32-bit.
    static constexpr std::size_t kMaxElements = std::size_t{0xFFFFFFFFu};

    /// An axis-aligned box in world space; empty() when min > max on an axis.
    struct Bounds {
        glm::dvec3 min{1.0, 1.0, 1.0};
        glm::dvec3 max{-1.0, -1.0, -1.0};
        bool empty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
        glm::dvec3 size() const { return empty() ? glm::dvec3(0.0) : max - min; }
        void include(const glm::dvec3& p);
    };

    /// Edge topology after welding vertices with exactly equal positions.
    struct Topology {
        std::uint64_t edges = 0;            ///< distinct undirected edges
        std::uint64_t boundaryEdges = 0;    ///< used by exactly one triangle
        std::uint64_t nonManifoldEdges = 0; ///< used by three or more triangles
        /// Manifold edges whose two triangles traverse it in the same
        /// direction (the mesh is not consistently oriented there).
        std::uint64_t inconsistentEdges = 0;
        bool watertight() const { return boundaryEdges == 0 && nonManifoldEdges == 0; }
        bool consistentlyOriented() const { return watertight() && inconsistentEdges == 0; }
    };

    TriangleMesh() = default;
    /// @throw Error(InvalidArgument) naming the first bad index or
    /// non-finite vertex, or when there are more than kMaxElements.
    TriangleMesh(std::vector<glm::dvec3> vertices, std::vector<Triangle> triangles);

    const std::vector<glm::dvec3>& vertices() const { return mVertices; }
    const std::vector<Triangle>& triangles() const { return mTriangles; }
    bool empty() const { return mTriangles.empty(); }

    /// @throw Error(InvalidArgument) for a non-finite position.
    std::uint32_t addVertex(const glm::dvec3& p);
    /// @throw Error(InvalidArgument) for an index out of range.
    void addTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);

    /// Bounds of the vertices used by triangles (unused vertices ignored).
    Bounds bounds() const;

    /// Applies an affine transform to every vertex; a transform that
    /// mirrors (negative determinant) also reverses every triangle so the
    /// orientation (outward normals) is kept.
    /// @throw Error(InvalidArgument) for a non-affine or non-finite matrix,
    /// or one that maps a vertex to a non-finite position; the mesh is
    /// unchanged then.
    void transform(const glm::dmat4& m);

    /// Appends `other` with `m` applied (see transform()).
    void append(const TriangleMesh& other, const glm::dmat4& m = glm::dmat4(1.0));

    /// True when the triangle has a repeated index or exactly zero area.
    bool isDegenerate(std::size_t triangle) const;
    /// Removes degenerate triangles; returns how many were removed.
    std::size_t removeDegenerate();

    /// Signed volume enclosed (divergence theorem); positive for a closed
    /// mesh with outward normals, meaningless for an open one.
    double signedVolume() const;
    /// Total triangle area, square metres.
    double area() const;

    /// Computed once (sorting every edge: about a second for a million
    /// triangles) and kept until the mesh changes; safe to call from
    /// several threads at once.
    Topology topology() const;

private:
    Topology computeTopology() const;

    /// The last topology() result. Every function that changes vertices or
    /// triangles clears it; copies carry it, a moved-from mesh (empty) has
    /// none.
    class TopologyCache {
    public:
        TopologyCache() = default;
        TopologyCache(const TopologyCache& o) : mValue(o.get()) {}
        TopologyCache(TopologyCache&& o) noexcept : mValue(o.take()) {}
        TopologyCache& operator=(const TopologyCache& o);
        TopologyCache& operator=(TopologyCache&& o) noexcept;
        std::optional<Topology> get() const;
        void set(const Topology& t) const;
        void clear();

    private:
        std::optional<Topology> take() noexcept;
        mutable std::mutex mMutex;
        mutable std::optional<Topology> mValue;
    };

    std::vector<glm::dvec3> mVertices;
    std::vector<Triangle> mTriangles;
    TopologyCache mTopology;
};

} // namespace voxtree
