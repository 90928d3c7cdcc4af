#pragma once
// Voxtree project files (.vxt). All integers little-endian.
//
//   header, 32 bytes
//     0  magic    8 bytes  89 'V' 'X' 'T' 0D 0A 1A 0A  (catches text-mode
//                          transfers and truncated copies, as PNG does)
//     8  version  u32      kVersion; newer files are refused with a message
//    12  sections u32      1..kMaxSections
//    16  size     u64      total file size in bytes
//    24  crc      u32      CRC-32 of bytes 0..23 followed by the section table
//    28  reserved u32      0
//   section table, 32 bytes per section
//     0  tag      4 bytes  "FRAM", "TREE", "META" (others: see flags)
//     4  flags    u32      bit 0: required (a reader that does not know the
//                          tag must refuse the file); other bits 0
//     8  offset   u64      from the start of the file; sections do not overlap
//    16  length   u64
//    24  crc      u32      CRC-32 of the section's bytes
//    28  reserved u32      0
//   FRAM (required, 36 bytes): u32 levels, f64 voxel size (metres),
//        i64 x3 origin (global index of local voxel (0, 0, 0))
//   TREE (required): Octree::encode() of the voxels
//   META (optional): u32 count, then per entry u32 key length, key bytes,
//        u32 value length, value bytes; UTF-8, keys unique and non-empty
//   AOCC (optional, present when Project::ao is set): AmbientOcclusion::
//        encode(): settings, the tree's levels, the face count, then one f32
//        value in [0, 1] per exposed face of TREE in canonical order (the
//        faces themselves are not stored: they are derived from TREE). A
//        reader refuses a section whose levels or face count do not match
//        TREE; a reader that predates AOCC skips it (optional) and loses AO.
//        Stale values (AmbientOcclusion::isCurrent: cone values of AOCC
//        version 1, from an older algorithm) are dropped: the project loads
//        without AO, to be computed again.
//
// Loading checks the size, the header, the table and each checksum before it
// decodes anything, and decoding allocates at most a fixed multiple of the
// file's size, so no file can make it crash, hang or exhaust memory.

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Progress.h>
#include <voxtree/VoxelGrid.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace voxtree {

struct Project {
    VoxelGrid grid{8, GridFrame(0.01, {})};
    /// Free-form editor state (camera, source mesh path, settings).
    std::map<std::string, std::string> metadata;
    /// Ambient occlusion of grid.tree()'s exposed faces, or empty.
    /// @note Invariant when set: ao->matches(grid.tree()). Whoever edits the
    /// tree must then call ao->update() (or compute(), or reset ao); encode()
    /// and save() refuse a project that breaks it.
    std::optional<AmbientOcclusion> ao{};

    /// Equal voxels, frame, metadata and AO (settings, faces and values;
    /// AoSettings::threads is ignored, as the file does not store it).
    friend bool operator==(const Project& a, const Project& b);
};

class ProjectFile {
public:
    static constexpr std::uint32_t kVersion = 1;
    static constexpr std::uint32_t kMaxSections = 64;
    static constexpr std::size_t kHeaderSize = 32;
    static constexpr std::size_t kSectionEntrySize = 32;
    static constexpr std::size_t kMaxKeyBytes = 1024;

    /// @throw Error(InvalidArgument) when project.ao is set but does not
    /// match project.grid.tree() (see Project::ao).
    static std::vector<std::uint8_t> encode(const Project& project);
    /// @throw Error(Format) saying what is wrong with the bytes (an AOCC
    /// section that does not fit the tree included).
    static Project decode(std::span<const std::uint8_t> bytes);

    /// Saves atomically (see AtomicFile): on any failure the file previously
    /// at `path` is untouched.
    /// @throw Error(InvalidArgument) as encode(), naming the file;
    /// Error(Io) or Error(Cancelled).
    static void save(const std::filesystem::path& path, const Project& project, const ProgressFn& progress = {});
    /// @throw Error(Io) when the file cannot be read, Error(Format) naming the
    /// file and the problem when it is not a valid project, Error(Cancelled).
    static Project load(const std::filesystem::path& path, const ProgressFn& progress = {});
};

} // namespace voxtree
