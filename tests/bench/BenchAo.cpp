// voxtree-bench-ao: the speed/accuracy trade of the three ambient occlusion
// modes (voxtree/AmbientOcclusion.h). Not a CTest test; run it by hand, or
// through tests/bench/run-ao-trade.sh (table and plot in tests/bench/results/):
//   voxtree-bench-ao [--project FILE.vxt | --mesh FILE.obj | --resolution N] [--reference K]
//                    [--distance D] [--threads T] [--repetitions N] [--rays LIST] [--cones LIST] [--csv]
//                    [--reference-cache FILE]
// It prints one Markdown table (or CSV with --csv): per mode and parameter,
// the wall seconds and the CPU seconds (all threads) of a full computation
// with T threads (median of N runs, default 1; points slower than 20 s run
// once), the faces, the mean value
// and the mean absolute error against the rays mode with K = --reference
// (default 1024) rays, which is computed first (once). The rays rows use
// another seed than the reference, so the row K = reference shows the
// reference's own noise. --reference-cache FILE reads the reference's values
// from FILE when it holds as many as the scene has faces (it is not checked
// otherwise: one file per scene and settings), else computes and writes them.
//
// Scene: a project file's voxels (e.g. the bunny:
//   voxtree voxelize resources/meshes/bunny.obj -o bunny512.vxt --resolution 512 --mode solid
// ), a mesh voxelized in solid mode at --resolution N, or without either a
// bumpy blob, r(theta, phi) = 0.35 N (1 + 0.12 sin 5 theta sin 4 phi),
// resting on a floor slab of the grid's width, voxelised at resolution N
// (voxel centres inside the surface are solid).
#include "TradeSupport.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/MeshImporter.h>
#include <voxtree/Octree.h>
#include <voxtree/ProjectFile.h>
#include <voxtree/Voxelizer.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

using namespace voxtree;

namespace {

using voxtree::bench::median;
using voxtree::bench::parseList;
using voxtree::bench::processCpuSeconds;

Octree blob(int resolution)
{
    int levels = 1;
    while ((std::int64_t{1} << levels) < resolution)
        ++levels;
    Octree t(levels);
    const double n = resolution, r0 = 0.35 * n, cx = 0.5 * n, cy = 0.05 * n + r0, cz = 0.5 * n;
    const auto inside = [&](double x, double y, double z) {
        const double dx = x - cx, dy = y - cy, dz = z - cz, r = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (r == 0)
            return true;
        const double theta = std::acos(dy / r), phi = std::atan2(dz, dx);
        return r < r0 * (1.0 + 0.12 * std::sin(5 * theta) * std::sin(4 * phi));
    };
    Octree::Cursor c;
    for (int z = 0; z < resolution; ++z)
        for (int y = 0; y < resolution; ++y)
            for (int x = 0; x < resolution; ++x)
                if (inside(x + 0.5, y + 0.5, z + 0.5))
                    t.setSolid(c, x, y, z, true);
    t.fillBox({{0, 0, 0}, {resolution - 1, std::int64_t(0.05 * n) - 1, resolution - 1}});
    return t;
}

struct Timing {
    double wall, cpu;
};

/// Wall seconds, and CPU seconds of all threads (steadier on a busy machine).
Timing timed(const auto& f)
{
    const auto a = std::chrono::steady_clock::now();
    const double c = processCpuSeconds();
    f();
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count(), processCpuSeconds() - c};
}

/// Points slower than this are run once whatever --repetitions says.
constexpr double kRepeatBelowSeconds = 20.0;

} // namespace

