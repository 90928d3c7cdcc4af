#pragma once
// Private to the importer: an OpenMesh BaseImporter that keeps positions and
// face index lists exactly as the reader hands them over, with no halfedge
// connectivity (so non-manifold input loses nothing), and that stops a
// reader going past the element counts the file size allows (a header that
// lies would otherwise make it loop or allocate without end).

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <voxtree/Progress.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace voxtree {

class TriangleCollector : public OpenMesh::IO::BaseImporter {
public:
    /// Thrown through OpenMesh's reader when a limit is passed.
    struct LimitExceeded : std::runtime_error {
        using std::runtime_error::runtime_error;
    };

    TriangleCollector(std::uint64_t maxVertices, std::uint64_t maxFaces, std::uint64_t maxFaceIndices)
        : mMaxVertices(maxVertices), mMaxFaces(maxFaces), mMaxIndices(maxFaceIndices)
    {
    }

    /// Reports (vertices + faces read) / expectedElements, mapped onto
    /// [from, to], every kProgressEvery elements; when `progress` returns
    /// false, throws Error(Cancelled) through OpenMesh's reader.
    /// expectedElements 0: unknown (nothing is reported, Cancel still works).
    void setProgress(const ProgressFn* progress, double from, double to, std::uint64_t expectedElements)
    {
        mProgress = progress && *progress ? progress : nullptr;
        mFrom = from;
        mTo = to;
        mExpected = expectedElements;
    }

    std::vector<glm::dvec3> positions;
    std::vector<std::int64_t> indices;         ///< all faces' vertex indices, concatenated
    std::vector<std::uint64_t> faceOffsets{0}; ///< face f is indices[faceOffsets[f], faceOffsets[f + 1])

    using VH = OpenMesh::VertexHandle;
    using FH = OpenMesh::FaceHandle;
    using HH = OpenMesh::HalfedgeHandle;
    using EH = OpenMesh::EdgeHandle;
    using Status = OpenMesh::Attributes::StatusInfo;

    VH add_vertex(const OpenMesh::Vec3f& p) override { return push({p[0], p[1], p[2]}); }
    VH add_vertex(const OpenMesh::Vec3d& p) override { return push({p[0], p[1], p[2]}); }
    VH add_vertex() override { return push({0.0, 0.0, 0.0}); }
    void set_point(VH v, const OpenMesh::Vec3f& p) override
    {
        if (v.is_valid() && std::size_t(v.idx()) < positions.size())
            positions[std::size_t(v.idx())] = {p[0], p[1], p[2]};
    }
    FH add_face(const VHandles& vs) override;
    FH add_face(HH) override { throw LimitExceeded("halfedge-based faces are not supported by this importer"); }
    HH add_edge(VH, VH) override { throw LimitExceeded("halfedge-based input is not supported by this importer"); }

    // Attributes: ignored.
    void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec2f>&) override {}
    void add_face_texcoords(FH, VH, const std::vector<OpenMesh::Vec3f>&) override {}
    void set_face_texindex(FH, int) override {}
    void set_halfedge(VH, HH) override {}
    void set_normal(VH, const OpenMesh::Vec3f&) override {}
    void set_normal(VH, const OpenMesh::Vec3d&) override {}
    void set_color(VH, const OpenMesh::Vec3uc&) override {}
    void set_color(VH, const OpenMesh::Vec4uc&) override {}
    void set_color(VH, const OpenMesh::Vec3f&) override {}
    void set_color(VH, const OpenMesh::Vec4f&) override {}
    void set_texcoord(VH, const OpenMesh::Vec2f&) override {}
    void set_status(VH, const Status&) override {}
    void set_next(HH, HH) override {}
    void set_face(HH, FH) override {}
    void request_face_texcoords2D() override {}
    void set_texcoord(HH, const OpenMesh::Vec2f&) override {}
    void set_texcoord(VH, const OpenMesh::Vec3f&) override {}
    void set_texcoord(HH, const OpenMesh::Vec3f&) override {}
    void set_status(HH, const Status&) override {}
    void set_color(EH, const OpenMesh::Vec3uc&) override {}
    void set_color(EH, const OpenMesh::Vec4uc&) override {}
    void set_color(EH, const OpenMesh::Vec3f&) override {}
    void set_color(EH, const OpenMesh::Vec4f&) override {}
    void set_status(EH, const Status&) override {}
    void set_normal(FH, const OpenMesh::Vec3f&) override {}
    void set_normal(FH, const OpenMesh::Vec3d&) override {}
    void set_color(FH, const OpenMesh::Vec3uc&) override {}
    void set_color(FH, const OpenMesh::Vec4uc&) override {}
    void set_color(FH, const OpenMesh::Vec3f&) override {}
    void set_color(FH, const OpenMesh::Vec4f&) override {}
    void set_status(FH, const Status&) override {}
    void add_texture_information(int, std::string) override {}
    /// Ignores the header's counts on purpose: they may be lies.
    void reserve(unsigned, unsigned, unsigned) override {}

    size_t n_vertices() const override { return positions.size(); }
    size_t n_faces() const override { return faceOffsets.size() - 1; }
    size_t n_edges() const override { return 0; }

private:
    static constexpr std::uint64_t kProgressEvery = 8192;

    VH push(const glm::dvec3& p);
    void tick()
    {
        if (mProgress && ++mSinceReport >= kProgressEvery) {
            mSinceReport = 0;
            report();
        }
    }
    void report();

    std::uint64_t mMaxVertices;
    std::uint64_t mMaxFaces;
    std::uint64_t mMaxIndices;
    const ProgressFn* mProgress = nullptr;
    double mFrom = 0.0, mTo = 1.0;
    std::uint64_t mExpected = 0;
    std::uint64_t mSinceReport = 0;
};

} // namespace voxtree
