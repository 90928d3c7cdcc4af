// raycast: the first solid voxel along a ray (origin and direction in world
// metres), as the editor's picking sees it. A miss is not an error.
#include "Arguments.h"
#include "Command.h"
#include "JsonWriter.h"

#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>
#include <voxtree/Raycaster.h>

#include <iostream>
#include <limits>

namespace voxtree::cli {

int runRaycast(const std::vector<std::string>& args)
{
    const Arguments a("raycast", args, {{"--max-distance", 1}, {"--json", 0}});
    a.expectPositional(7, "FILE.vxt OX OY OZ DX DY DZ");
    const auto& pos = a.positional();
    static const char* names[6] = {"OX", "OY", "OZ", "DX", "DY", "DZ"};
    double v[6];
    for (int i = 0; i < 6; ++i)
        v[i] = a.toDouble(pos[std::size_t(i) + 1], names[i]);
    const glm::dvec3 origin{v[0], v[1], v[2]}, direction{v[3], v[4], v[5]};
    double maxDistance = std::numeric_limits<double>::infinity();
    if (a.has("--max-distance")) {
        maxDistance = a.toDouble(a.option("--max-distance"), "--max-distance");
        if (maxDistance < 0)
            throw Error(Error::Kind::InvalidArgument, "raycast: --max-distance must be zero or positive");
    }
    const std::string& file = pos[0];
    const Project p = ProjectFile::load(file);
    std::optional<RayHit> hit;
    try {
        hit = raycast(p.grid, origin, direction, maxDistance);
    } catch (const Error& e) {
        throw Error(e.kind(), std::string("raycast: ") + e.what());
    }
    if (a.has("--json")) {
        JsonWriter j;
        j.beginObject();
        j.key("file").value(file);
        j.key("hit").value(hit.has_value());
        if (hit) {
            const Index3 g = p.grid.frame().toGlobal(hit->voxel);
            j.key("voxel").beginArray().value(hit->voxel.x).value(hit->voxel.y).value(hit->voxel.z).endArray();
            j.key("voxel_global").beginArray().value(g.x).value(g.y).value(g.z).endArray();
            j.key("normal").beginArray().value(hit->normal.x).value(hit->normal.y).value(hit->normal.z).endArray();
            j.key("distance").value(hit->distance);
            j.key("point").beginArray().value(hit->point.x).value(hit->point.y).value(hit->point.z).endArray();
        }
        j.endObject();
        std::cout << j.str() << "\n";
        return 0;
    }
    if (!hit) {
        std::cout << "no hit\n";
        return 0;
    }
    std::cout.precision(15);
    std::cout << "hit voxel " << hit->voxel.x << " " << hit->voxel.y << " " << hit->voxel.z << "\n"
              << "  normal    " << hit->normal.x << " " << hit->normal.y << " " << hit->normal.z
              << (hit->distance == 0.0 ? " (the origin is inside the voxel)" : "") << "\n"
              << "  distance  " << hit->distance << " m\n"
              << "  point     " << hit->point.x << " " << hit->point.y << " " << hit->point.z << " m\n";
    return 0;
}

} // namespace voxtree::cli
