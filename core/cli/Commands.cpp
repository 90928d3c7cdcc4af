#include "Command.h"

namespace voxtree::cli {

const std::vector<Command>& commands()
{
    static const std::vector<Command> table = {
        {"info",
         "info FILE.vxt [--json]\n"
         "      describe a project: frame, voxel count, nodes per level, bytes, stored ambient occlusion",
         runInfo},
        {"new",
         "new --levels N --voxel-size S [--origin X Y Z] -o FILE.vxt [--force] [--json]\n"
         "      create an empty project; the origin (metres) is snapped down to the grid",
         runNew},
        {"fill-box",
         "fill-box X0 Y0 Z0 X1 Y1 Z1 FILE.vxt [--json]\n"
         "      make every voxel of the box solid (voxel indices, corners inclusive)",
         runFillBox},
        {"clear-box", "clear-box X0 Y0 Z0 X1 Y1 Z1 FILE.vxt [--json]\n      empty every voxel of the box", runClearBox},
        {"voxelize",
         "voxelize MESH... -o OUT.vxt (--voxel-size S | --resolution N) [--mode conservative|thin|solid]\n"
         "         [--threads T] [--max-memory-mb M] [--force] [--json]\n"
         "      voxelize OBJ/OFF/STL/PLY/OM meshes into a new project (resolution: voxels across the\n"
         "      longest side; the frame is world-aligned; M = 0 lifts the 4096 MiB memory budget)",
         runVoxelize},
        {"raycast",
         "raycast FILE.vxt OX OY OZ DX DY DZ [--max-distance D] [--json]\n"
         "      the first solid voxel along a ray (origin, direction and distance in metres): its local\n"
         "      index, the outward normal of the face entered (0 0 0 from inside), distance and point",
         runRaycast},
        {"ao",
         "ao FILE.vxt [--mode sky|rays|cones] [--rays K] [--cones C] [--distance D] [--seed S]\n"
         "         [--threads T] [-o OUT.vxt [--force]] [--json]\n"
         "      ambient occlusion of every exposed voxel face (D in voxels, default 32; K 64; C 6;\n"
         "      mode cones); reports faces, mode, seconds and the mean value; with -o, writes the\n"
         "      project with the values stored (OUT may be FILE; fill-box and clear-box keep them current)",
         runAo},
    };
    return table;
}

} // namespace voxtree::cli