int main(int argc, char** argv)
{
    int resolution = 256, reference = 1024, repetitions = 1;
    std::string project, mesh, referenceCache;
    double distance = 32;
    unsigned threads = 0;
    bool csv = false;
    std::vector<int> rayCounts = {1, 4, 16, 64, 256}, coneCounts = {1, 3, 6, 9, 16, 32};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--csv") {
            csv = true;
            continue;
        }
        if (i + 1 >= argc)
            break;
        if (a == "--project")
            project = argv[i + 1];
        else if (a == "--reference-cache")
            referenceCache = argv[i + 1];
        else if (a == "--mesh")
            mesh = argv[i + 1];
        else if (a == "--repetitions")
            repetitions = std::max(1, std::atoi(argv[i + 1]));
        else if (a == "--rays")
            rayCounts = parseList(argv[i + 1]);
        else if (a == "--cones")
            coneCounts = parseList(argv[i + 1]);
        else if (a == "--resolution")
            resolution = std::atoi(argv[i + 1]);
        else if (a == "--reference")
            reference = std::atoi(argv[i + 1]);
        else if (a == "--distance")
            distance = std::atof(argv[i + 1]);
        else if (a == "--threads")
            threads = unsigned(std::atoi(argv[i + 1]));
        ++i;
    }
    std::string scene;
    Octree tree(1);
    if (!project.empty()) {
        tree = ProjectFile::load(project).grid.tree();
        scene = project;
    } else if (!mesh.empty()) {
        Voxelizer::Options o;
        o.mode = Voxelizer::Mode::Solid;
        o.resolution = resolution;
        tree = Voxelizer::voxelize(MeshImporter::read(mesh), o).grid.tree();
        scene = mesh + " (solid, resolution " + std::to_string(resolution) + ")";
    } else {
        tree = blob(resolution);
        scene = "blob at " + std::to_string(resolution) + "^3";
    }
    std::printf("%s%s: %llu solid voxels, D = %g voxels, threads %u (0 = all), median of %d run(s)\n%s",
                csv ? "# " : "", scene.c_str(), static_cast<unsigned long long>(tree.solidVoxelCount()), distance,
                threads, repetitions, csv ? "" : "\n");

    AoSettings s;
    s.distance = distance;
    s.threads = threads;
    s.mode = AoMode::Rays;
    s.rays = reference;
    AmbientOcclusion ref(s);
    std::vector<float> refValues;
    Timing refTime{0, 0};
    if (!referenceCache.empty()) {
        AoSettings skySettings = s;
        skySettings.mode = AoMode::Sky;
        AmbientOcclusion faces(skySettings);
        faces.compute(tree);
        if (FILE* f = std::fopen(referenceCache.c_str(), "rb")) {
            refValues.resize(faces.faceCount() + 1);
            refValues.resize(std::fread(refValues.data(), sizeof(float), refValues.size(), f));
            std::fclose(f);
        }
        if (refValues.size() != faces.faceCount())
            refValues.clear();
    }
    if (refValues.empty()) {
        refTime = timed([&] { ref.compute(tree); });
        for (const AmbientOcclusion::Face& f : ref.faces())
            refValues.push_back(f.value);
        if (!referenceCache.empty())
            if (FILE* f = std::fopen(referenceCache.c_str(), "wb")) {
                std::fwrite(refValues.data(), sizeof(float), refValues.size(), f);
                std::fclose(f);
            }
    }
    double refMean = 0;
    for (float v : refValues)
        refMean += v;
    refMean /= double(std::max<std::size_t>(1, refValues.size()));

    if (csv)
        std::printf("# reference: rays K=%d seed 1, %.3f s wall, %.3f s CPU\n"
                    "mode,parameter,wall,wall_min,wall_max,cpu,faces,mean,mae\n",
                    reference, refTime.wall, refTime.cpu);
    else
        std::printf("| mode | parameter | wall s | CPU s | faces | mean | MAE vs rays K=%d |\n"
                    "|---|---|---|---|---|---|---|\n"
                    "| rays | K=%d (reference) | %.3f | %.3f | %zu | %.4f | 0 |\n",
                    reference, reference, refTime.wall, refTime.cpu, refValues.size(), refMean);
    std::fflush(stdout);
    const auto row = [&](const AoSettings& settings, const std::string& param) {
        AmbientOcclusion ao(settings);
        std::vector<double> wall, cpu;
        for (int k = 0; k < repetitions; ++k) {
            if (k > 0 && wall[0] > kRepeatBelowSeconds)
                break; // slow points are run once: their noise is small beside their time
            const Timing time = timed([&] { ao.compute(tree); });
            wall.push_back(time.wall);
            cpu.push_back(time.cpu);
        }
        double mae = 0;
        for (std::size_t i = 0; i < ao.faceCount(); ++i)
            mae += std::abs(double(ao.faces()[i].value) - double(refValues[i]));
        mae /= double(std::max<std::size_t>(1, ao.faceCount()));
        if (csv)
            std::printf("%s,%s,%.6f,%.6f,%.6f,%.6f,%zu,%.6f,%.6f\n", modeName(settings.mode), param.c_str(),
                        median(wall), *std::min_element(wall.begin(), wall.end()),
                        *std::max_element(wall.begin(), wall.end()), median(cpu), ao.faceCount(), ao.meanValue(), mae);
        else
            std::printf("| %s | %s | %.3f | %.3f | %zu | %.4f | %.4f |\n", modeName(settings.mode), param.c_str(),
                        median(wall), median(cpu), ao.faceCount(), ao.meanValue(), mae);
        std::fflush(stdout);
    };
    AoSettings sky = s;
    sky.mode = AoMode::Sky;
    row(sky, "up +Y");
    for (int c : coneCounts) {
        AoSettings cones = s;
        cones.mode = AoMode::Cones;
        cones.cones = c;
        row(cones, "C=" + std::to_string(c));
    }
    for (int k : rayCounts) {
        if (k > reference)
            break;
        AoSettings rays = s;
        rays.rays = k;
        rays.seed = 2; // independent of the reference's samples
        row(rays, "K=" + std::to_string(k));
    }
    return 0;
}
