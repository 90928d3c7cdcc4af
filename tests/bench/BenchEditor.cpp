// The editor's geometry costs (issue 5), never run by CTest:
// - full geometry build of the bunny voxelized at resolution 512: the
//   exposed faces of every chunk (ChunkMesher alone), and the whole
//   VoxelScene::rebuildAll (faces + VTK polydata and actors, no GPU time);
// - the scene update after one paint click in that scene (1M+ solid
//   voxels): the edit through Document::apply, then VoxelScene::update of
//   the touched chunks (excluding GPU time), and separately the cost the
//   next pick pays for the ray caster's snapshot of the edited tree;
// - the AO update after that click, the GUI thread's part and the worker's;
// - with AO shown, a sphere stroke step's immediate scene update.
// Counters: solid voxels, faces, triangles drawn per solid voxel.
//
// Needs a QApplication for the VtkView the scene lives in; nothing is shown
// or rendered (QT_QPA_PLATFORM defaults to offscreen here).
#include <Brush.h>
#include <ChunkMesher.h>
#include <Document.h>
#include <VoxelScene.h>
#include <VtkView.h>

#include <voxtree/MeshImporter.h>
#include <voxtree/Voxelizer.h>

#include <benchmark/benchmark.h>

#include <QApplication>

#include <chrono>
#include <cstdlib>
#include <memory>

using namespace voxtree;
using namespace voxtree::editor;

namespace {

const VoxelGrid& bunnyGrid(int resolution)
{
    static std::map<int, std::unique_ptr<VoxelGrid>> grids;
    auto& g = grids[resolution];
    if (!g) {
        Voxelizer::Options o;
        o.resolution = resolution;
        g = std::make_unique<VoxelGrid>(Voxelizer::voxelize(MeshImporter::read(VOXTREE_BUNNY_OBJ), o).grid);
    }
    return *g;
}

/// The document holds the bunny at `resolution`, as if opened.
void openBunny(Document& document, int resolution)
{
    Project project;
    project.grid = bunnyGrid(resolution);
    document.replace(std::move(project), QString(), QStringLiteral("bench"));
}

std::vector<Index3> chunksOf(const Octree& tree)
{
    std::vector<Index3> chunks;
    tree.forEachNode(ChunkMesher::kChunkLevel,
                     [&](const Octree::Node& n) { chunks.push_back(ChunkMesher::chunkOf(n.bounds.min)); });
    return chunks;
}

void setCounters(benchmark::State& state, const Octree& tree, std::uint64_t faces, std::uint64_t triangles)
{
    state.counters["solid_voxels"] = double(tree.solidVoxelCount());
    state.counters["faces"] = double(faces);
    state.counters["triangles_per_voxel"] = double(triangles) / double(tree.solidVoxelCount());
}

/// A solid voxel with an empty voxel above it, near the middle of the model:
/// where a paint click on a top face adds its voxel.
/// openBunny, with the AO computed (as View > AO Shading leaves it).
void openBunnyWithAo(Document& document, int resolution)
{
    openBunny(document, resolution);
    AmbientOcclusion ao;
    ao.compute(document.tree());
    document.setAo(std::move(ao));
}

Index3 paintTarget(const Octree& tree)
{
    const std::int64_t n = tree.size();
    for (std::int64_t y = n - 2; y >= 0; --y)
        if (tree.isSolid(n / 2, y, n / 4 + n / 8) && !tree.isSolid(n / 2, y + 1, n / 4 + n / 8))
            return {n / 2, y + 1, n / 4 + n / 8};
    return {n / 2, 0, n / 2};
}

void BM_ChunkMesherFullBuild(benchmark::State& state)
{
    const VoxelGrid& grid = bunnyGrid(int(state.range(0)));
    const std::vector<Index3> chunks = chunksOf(grid.tree());
    std::uint64_t faces = 0, triangles = 0;
    for (auto _ : state) {
        faces = triangles = 0;
        Octree::Cursor cursor;
        for (const Index3& c : chunks) {
            const ChunkMesh mesh = ChunkMesher::build(grid.tree(), cursor, c);
            faces += mesh.faceCount();
            triangles += mesh.triangleCount();
        }
        benchmark::DoNotOptimize(faces);
    }
    setCounters(state, grid.tree(), faces, triangles);
    state.counters["chunks"] = double(chunks.size());
}

void BM_SceneRebuildAll(benchmark::State& state)
{
    const VoxelGrid& grid = bunnyGrid(int(state.range(0)));
    VtkView view;
    VoxelScene scene(view);
    for (auto _ : state)
        scene.rebuildAll(grid);
    setCounters(state, grid.tree(), scene.faceCount(), scene.triangleCount());
    state.counters["chunks"] = double(scene.chunkCount());
}

/// One paint click and its undo per two iterations: Document::apply (the
/// octree edit) and VoxelScene::update (the touched chunks' faces and VTK
/// polydata), as MainWindow runs them.
void BM_PaintClickUpdate(benchmark::State& state)
{
    Document document;
    openBunny(document, int(state.range(0)));
    VtkView view;
    VoxelScene scene(view);
    scene.rebuildAll(document.grid());
    QObject::connect(&document, &Document::voxelsChanged,
                     [&](const std::vector<Index3>& voxels) { scene.update(document.grid(), voxels); });
    const Index3 v = paintTarget(document.tree());
    bool solid = true;
    std::size_t rebuilt = 0;
    for (auto _ : state) {
        const VoxelChange change{v, solid};
        document.apply({&change, 1});
        rebuilt += scene.lastRebuiltChunks();
        solid = !solid;
    }
    setCounters(state, document.tree(), scene.faceCount(), scene.triangleCount());
    state.counters["chunks_per_click"] = double(rebuilt) / double(state.iterations());
}

/// The first pick after an edit: Document::pick rebuilds the ray caster's
/// snapshot of the edited tree (what a hover or the next stroke step pays).
void BM_PickAfterEdit(benchmark::State& state)
{
    Document document;
    openBunny(document, int(state.range(0)));
    const Index3 v = paintTarget(document.tree());
    const GridFrame& frame = document.grid().frame();
    const glm::dvec3 target = frame.voxelCentre(v);
    const glm::dvec3 eye = target + glm::dvec3(0.0, 10.0, 0.0);
    bool solid = true;
    for (auto _ : state) {
        state.PauseTiming();
        const VoxelChange change{v, solid};
        document.apply({&change, 1});
        solid = !solid;
        state.ResumeTiming();
        benchmark::DoNotOptimize(document.pick(eye, glm::dvec3(0.0, -1.0, 0.0)));
    }
    state.counters["solid_voxels"] = double(document.tree().solidVoxelCount());
}

/// The AO update after one paint click with View > AO Shading on (cones,
/// default settings), split as AoShading runs it: the GUI thread copies
/// the tree and later applies the Update and rebuilds the chunks near the
/// click (`gui_ms`); the worker thread computes it (`worker_ms`, what the
/// window no longer waits for). The time per iteration is the sum.
void BM_AoUpdateAfterClick(benchmark::State& state)
{
    Document document;
    openBunnyWithAo(document, int(state.range(0)));
    VtkView view;
    VoxelScene scene(view);
    scene.rebuildAll(document.grid(), &*document.ao());
    const Index3 v = paintTarget(document.tree());
    bool solid = true;
    double copying = 0.0, worker = 0.0, applying = 0.0, rebuilding = 0.0;
    using Clock = std::chrono::steady_clock;
    const auto ms = [](Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); };
    for (auto _ : state) {
        state.PauseTiming();
        const VoxelChange change{v, solid};
        document.apply({&change, 1});
        scene.update(document.grid(), std::span<const Index3>(&v, 1), &*document.ao());
        solid = !solid;
        const std::vector<Box> boxes{{v, v}};
        state.ResumeTiming();
        const auto t0 = Clock::now();
        const Octree copy = document.tree();
        const auto t1 = Clock::now();
        AmbientOcclusion::Update u =
            AmbientOcclusion::recompute(document.ao()->settings(), document.ao()->levels(), copy, boxes);
        const auto t2 = Clock::now();
        document.applyAoUpdate(std::move(u));
        const auto t3 = Clock::now();
        scene.updateNear(document.grid(), boxes, document.ao()->influenceRadius(), &*document.ao());
        const auto t4 = Clock::now();
        copying += ms(t1 - t0);
        worker += ms(t2 - t1);
        applying += ms(t3 - t2);
        rebuilding += ms(t4 - t3);
    }
    const double n = double(state.iterations());
    state.counters["gui_ms"] = (copying + applying + rebuilding) / n;
    state.counters["copy_ms"] = copying / n;
    state.counters["apply_ms"] = applying / n;
    state.counters["chunks_ms"] = rebuilding / n;
    state.counters["worker_ms"] = worker / n;
    state.counters["faces"] = double(document.ao()->faceCount());
}

