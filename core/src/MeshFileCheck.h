#pragma once
// Private to the importer: what can be learnt about a mesh file before
// OpenMesh touches it, and the checks that refuse files OpenMesh would
// choke on (absurd header counts, truncation, UTF-16 text, NaN coordinates).

#include <glm/vec3.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace voxtree {

class MeshFileCheck {
public:
    enum class Format { Obj, Off, Stl, Ply, Om };

    struct Facts {
        Format format = Format::Obj;
        std::string formatName; ///< as in ImportReport::format
        std::uint64_t fileBytes = 0;
        bool binary = false;
        /// Faces the file declares (header count, or lines counted), or -1
        /// when unknown. OpenMesh silently drops some faces (repeated
        /// vertices); the difference is reported as degenerate.
        std::int64_t declaredFaces = -1;
        /// Vertices the header declares, or -1 (OBJ, STL); OpenMesh must read
        /// exactly these.
        std::int64_t declaredVertices = -1;
        /// Upper bounds implied by the file size; the collector stops a
        /// reader that goes past them.
        std::uint64_t maxVertices = 0;
        std::uint64_t maxFaceIndices = 0;
        std::uint64_t maxFaces = 0;
        /// Coordinates re-read in double, when the format allows it.
        std::vector<glm::dvec3> doubles;
        bool haveDoubles = false;
        /// ASCII STL: every facet corner in file order, re-read in double
        /// (OpenMesh merges corners by their float value, so they are matched
        /// to its vertices by that value); empty when a corner did not parse.
        std::vector<glm::dvec3> stlCorners;
    };

    /// @throw Error(Io) or Error(Format) with a message that starts with the
    /// quoted file name.
    static Facts check(const std::filesystem::path& path);

    /// "'path': " for messages.
    static std::string quoted(const std::filesystem::path& path);
};

} // namespace voxtree
