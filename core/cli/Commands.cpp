#include "Command.h"

namespace voxtree::cli {

const std::vector<Command>& commands()
{
    static const std::vector<Command> table = {
        {"info", "info FILE.vxt [--json]\n      describe a project: frame, voxel count, nodes per level, bytes",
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
    };
    return table;
}

} // namespace voxtree::cli