/// With View > AO Shading on, the GUI thread's response to one stroke step
/// of a sphere brush of radius range(1) (its faces unknown to the AO until
/// the update lands, so drawn with borrowed values): Document::apply and
/// VoxelScene::update of the touched chunks; the undo, untimed, between.
void BM_StrokeWithAoShown(benchmark::State& state)
{
    Document document;
    openBunnyWithAo(document, int(state.range(0)));
    VtkView view;
    VoxelScene scene(view);
    scene.rebuildAll(document.grid(), &*document.ao());
    Brush brush;
    brush.radius = int(state.range(1));
    brush.shape = BrushShape::Sphere;
    std::vector<VoxelChange> paint, undo;
    for (const Index3& v : brush.footprint(document.tree(), paintTarget(document.tree())))
        if (!document.tree().isSolid(v.x, v.y, v.z)) {
            paint.push_back({v, true});
            undo.push_back({v, false});
        }
    std::vector<Index3> touched;
    for (const VoxelChange& c : paint)
        touched.push_back(c.voxel);
    for (auto _ : state) {
        document.apply(paint);
        scene.update(document.grid(), touched, &*document.ao());
        state.PauseTiming();
        document.apply(undo);
        scene.update(document.grid(), touched, &*document.ao());
        state.ResumeTiming();
    }
    setCounters(state, document.tree(), scene.faceCount(), scene.triangleCount());
    state.counters["painted"] = double(paint.size());
}

} // namespace

BENCHMARK(BM_ChunkMesherFullBuild)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SceneRebuildAll)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PaintClickUpdate)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AoUpdateAfterClick)->Arg(256)->Arg(512)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StrokeWithAoShown)->Args({512, 8})->Args({512, 32})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PickAfterEdit)->Arg(512)->Arg(1024)->Unit(benchmark::kMillisecond);

int main(int argc, char** argv)
{
    if (!std::getenv("QT_QPA_PLATFORM"))
        setenv("QT_QPA_PLATFORM", "offscreen", 0);
    QApplication app(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv))
        return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
