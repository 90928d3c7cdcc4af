#pragma once
// Reads mesh files into TriangleMesh through OpenMesh: OBJ, ASCII OFF
// (binary and n-dimensional OFF are refused, with a message saying so), STL
// (ASCII and binary), PLY (ASCII and binary, either byte order) and OM.
// Polygons are split into triangles by PolygonTriangulator (a fan for
// convex polygons, ear clipping for concave ones).
//
// Files from the wild are checked on both sides of OpenMesh:
// - before: the file must exist, be non-empty, not be UTF-16/32 text or
//   binary garbage where text is expected, and its header must not promise
//   more elements than its size can hold (PLY element counts, OFF counts,
//   the binary STL triangle count, OM header counts). Text formats are
//   scanned for non-finite coordinates, refused with the vertex number, and
//   OBJ face references for their syntax (v, v/t, v//n or v/t/n: OpenMesh
//   aborts the process on some malformed ones).
// - after: faces referring to missing vertices, zero triangles (points or
//   lines only), non-finite coordinates; degenerate triangles are counted in
//   the report and dropped.
// Every failure is an Error whose one-line message names the file and the
// reason; OpenMesh's own console chatter is captured, never printed.
//
// Precision: OpenMesh's readers hand positions over in single precision for
// every format but OM. For OBJ, ASCII OFF and PLY files whose vertex element
// comes first, the importer re-reads the coordinates itself in double and
// uses them when they agree with OpenMesh's (ImportReport::positionsExact);
// otherwise the single-precision values are used.
//
// Vertex numbers in messages count from 1, as OBJ does.
//
// Thread safety: imports may be called from several threads; the OpenMesh
// part of each runs under one process-wide lock (its readers keep state).

#include <voxtree/ImportReport.h>
#include <voxtree/Progress.h>
#include <voxtree/TriangleMesh.h>

#include <glm/mat4x4.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace voxtree {

class MeshImporter {
public:
    /// One mesh of a scene: a file and where to put it.
    struct Source {
        std::filesystem::path path;
        glm::dmat4 transform{1.0};
    };

    /// Lower-case extensions (with the dot) that read() accepts.
    static const std::vector<std::string>& extensions();

    /// Reads one file and applies `transform` (see TriangleMesh::transform).
    /// `progress` follows the elements read against the counts the file
    /// declares (or the vertices the pre-check found); returning false
    /// cancels at the next few thousand elements (OM files: after the read).
    /// @throw Error(Io) when the file cannot be opened, Error(Format) naming
    /// the file and the problem, Error(InvalidArgument) for a bad transform,
    /// Error(Cancelled).
    static TriangleMesh read(const std::filesystem::path& path, ImportReport* report = nullptr,
                             const glm::dmat4& transform = glm::dmat4(1.0), const ProgressFn& progress = {});

    /// Reads several files into one mesh, each with its own transform.
    /// `reports` receives one entry per source, in order. Fails as a whole
    /// (no partial scene) on the first file that fails.
    static TriangleMesh readScene(const std::vector<Source>& sources, std::vector<ImportReport>* reports = nullptr);
};

} // namespace voxtree
