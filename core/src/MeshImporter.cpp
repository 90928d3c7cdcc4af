// GCC 12 reports a false -Wmaybe-uninitialized inside OpenMesh's vector
// property templates in sanitizer builds; it is not in our code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include "MeshFileCheck.h"
#include "TriangleCollector.h"

#include <voxtree/Error.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/PolygonTriangulator.h>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <glm/geometric.hpp>

#include <bit>
#include <cmath>
#include <mutex>
#include <new>
#include <sstream>
#include <string>
#include <unordered_map>

namespace voxtree {

namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
    using Normal = OpenMesh::Vec3d;
};
using DoublePolyMesh = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

std::mutex& openMeshLock()
{
    static std::mutex m;
    return m;
}

/// While alive, OpenMesh's omerr/omlog/omout print nothing. (Capturing
/// their text instead would need connect/disconnect, which leak memory on
/// every call.) Only used under openMeshLock().
class SilenceOpenMesh {
public:
    SilenceOpenMesh() : mErr(::omerr().is_enabled()), mLog(::omlog().is_enabled()), mOut(::omout().is_enabled())
    {
        ::omerr().disable();
        ::omlog().disable();
        ::omout().disable();
    }
    ~SilenceOpenMesh()
    {
        ::omerr().flush();
        ::omlog().flush();
        ::omout().flush();
        if (mErr)
            ::omerr().enable();
        if (mLog)
            ::omlog().enable();
        if (mOut)
            ::omout().enable();
    }
    SilenceOpenMesh(const SilenceOpenMesh&) = delete;
    SilenceOpenMesh& operator=(const SilenceOpenMesh&) = delete;

private:
    bool mErr, mLog, mOut;
};

/// Progress after the file check, and after OpenMesh's read.
constexpr double kCheckedFraction = 0.15, kReadFraction = 0.9;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& why)
{
    throw Error(Error::Kind::Format, MeshFileCheck::quoted(path) + why);
}

/// Runs OpenMesh on the file and returns what it read.
TriangleCollector readWithOpenMesh(const std::filesystem::path& path, const MeshFileCheck::Facts& facts,
                                   const ProgressFn& progress)
{
    // A little slack over the size-derived bounds: they are not exact for
    // every writer's layout, only a guard against lying headers.
    TriangleCollector c(facts.maxVertices + 16, facts.maxFaces + 16, facts.maxFaceIndices + 64);
    // Elements to expect, for the progress: the header's counts, else the
    // vertices the check parsed and about two triangles per vertex (a
    // closed triangle mesh has F = 2V - 4 + 4g).
    const std::uint64_t vertices = facts.declaredVertices >= 0 ? std::uint64_t(facts.declaredVertices)
                                   : facts.haveDoubles         ? facts.doubles.size()
                                                               : 0;
    const std::uint64_t faces = facts.declaredFaces >= 0 ? std::uint64_t(facts.declaredFaces) : 2 * vertices;
    c.setProgress(&progress, kCheckedFraction, kReadFraction, vertices + faces);
    std::lock_guard lock(openMeshLock());
    SilenceOpenMesh quiet;
    const auto why = [](const std::string& what) { return what; };
    try {
        OpenMesh::IO::Options opt;
        if (facts.format == MeshFileCheck::Format::Om) {
            // The OM reader needs a real OpenMesh kernel; it keeps doubles.
            DoublePolyMesh mesh;
            if (!OpenMesh::IO::read_mesh(mesh, path.string(), opt))
                fail(path, why("OpenMesh could not read it as an OM file"));
            for (const auto v : mesh.vertices()) {
                const auto& p = mesh.point(v);
                c.add_vertex(OpenMesh::Vec3d(p[0], p[1], p[2]));
            }
            // Walk each face's halfedge loop by hand, checking every handle:
            // a corrupt file can hold out-of-range handles or loops that
            // never return to their start.
            const auto nh = int(mesh.n_halfedges()), nv = int(mesh.n_vertices());
            OpenMesh::IO::BaseImporter::VHandles vs;
            for (const auto f : mesh.faces()) {
                vs.clear();
                const OpenMesh::HalfedgeHandle start = mesh.halfedge_handle(f);
                OpenMesh::HalfedgeHandle h = start;
                do {
                    if (h.idx() < 0 || h.idx() >= nh || int(vs.size()) > nh)
                        fail(path, "OM face " + std::to_string(f.idx() + 1) + " has corrupt connectivity");
                    const OpenMesh::VertexHandle v = mesh.to_vertex_handle(h);
                    if (v.idx() < 0 || v.idx() >= nv)
                        fail(path, "OM face " + std::to_string(f.idx() + 1) + " refers to a missing vertex");
                    vs.push_back(v);
                    h = mesh.next_halfedge_handle(h);
                } while (h != start);
                c.add_face(vs);
            }
        } else if (!OpenMesh::IO::IOManager().read(path.string(), c, opt)) {
            fail(path, why("OpenMesh could not read it"));
        }
    } catch (const TriangleCollector::LimitExceeded& e) {
        fail(path, why(e.what()));
    } catch (const std::bad_alloc&) {
        fail(path, "ran out of memory while OpenMesh read it");
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        fail(path, why(std::string("OpenMesh failed: ") + e.what()));
    }
    return c;
}

