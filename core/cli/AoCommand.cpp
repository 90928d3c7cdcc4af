// ao: ambient occlusion of every exposed face of a project's voxels, by one
// of the three modes of voxtree/AmbientOcclusion.h, with its timing; with
// -o, the project is written (atomically) with the values in its AOCC section.
#include "Arguments.h"
#include "Command.h"
#include "JsonWriter.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Error.h>
#include <voxtree/ProjectFile.h>

#include <chrono>
#include <cmath>
#include <filesystem>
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
                       {"--force", 0},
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
    try {
        s.validate();
    } catch (const Error& e) {
        throw Error(e.kind(), std::string("ao: ") + e.what());
    }
    const std::string& file = a.positional()[0];
    const std::string out = a.has("-o") ? a.option("-o") : std::string();
    if (!out.empty() && !a.has("--force")) {
        // Writing back over the input is an update; any other existing file needs --force.
        std::error_code ec;
        if (std::filesystem::exists(out, ec) && !std::filesystem::equivalent(out, file, ec))
            throw Error(Error::Kind::InvalidArgument, "ao: '" + out + "' already exists; pass --force to replace it");
    }
    Project p = ProjectFile::load(file);
    p.ao.emplace(s);
    AmbientOcclusion& ao = *p.ao;
    const auto start = std::chrono::steady_clock::now();
    ao.compute(p.grid.tree());
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!out.empty())
        ProjectFile::save(out, p);
    if (a.has("--json")) {
        JsonWriter j;
        j.beginObject();
        j.key("file").value(file);
        if (!out.empty())
            j.key("output").value(out);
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
    if (!out.empty())
        std::cout << "  written to    " << out << "\n";
    return 0;
}

} // namespace voxtree::cli
