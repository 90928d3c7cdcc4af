// voxtree-bench-ao: the speed/accuracy trade of the three ambient occlusion
// modes (voxtree/AmbientOcclusion.h). Not a CTest test; run it by hand:
//   voxtree-bench-ao [--project FILE.vxt | --resolution N] [--reference K] [--distance D] [--threads T]
// It prints one Markdown table: per mode and parameter, the wall seconds and
// the CPU seconds (all threads) of a full computation with T threads, the
// faces, the mean value and the mean absolute error against the rays mode
// with K = --reference (default 1024) rays, which is computed first.
//
// Scene: a project file's voxels (e.g. the bunny:
//   voxtree voxelize resources/meshes/bunny.obj -o bunny512.vxt --resolution 512 --mode solid
// ), or without --project a bumpy blob, r(theta, phi) = 0.35 N (1 + 0.12
// sin 5 theta sin 4 phi), resting on a floor slab of the grid's width,
// voxelised at resolution N (voxel centres inside the surface are solid).
#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Octree.h>
#include <voxtree/ProjectFile.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <numbers>
#include <string>
#include <vector>

using namespace voxtree;

namespace {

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

double processCpuSeconds()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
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

} // namespace

int main(int argc, char** argv)
{
    int resolution = 256, reference = 1024;
    std::string project;
    double distance = 32;
    unsigned threads = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--project")
            project = argv[i + 1];
        else if (a == "--resolution")
            resolution = std::atoi(argv[i + 1]);
        else if (a == "--reference")
            reference = std::atoi(argv[i + 1]);
        else if (a == "--distance")
            distance = std::atof(argv[i + 1]);
        else if (a == "--threads")
            threads = unsigned(std::atoi(argv[i + 1]));
    }
    const Octree tree = project.empty() ? blob(resolution) : ProjectFile::load(project).grid.tree();
    std::printf("%s: %llu solid voxels, D = %g voxels, threads %u (0 = all)\n\n",
                project.empty() ? ("blob at " + std::to_string(resolution) + "^3").c_str() : project.c_str(),
                static_cast<unsigned long long>(tree.solidVoxelCount()), distance, threads);

    AoSettings s;
    s.distance = distance;
    s.threads = threads;
    s.mode = AoMode::Rays;
    s.rays = reference;
    AmbientOcclusion ref(s);
    const Timing refTime = timed([&] { ref.compute(tree); });

    std::printf("| mode | parameter | wall s | CPU s | faces | mean | MAE vs rays K=%d |\n"
                "|---|---|---|---|---|---|---|\n",
                reference);
    std::printf("| rays | K=%d (reference) | %.3f | %.3f | %zu | %.4f | 0 |\n", reference, refTime.wall, refTime.cpu,
                ref.faceCount(), ref.meanValue());
    const auto row = [&](const AoSettings& settings, const std::string& param) {
        AmbientOcclusion ao(settings);
        const Timing time = timed([&] { ao.compute(tree); });
        double mae = 0;
        for (std::size_t i = 0; i < ao.faceCount(); ++i)
            mae += std::abs(double(ao.faces()[i].value) - double(ref.faces()[i].value));
        mae /= double(std::max<std::size_t>(1, ao.faceCount()));
        std::printf("| %s | %s | %.3f | %.3f | %zu | %.4f | %.4f |\n", modeName(settings.mode), param.c_str(),
                    time.wall, time.cpu, ao.faceCount(), ao.meanValue(), mae);
        std::fflush(stdout);
    };
    AoSettings sky = s;
    sky.mode = AoMode::Sky;
    row(sky, "up +Y");
    for (int c : {1, 3, 6, 9, 16, 32}) {
        AoSettings cones = s;
        cones.mode = AoMode::Cones;
        cones.cones = c;
        row(cones, "C=" + std::to_string(c));
    }
    for (int k : {1, 4, 16, 64, 256}) {
        if (k >= reference)
            break;
        AoSettings rays = s;
        rays.rays = k;
        rays.seed = 2; // independent of the reference's samples
        row(rays, "K=" + std::to_string(k));
    }
    return 0;
}
