// voxelize: import one or more meshes into one scene and write its voxels
// as a new project file.
#include "Arguments.h"
#include "Command.h"
#include "JsonWriter.h"

#include <voxtree/Error.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/ProjectFile.h>
#include <voxtree/Voxelizer.h>

#include <chrono>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace voxtree::cli {

namespace {

/// Default memory budget: enough for resolution ~4096 surfaces, and a
/// clear refusal instead of swapping for absurd requests.
constexpr std::int64_t kDefaultBudgetMiB = 4096;

} // namespace

int runVoxelize(const std::vector<std::string>& args)
{
    const Arguments a("voxelize", args,
                      {{"-o", 1},
                       {"--voxel-size", 1},
                       {"--resolution", 1},
                       {"--mode", 1},
                       {"--threads", 1},
                       {"--max-memory-mb", 1},
                       {"--force", 0},
                       {"--json", 0}});
    if (a.positional().empty())
        throw Error(Error::Kind::InvalidArgument, "voxelize: give at least one mesh file (see 'voxtree --help')");
    if (a.has("--voxel-size") == a.has("--resolution"))
        throw Error(Error::Kind::InvalidArgument,
                    "voxelize: give exactly one of --voxel-size S and --resolution N (see 'voxtree --help')");
    Voxelizer::Options o;
    if (a.has("--voxel-size")) {
        o.voxelSize = a.toDouble(a.option("--voxel-size"), "--voxel-size");
        if (!(o.voxelSize > 0))
            throw Error(Error::Kind::InvalidArgument, "voxelize: --voxel-size must be positive");
    } else {
        const std::int64_t n = a.toInt(a.option("--resolution"), "--resolution");
        if (n < 1 || n > nodeSize(kMaxLevels))
            throw Error(Error::Kind::InvalidArgument,
                        "voxelize: --resolution must be between 1 and " + std::to_string(nodeSize(kMaxLevels)));
        o.resolution = int(n);
    }
    if (a.has("--mode"))
        o.mode = Voxelizer::modeFromName(a.option("--mode"));
    if (a.has("--threads")) {
        const std::int64_t t = a.toInt(a.option("--threads"), "--threads");
        if (t < 0 || t > 256)
            throw Error(Error::Kind::InvalidArgument, "voxelize: --threads must be between 0 (all cores) and 256");
        o.threads = unsigned(t);
    }
    const std::int64_t budget =
        a.has("--max-memory-mb") ? a.toInt(a.option("--max-memory-mb"), "--max-memory-mb") : kDefaultBudgetMiB;
    if (budget < 0)
        throw Error(Error::Kind::InvalidArgument, "voxelize: --max-memory-mb must be 0 (no limit) or more");
    o.maxBytes = std::uint64_t(budget) * 1024 * 1024;
    const std::string& out = a.option("-o");
    if (!a.has("--force") && std::filesystem::exists(out))
        throw Error(Error::Kind::InvalidArgument, "voxelize: '" + out + "' already exists; pass --force to replace it");

    const auto start = std::chrono::steady_clock::now();
    std::vector<MeshImporter::Source> sources;
    for (const std::string& file : a.positional())
        sources.push_back({file, glm::dmat4(1.0)});
    std::vector<ImportReport> reports;
    const TriangleMesh scene = MeshImporter::readScene(sources, &reports);
    const double importSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const TriangleMesh::Topology topo = scene.topology();

    const Voxelizer::Result r = Voxelizer::voxelize(scene, o);
    Project p{r.grid, {}};
    p.metadata["created_by"] = "voxtree voxelize";
    p.metadata["voxelize.mode"] = Voxelizer::name(o.mode);
    std::string files;
    for (const std::string& f : a.positional())
        files += (files.empty() ? "" : "\n") + f;
    p.metadata["voxelize.sources"] = files;
    if (o.mode == Voxelizer::Mode::Solid)
        p.metadata["voxelize.inside_method"] = Voxelizer::name(r.insideMethod);
    ProjectFile::save(out, p);

    std::uint64_t degenerate = 0, vertices = 0;
    for (const ImportReport& rep : reports) {
        degenerate += rep.degenerateTriangles;
        vertices += rep.vertices;
    }
    const glm::dvec3 origin = r.grid.frame().originWorld();
    if (a.has("--json")) {
        JsonWriter j;
        j.beginObject();
        j.key("output").value(out);
        j.key("mode").value(Voxelizer::name(o.mode));
        j.key("triangles").value(std::uint64_t(scene.triangles().size()));
        j.key("vertices").value(vertices);
        j.key("degenerate_triangles").value(degenerate);
        j.key("watertight").value(topo.watertight());
        j.key("boundary_edges").value(topo.boundaryEdges);
        j.key("non_manifold_edges").value(topo.nonManifoldEdges);
        j.key("solid_voxels").value(r.grid.tree().solidVoxelCount());
        j.key("levels").value(r.grid.levels());
        j.key("voxel_size").value(r.grid.frame().voxelSize());
        j.key("origin").beginArray().value(origin.x).value(origin.y).value(origin.z).endArray();
        j.key("origin_voxels")
            .beginArray()
            .value(r.grid.frame().origin().x)
            .value(r.grid.frame().origin().y)
            .value(r.grid.frame().origin().z)
            .endArray();
        if (o.mode == Voxelizer::Mode::Solid)
            j.key("inside_method").value(Voxelizer::name(r.insideMethod));
        j.key("estimated_voxels").value(r.estimate.voxels);
        j.key("estimated_bytes").value(r.estimate.bytes);
        j.key("bytes").value(std::uint64_t(r.grid.tree().bytes()));
        j.key("threads").value(std::uint64_t(r.threads));
        j.key("seconds").value(r.seconds);
        j.key("import_seconds").value(importSeconds);
        j.key("files").beginArray();
        for (const ImportReport& rep : reports) {
            j.beginObject();
            j.key("file").value(rep.file);
            j.key("format").value(rep.format);
            j.key("vertices").value(rep.vertices);
            j.key("triangles").value(rep.triangles);
            j.key("degenerate_triangles").value(rep.degenerateTriangles);
            j.key("polygons_triangulated").value(rep.polygonsTriangulated);
            j.key("concave_polygons").value(rep.concavePolygons);
            j.key("irregular_polygons").value(rep.irregularPolygons);
            j.key("watertight").value(rep.watertight());
            j.key("positions_exact").value(rep.positionsExact);
            j.endObject();
        }
        j.endArray();
        j.endObject();
        std::cout << j.str() << "\n";
    } else {
        std::cout << "voxelize: " << out << "\n"
                  << "  meshes        " << reports.size() << " (" << scene.triangles().size() << " triangles, "
                  << degenerate << " degenerate dropped, " << (topo.watertight() ? "watertight" : "not watertight")
                  << ")\n"
                  << "  mode          " << Voxelizer::name(o.mode);
        if (o.mode == Voxelizer::Mode::Solid)
            std::cout << " (" << Voxelizer::name(r.insideMethod) << ")";
        std::cout << "\n"
                  << "  voxel size    " << r.grid.frame().voxelSize() << " m, " << r.grid.levels() << " levels\n"
                  << "  origin        " << origin.x << " " << origin.y << " " << origin.z << " m\n"
                  << "  solid voxels  " << r.grid.tree().solidVoxelCount() << " (estimated " << r.estimate.voxels
                  << ")\n"
                  << "  node bytes    " << r.grid.tree().bytes() << "\n"
                  << "  time          " << importSeconds << " s import, " << r.seconds << " s voxelize on " << r.threads
                  << " thread(s)\n";
    }
    return 0;
}

} // namespace voxtree::cli