/// ASCII STL: OpenMesh hands over each distinct corner once, as floats.
/// Replaces every position by the double the file holds for it, when all
/// the file's corners that round to that float agree (they do unless the
/// file has points closer than float precision, which OpenMesh welded).
/// Returns true when every position was replaced.
bool exactStlPositions(const std::vector<glm::dvec3>& corners, std::vector<glm::dvec3>& positions)
{
    struct Key {
        float x, y, z;
        bool operator==(const Key&) const = default; // -0 == +0, as OpenMesh's comparison
    };
    struct Hash {
        std::size_t operator()(const Key& k) const
        {
            // +0.0f for -0.0f, so that equal keys hash alike.
            const auto bits = [](float v) { return std::bit_cast<std::uint32_t>(v == 0.0f ? 0.0f : v); };
            return std::hash<std::uint64_t>()((std::uint64_t(bits(k.x)) << 32 | bits(k.y)) * 0x9E3779B97F4A7C15ull ^
                                              bits(k.z));
        }
    };
    struct Exact {
        glm::dvec3 p;
        bool agree = true;
    };
    std::unordered_map<Key, Exact, Hash> byFloat;
    byFloat.reserve(positions.size());
    for (const glm::dvec3& p : corners) {
        const auto [it, fresh] = byFloat.try_emplace(Key{float(p.x), float(p.y), float(p.z)}, Exact{p});
        if (!fresh && it->second.p != p)
            it->second.agree = false;
    }
    std::vector<glm::dvec3> exact(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const glm::dvec3& q = positions[i];
        const auto it = byFloat.find(Key{float(q.x), float(q.y), float(q.z)});
        if (it == byFloat.end() || !it->second.agree)
            return false;
        exact[i] = it->second.p;
    }
    positions = std::move(exact);
    return true;
}

std::string vec(const glm::dvec3& p)
{
    std::ostringstream s;
    s << "(" << p.x << ", " << p.y << ", " << p.z << ")";
    return s.str();
}

} // namespace

const std::vector<std::string>& MeshImporter::extensions()
{
    static const std::vector<std::string> e{".obj", ".off", ".stl", ".ply", ".om"};
    return e;
}

