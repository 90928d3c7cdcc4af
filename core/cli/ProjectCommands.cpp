// info, new, fill-box and clear-box: the commands that create, inspect and
// edit a project file in place (always through the atomic save).
#include "Arguments.h"
#include "Command.h"
#include "JsonWriter.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>

#include <filesystem>
#include <iostream>
#include <optional>

namespace voxtree::cli {

namespace {

void writeSummary(JsonWriter& j, const std::string& file, const Project& p)
{
    const VoxelGrid& g = p.grid;
    const glm::dvec3 o = g.frame().originWorld();
    j.key("file").value(file);
    j.key("levels").value(g.levels());
    j.key("size_voxels").value(g.tree().size());
    j.key("voxel_size").value(g.frame().voxelSize());
    j.key("origin").beginArray().value(o.x).value(o.y).value(o.z).endArray();
    j.key("origin_voxels")
        .beginArray()
        .value(g.frame().origin().x)
        .value(g.frame().origin().y)
        .value(g.frame().origin().z)
        .endArray();
    j.key("extent_m").value(g.frame().voxelSize() * double(g.tree().size()));
    j.key("solid_voxels").value(g.tree().solidVoxelCount());
    j.key("nodes_per_level").beginArray();
    for (std::uint64_t n : g.tree().nodesPerLevel())
        j.value(n);
    j.endArray();
    j.key("bytes").value(std::uint64_t(g.tree().bytes()));
    j.key("ao");
    if (!p.ao) {
        j.null();
        return;
    }
    const AoSettings& s = p.ao->settings();
    j.beginObject();
    j.key("mode").value(modeName(s.mode));
    if (s.mode == AoMode::Rays) {
        j.key("rays").value(s.rays);
        j.key("seed").value(std::uint64_t(s.seed));
    }
    if (s.mode == AoMode::Cones)
        j.key("cones").value(s.cones);
    j.key("distance").value(s.distance);
    j.key("faces").value(std::uint64_t(p.ao->faceCount()));
    j.key("mean_ao").value(p.ao->meanValue());
    j.endObject();
}

void printSummary(const std::string& file, const Project& p)
{
    const VoxelGrid& g = p.grid;
    const glm::dvec3 o = g.frame().originWorld();
    std::cout << file << "\n"
              << "  levels        " << g.levels() << " (" << g.tree().size() << " voxels per axis)\n"
              << "  voxel size    " << g.frame().voxelSize() << " m\n"
              << "  origin        " << o.x << " " << o.y << " " << o.z << " m (voxel " << g.frame().origin().x << " "
              << g.frame().origin().y << " " << g.frame().origin().z << ")\n"
              << "  solid voxels  " << g.tree().solidVoxelCount() << "\n"
              << "  node bytes    " << g.tree().bytes() << "\n"
              << "  nodes per level (0 = voxels):";
    const auto counts = g.tree().nodesPerLevel();
    for (std::size_t l = 0; l < counts.size(); ++l)
        std::cout << (l % 8 == 0 ? "\n   " : "") << " " << l << ":" << counts[l];
    std::cout << "\n";
    std::cout << "  ambient occ.  ";
    if (p.ao) {
        const AoSettings& s = p.ao->settings();
        std::cout << modeName(s.mode);
        if (s.mode == AoMode::Rays)
            std::cout << " (" << s.rays << " rays, seed " << s.seed << ")";
        if (s.mode == AoMode::Cones)
            std::cout << " (" << s.cones << " cones)";
        std::cout << ", distance " << s.distance << " voxels, " << p.ao->faceCount() << " faces, mean "
                  << p.ao->meanValue() << "\n";
    } else {
        std::cout << "none\n";
    }
    for (const auto& [k, v] : p.metadata)
        std::cout << "  meta " << k << " = " << v << "\n";
}

int report(const Arguments& a, const std::string& file, const Project& p, const char* action)
{
    if (a.has("--json")) {
        JsonWriter j;
        j.beginObject();
        if (action)
            j.key("action").value(action);
        writeSummary(j, file, p);
        j.endObject();
        std::cout << j.str() << "\n";
    } else {
        if (action)
            std::cout << action << ": ";
        printSummary(file, p);
    }
    return 0;
}

int runBox(const std::vector<std::string>& args, bool solid)
{
    const char* name = solid ? "fill-box" : "clear-box";
    const Arguments a(name, args, {{"--json", 0}});
    a.expectPositional(7, "X0 Y0 Z0 X1 Y1 Z1 FILE.vxt");
    const auto& pos = a.positional();
    std::int64_t c[6];
    static const char* names[6] = {"X0", "Y0", "Z0", "X1", "Y1", "Z1"};
    for (int i = 0; i < 6; ++i)
        c[i] = a.toInt(pos[std::size_t(i)], names[i]);
    const Box box{{std::min(c[0], c[3]), std::min(c[1], c[4]), std::min(c[2], c[5])},
                  {std::max(c[0], c[3]), std::max(c[1], c[4]), std::max(c[2], c[5])}};
    const std::string& file = pos[6];
    Project p = ProjectFile::load(file);
    if (!p.grid.tree().bounds().contains(box))
        throw Error(Error::Kind::OutOfRange,
                    std::string(name) + ": the box reaches outside the grid, whose voxel indices run from 0 to " +
                        std::to_string(p.grid.tree().size() - 1) + " on each axis; '" + file + "' is unchanged");
    try {
        p.grid.tree().fillBox(box, solid);
        // Stored AO follows the edit (only the faces near the box are recomputed).
        if (p.ao)
            p.ao->update(p.grid.tree(), {&box, 1});
    } catch (const Error& e) {
        throw Error(e.kind(), std::string(name) + ": " + e.what() + "; '" + file + "' is unchanged");
    }
    ProjectFile::save(file, p);
    return report(a, file, p, name);
}

} // namespace

int runInfo(const std::vector<std::string>& args)
{
    const Arguments a("info", args, {{"--json", 0}});
    a.expectPositional(1, "FILE.vxt");
    const std::string& file = a.positional()[0];
    return report(a, file, ProjectFile::load(file), nullptr);
}

int runNew(const std::vector<std::string>& args)
{
    const Arguments a(
        "new", args, {{"--levels", 1}, {"--voxel-size", 1}, {"--origin", 3}, {"-o", 1}, {"--force", 0}, {"--json", 0}});
    a.expectPositional(0, "no positional arguments");
    const std::int64_t levels = a.toInt(a.option("--levels"), "--levels");
    if (levels < kMinLevels || levels > kMaxLevels)
        throw Error(Error::Kind::InvalidArgument, "new: --levels must be between " + std::to_string(kMinLevels) +
                                                      " and " + std::to_string(kMaxLevels) + ", not " +
                                                      std::to_string(levels));
    const double size = a.toDouble(a.option("--voxel-size"), "--voxel-size");
    glm::dvec3 origin{0.0};
    if (a.has("--origin"))
        origin = {a.toDouble(a.option("--origin", 0), "origin X"), a.toDouble(a.option("--origin", 1), "origin Y"),
                  a.toDouble(a.option("--origin", 2), "origin Z")};
    const std::string& file = a.option("-o");
    std::error_code ec;
    const auto status = std::filesystem::symlink_status(file, ec);
    if (!a.has("--force") && std::filesystem::exists(status))
        throw Error(Error::Kind::InvalidArgument, "new: '" + file + "' already exists; pass --force to replace it");
    if (ec && ec != std::errc::no_such_file_or_directory)
        throw Error(Error::Kind::Io, "new: cannot create '" + file + "': " + ec.message());
    std::optional<GridFrame> frame;
    try {
        frame = GridFrame::snapped(size, origin);
    } catch (const Error& e) {
        throw Error(e.kind(), std::string("new: --voxel-size/--origin: ") + e.what());
    }
    Project p{VoxelGrid(int(levels), *frame), {}};
    p.metadata["created_by"] = "voxtree new";
    ProjectFile::save(file, p);
    return report(a, file, p, "new");
}

int runFillBox(const std::vector<std::string>& args)
{
    return runBox(args, true);
}
int runClearBox(const std::vector<std::string>& args)
{
    return runBox(args, false);
}

} // namespace voxtree::cli
