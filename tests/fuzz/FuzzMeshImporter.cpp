// libFuzzer target for the mesh importer (the checks in front of OpenMesh
// and after it) and the voxelizer behind it. Input: the first byte b
// selects the file's extension (MeshImporter::extensions()[b % 5]: .obj
// .off .stl .ply .om) and the voxelization (mode (b / 5) % 3, resolution
// 1 + (b / 15) % 17), the rest is the file's content, written to a scratch
// file that MeshImporter::read opens like any user's file. A voxtree::Error is an expected rejection;
// anything else (another exception, a crash, a sanitizer report, a hang or
// an allocation the file's size does not justify, which -malloc_limit_mb
// and -timeout catch) is a bug. A mesh that is accepted must keep the
// TriangleMesh invariants, have triangles, none of them with a repeated
// vertex (the importer drops degenerate ones), and agree with its report;
// its voxels (or a voxtree::Error: a mesh too large or too thin for the
// frame) must form a valid tree, not empty in the conservative mode.
#include "FuzzCheck.h"

#include <voxtree/ImportReport.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/Voxelizer.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <system_error>
#include <unistd.h>

using namespace voxtree;
namespace fs = std::filesystem;

namespace {

/// This process's scratch directory (removed at exit): several fuzzing
/// jobs may run at once.
const fs::path& scratchDir()
{
    static const fs::path dir = [] {
        std::error_code ec;
        fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
        fs::path d = base / ("voxtree-fuzz-mesh-" + std::to_string(::getpid()));
        fs::create_directories(d);
        std::atexit([] {
            std::error_code ignored;
            fs::remove_all(scratchDir(), ignored);
        });
        return d;
    }();
    return dir;
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size < 1)
        return 0;
    const auto& extensions = MeshImporter::extensions();
    const fs::path path = scratchDir() / ("input" + extensions[data[0] % extensions.size()]);
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
        VOXTREE_FUZZ_CHECK(out.good());
    }

    ImportReport report;
    std::optional<TriangleMesh> mesh;
    if (!fuzz::runExpectingOnlyVoxtreeErrors("MeshImporter::read",
                                             [&] { mesh.emplace(MeshImporter::read(path, &report)); }))
        return 0; // rejected with a voxtree::Error: expected

    VOXTREE_FUZZ_CHECK(!mesh->empty());
    VOXTREE_FUZZ_CHECK(report.triangles == mesh->triangles().size());
    for (const glm::dvec3& v : mesh->vertices())
        VOXTREE_FUZZ_CHECK(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z));
    const std::size_t n = mesh->vertices().size();
    for (const auto& t : mesh->triangles()) {
        VOXTREE_FUZZ_CHECK(t[0] < n && t[1] < n && t[2] < n);
        VOXTREE_FUZZ_CHECK(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
    }

    Voxelizer::Options options;
    options.mode = Voxelizer::Mode((data[0] / 5) % 3);
    options.resolution = 1 + (data[0] / 15) % 17;
    options.threads = 1;
    options.maxBytes = std::uint64_t{256} << 20;
    std::optional<Voxelizer::Result> voxels;
    if (!fuzz::runExpectingOnlyVoxtreeErrors("Voxelizer::voxelize",
                                             [&] { voxels.emplace(Voxelizer::voxelize(*mesh, options)); }))
        return 0;
    const Octree& tree = voxels->grid.tree();
    VOXTREE_FUZZ_CHECK(tree.validate());
    VOXTREE_FUZZ_CHECK(voxels->triangles == mesh->triangles().size());
    if (options.mode == Voxelizer::Mode::Conservative) // every triangle touches a voxel
        VOXTREE_FUZZ_CHECK(tree.solidVoxelCount() > 0);
    return 0;
}
