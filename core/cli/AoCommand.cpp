// ao: ambient occlusion of every exposed face of a project's voxels, by one
// of the three modes of voxtree/AmbientOcclusion.h, with its timing.
#include "Arguments.h"
#include "Command.h"
#include "JsonWriter.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>

namespace voxtree::cli {

int runAo(const std::vector<std::string>& args)
{
    const Arguments a("ao", args,
                      {{"--mode", 1},
                       {"--rays", 1},
                       {"--cones", 1},
                       {"--distance", 1},
                       {"--seed", 1},
                       {"--threads", 1},
                       {"-o", 1},
                       {"--json", 0}});
    a.expectPositional(1, "FILE.vxt");
    AoSettings s;
    if (a.has("--mode")) {
        try {
            s.mode = modeFromName(a.option("--mode"));
        } catch (const Error& e) {
            throw Error(e.kind(), std::string("ao: --mode: ") + e.what());
        }
    }
    const auto intOption = [&](const char* name, std::int64_t lo, std::int64_t hi) {
        const std::int64_t v = a.toInt(a.option(name), name);
        if (v < lo || v > hi)
            throw Error(Error::Kind::InvalidArgument, std::string("ao: ") + name + " must be between " +
                                                          std::to_string(lo) + " and " + std::to_string(hi));
        return v;
    };
    if (a.has("--rays"))
        s.rays = int(intOption("--rays", 1, AoSettings::kMaxRays));
    if (a.has("--cones"))
        s.cones = int(intOption("--cones", 1, AoSettings::kMaxCones));
    if (a.has("--threads"))
        s.threads = unsigned(intOption("--threads", 0, 1024));
    if (a.has("--seed"))
        s.seed = std::uint64_t(intOption("--seed", 0, std::numeric_limits<std::int64_t>::max()));
    if (a.has("--distance")) {
        s.distance = a.toDouble(a.option("--distance"), "--distance");
        if (!(s.distance > 0))
            throw Error(Error::Kind::InvalidArgument, "ao: --distance must be positive (voxels)");
    }
    if (a.has("-o"))
        throw Error(Error::Kind::InvalidArgument,
                    "ao: -o needs the project file's ambient occlusion section (AOCC), which this build cannot "
                    "write yet; run without -o to compute and report the values");
    const std::string& file = a.positional()[0];
    const Project p = ProjectFile::load(file);
    AmbientOcclusion ao(s);
    const auto start = std::chrono::steady_clock::now();
    ao.compute(p.grid.tree());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (a.has("--json")) {
        JsonWriter j;
        j.beginObject();
        j.key("file").value(file);
        j.key("mode").value(modeName(s.mode));
        j.key("faces").value(std::uint64_t(ao.faceCount()));
        j.key("seconds").value(seconds);
        j.key("mean_ao").value(ao.meanValue());
        j.key("distance").value(s.distance);
        if (s.mode == AoMode::Rays) {
            j.key("rays").value(s.rays);
            j.key("seed").value(std::uint64_t(s.seed));
        }
        if (s.mode == AoMode::Cones)
            j.key("cones").value(s.cones);
        j.endObject();
        std::cout << j.str() << "\n";
        return 0;
    }
    std::cout << file << ": ambient occlusion, mode " << modeName(s.mode);
    if (s.mode == AoMode::Rays)
        std::cout << " (" << s.rays << " rays, seed " << s.seed << ")";
    if (s.mode == AoMode::Cones)
        std::cout << " (" << s.cones << " cones)";
    std::cout << ", distance " << s.distance << " voxels\n"
              << "  exposed faces " << ao.faceCount() << "\n"
              << "  mean value    " << ao.meanValue() << "\n"
              << "  seconds       " << seconds << "\n";
    return 0;
}

} // namespace voxtree::cli