TriangleMesh MeshImporter::read(const std::filesystem::path& path, ImportReport* report, const glm::dmat4& transform,
                                const ProgressFn& progress)
{
    const auto step = [&](double fraction) {
        if (progress && !progress(fraction))
            throw Error(Error::Kind::Cancelled, "reading the mesh was cancelled");
    };
    step(0.0);
    const MeshFileCheck::Facts facts = MeshFileCheck::check(path);
    step(kCheckedFraction);
    TriangleCollector c = readWithOpenMesh(path, facts, progress);
    step(kReadFraction);

    if (facts.declaredVertices >= 0 && c.positions.size() != std::uint64_t(facts.declaredVertices))
        fail(path, "OpenMesh read " + std::to_string(c.positions.size()) + " vertices where the header declares " +
                       std::to_string(facts.declaredVertices) + " (truncated or corrupt)");
    if (facts.declaredFaces >= 0 && c.n_faces() > std::uint64_t(facts.declaredFaces))
        fail(path, "OpenMesh read " + std::to_string(c.n_faces()) + " faces where the file declares " +
                       std::to_string(facts.declaredFaces) + " (corrupt)");

    ImportReport r;
    r.file = path.string();
    r.format = facts.formatName;
    r.vertices = c.positions.size();
    r.faces = c.n_faces();

    // Positions: the double re-read when it agrees with OpenMesh's floats.
    const bool om = facts.format == MeshFileCheck::Format::Om;
    r.positionsExact = om || facts.formatName == "stl-binary";
    if (facts.haveDoubles && facts.doubles.size() == c.positions.size()) {
        bool agree = true;
        for (std::size_t i = 0; i < c.positions.size() && agree; ++i)
            for (int k = 0; k < 3; ++k)
                if (float(facts.doubles[i][k]) != float(c.positions[i][k]))
                    agree = false;
        if (agree) {
            c.positions = facts.doubles;
            r.positionsExact = true;
        }
    }
    if (!facts.stlCorners.empty() && exactStlPositions(facts.stlCorners, c.positions))
        r.positionsExact = true;
    for (std::size_t i = 0; i < c.positions.size(); ++i) {
        const glm::dvec3& p = c.positions[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            fail(path, "vertex " + std::to_string(i + 1) + " of " + std::to_string(c.positions.size()) +
                           " is not finite: " + vec(p));
    }

    // Faces: check indices, split polygons, drop degenerate triangles.
    std::vector<TriangleMesh::Triangle> triangles;
    triangles.reserve(c.indices.size());
    const auto nv = std::int64_t(c.positions.size());
    std::vector<glm::dvec3> corners;
    std::vector<PolygonTriangulator::Corners> split;
    for (std::size_t f = 0; f + 1 < c.faceOffsets.size(); ++f) {
        const std::int64_t* idx = c.indices.data() + c.faceOffsets[f];
        const std::size_t n = std::size_t(c.faceOffsets[f + 1] - c.faceOffsets[f]);
        for (std::size_t k = 0; k < n; ++k)
            if (idx[k] < 0 || idx[k] >= nv)
                fail(path, "face " + std::to_string(f + 1) + " refers to vertex " + std::to_string(idx[k] + 1) +
                               ", but the file has " + std::to_string(nv) + " vertices");
        if (n < 3) {
            ++r.degenerateTriangles;
            continue;
        }
        if (n > 3)
            ++r.polygonsTriangulated;
        corners.clear();
        for (std::size_t k = 0; k < n; ++k)
            corners.push_back(c.positions[std::size_t(idx[k])]);
        split.clear();
        const PolygonTriangulator::Method how = PolygonTriangulator::triangulate(corners, split);
        if (how == PolygonTriangulator::Method::EarClip)
            ++r.concavePolygons;
        else if (how == PolygonTriangulator::Method::Fallback)
            ++r.irregularPolygons;
        for (const PolygonTriangulator::Corners& t : split) {
            const auto a = std::uint32_t(idx[t[0]]), b = std::uint32_t(idx[t[1]]), d = std::uint32_t(idx[t[2]]);
            const glm::dvec3 e = glm::cross(c.positions[b] - c.positions[a], c.positions[d] - c.positions[a]);
            if (a == b || b == d || a == d || (e.x == 0.0 && e.y == 0.0 && e.z == 0.0)) {
                ++r.degenerateTriangles;
                continue;
            }
            triangles.push_back({a, b, d});
        }
        if ((f & 0xFFFF) == 0xFFFF)
            step(kReadFraction + (1.0 - kReadFraction) * 0.5 * double(f) / double(c.faceOffsets.size()));
    }
    // Faces OpenMesh dropped itself (repeated vertices) are degenerate too.
    if (facts.declaredFaces > std::int64_t(r.faces))
        r.degenerateTriangles += std::uint64_t(facts.declaredFaces) - r.faces;
    if (triangles.empty())
        fail(path, "contains no triangles (" + std::to_string(r.vertices) + " vertices, " + std::to_string(r.faces) +
                       " faces read" +
                       (r.degenerateTriangles ? ", " + std::to_string(r.degenerateTriangles) + " degenerate" : "") +
                       "): points or lines only, or not a mesh in this format");

    TriangleMesh mesh(std::move(c.positions), std::move(triangles));
    mesh.transform(transform);
    r.triangles = mesh.triangles().size();
    r.bounds = mesh.bounds();
    r.topology = mesh.topology();
    if (report)
        *report = std::move(r);
    step(1.0);
    return mesh;
}

TriangleMesh MeshImporter::readScene(const std::vector<Source>& sources, std::vector<ImportReport>* reports)
{
    TriangleMesh scene;
    std::vector<ImportReport> rs;
    rs.reserve(sources.size());
    for (const Source& s : sources) {
        ImportReport r;
        const TriangleMesh m = read(s.path, &r, s.transform);
        scene.append(m);
        rs.push_back(std::move(r));
    }
    if (reports)
        *reports = std::move(rs);
    return scene;
}

} // namespace voxtree
