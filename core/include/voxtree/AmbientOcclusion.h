#pragma once
// Ambient occlusion of every exposed voxel face (a face whose neighbour
// voxel is empty; outside the grid counts as empty), kept beside the octree
// and saved with the project.
//
// A value is in [0, 1]: 1 = nothing occludes the face, 0 = fully occluded.
// Everything is in the grid's local voxel units (the frame is axis-aligned,
// so directions are the same in the world); D = AoSettings::distance.
// Three ways to compute it, from cheapest to reference:
// - Sky: one ray along `up` from the centre of the face's empty neighbour
//   voxel (so side faces are treated alike): 1 when it travels D voxels
//   without entering a solid voxel, else 0. The original blog's method.
// - Rays: K cosine-weighted rays over the face's hemisphere from the face's
//   centre, the fraction that travel D voxels without a hit; an unbiased
//   estimate of (1/pi) * integral of visibility * cos(theta), with standard
//   error sqrt(a (1 - a) / K) or less (the samples are stratified in
//   cos^2 theta). With a large K this is the reference.
// - Cones: exact near, cones far. Near field: the face's centre against the
//   solid voxels within 4 voxels (a box 4 voxels deep in front of the face,
//   4.5 to each side of its centre), along 256 fixed directions (a Fibonacci
//   spiral on Malley's disk: r^2 = (i + 1/2) / 256, phi = i times the golden
//   angle; each 1/256 of the cosine-weighted hemisphere): exactly what 256
//   rays of length D would see inside the box (a fixed stencil of direction
//   masks per voxel offset, OR-ed over the solid ones). Far field: each of
//   C cones of equal cosine-weighted measure (the same spiral with C points)
//   owns the directions nearest its axis; a cone they all leave open
//   marches from the box's edge to D through the tree's levels as a mip
//   chain: a sample at distance t reads the solid fraction of the node whose
//   size matches the cone's width there (OctreeSnapshot::density), moved to
//   the first node wholly in front of the face's plane (what is behind the
//   face can never occlude it, so a flat floor is exactly 1), and opacity
//   accumulates front to back. A partly blocked cone's open directions count
//   as open (its far samples would see the near surface again). The value is
//   the open directions' share, each cone's weighted by its transmittance.
//   With D <= 4 it equals those 256 rays exactly; beyond, approximate.
// Determinism: every face's value depends only on the voxels, the settings
// and the face (rays draw from a generator seeded by the seed and the face),
// never on threads or on the order of computation; so update() after edits
// equals compute(), bit for bit.
// Thread safety: compute() and update() use AoSettings::threads threads
// internally; the object itself must not be used concurrently with them.
// recompute() touches no object: it may run on one thread while another
// reads (or apply()s to) the values.

#include <voxtree/Coord.h>
#include <voxtree/Progress.h>

#include <glm/vec3.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace voxtree {

class Octree;
class OctreeSnapshot;

enum class AoMode : std::uint8_t { Sky = 0, Rays = 1, Cones = 2 };

struct AoSettings {
    static constexpr int kMaxRays = 65536;
    static constexpr int kMaxCones = 256;

    AoMode mode = AoMode::Cones;
    int rays = 64;                ///< K (Rays mode), 1..kMaxRays
    int cones = 3;                ///< C (Cones mode), 1..kMaxCones: far-field cones
    double distance = 32.0;       ///< D in voxels, > 0; +infinity = to the grid's edge
    glm::dvec3 up{0.0, 1.0, 0.0}; ///< Sky mode's direction, nonzero and finite
    std::uint64_t seed = 1;       ///< Rays mode's generator seed
    unsigned threads = 0;         ///< 0 = all cores

    /// @throw Error(InvalidArgument) naming the first bad field.
    void validate() const;
    friend bool operator==(const AoSettings&, const AoSettings&) = default;
};

/// "sky", "rays" or "cones"; modeFromName throws Error(InvalidArgument) otherwise.
const char* modeName(AoMode mode);
AoMode modeFromName(const std::string& name);

class AmbientOcclusion {
public:
    /// Face index: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z (outward normals).
    static constexpr int kFaces = 6;
    static glm::ivec3 faceNormal(int face);

    /// One exposed face and its value. Faces are kept sorted by
    /// (Morton key of the voxel, face): the canonical order, which the
    /// project section relies on.
    struct Face {
        std::uint64_t key = 0; ///< mortonKey of the voxel's local index
        std::uint8_t face = 0;
        float value = 1.0f;

        Index3 voxel() const;
        friend bool operator==(const Face&, const Face&) = default;
    };

    /// @throw Error(InvalidArgument) for bad settings.
    explicit AmbientOcclusion(const AoSettings& settings = {});

    const AoSettings& settings() const { return mSettings; }
    /// Levels of the tree the values belong to (0 before the first compute).
    int levels() const { return mLevels; }

    /// Recomputes every exposed face of `tree`.
    /// @throw Error(Cancelled) when `progress` returns false; the values
    /// are then as they were.
    void compute(const Octree& tree, const ProgressFn& progress = {});
    /// After edits to `tree` confined to the `edited` boxes (local indices,
    /// inclusive corners) since the values were last computed for it,
    /// recomputes only the faces within influenceRadius() of them; the
    /// result equals compute(tree). Boxes may overlap or reach outside the
    /// grid (they are clipped).
    /// @throw Error(InvalidArgument) when the values were computed for a
    /// tree of other levels; Error(Cancelled) as compute().
    void update(const Octree& tree, std::span<const Box> edited, const ProgressFn& progress = {});

    /// update() in two halves, for callers that compute on a worker thread
    /// while the values stay readable (the editor): recompute() reads only
    /// the settings, the levels and the tree, never the values; apply()
    /// splices its faces in. a.update(t, e) equals
    /// a.apply(recompute(a.settings(), a.levels(), t, e)) bit for bit, and
    /// so does a chain: an Update for the edits up to some tree, applied,
    /// then one for the edits after it, gives compute() of the last tree.
    struct Update {
        AoSettings settings;
        int levels = 0;          ///< the tree's
        bool whole = false;      ///< every face recomputed (nothing computed before, or D infinite)
        std::vector<Box> region; ///< faces of voxels in these boxes were recomputed (when not whole)
        Box hull;                ///< the region's bounding box
        std::vector<Face> faces; ///< the region's exposed faces with their values, in the canonical order
    };
    /// `levels` is that of the values the update is for (levels(); 0 when
    /// never computed: the update is then whole).
    /// @throw Error(InvalidArgument) for bad settings, or when `levels` is
    /// not 0 and not the tree's; Error(Cancelled) when `progress` returns
    /// false.
    static Update recompute(const AoSettings& settings, int levels, const Octree& tree, std::span<const Box> edited,
                            const ProgressFn& progress = {});
    /// @throw Error(InvalidArgument) when `update` was computed with other
    /// settings, for values of other levels, or is a partial update of
    /// values never computed; the values are then as they were.
    void apply(Update update);
    /// Faces whose voxel is farther than this (Chebyshev distance, voxels)
    /// from every edited voxel keep their exposure and value; max() when D
    /// is infinite.
    std::int64_t influenceRadius() const;

    std::span<const Face> faces() const { return mFaces; }
    std::size_t faceCount() const { return mFaces.size(); }
    /// The value of `face` of local voxel v, or nullopt when it is not an
    /// exposed face of the tree last computed.
    std::optional<float> value(Index3 v, int face) const;
    /// Mean value over the faces (1 when there are none).
    double meanValue() const;
    /// True when the values were computed for a tree of `tree`'s levels and
    /// the faces are exactly `tree`'s exposed faces (so they still describe
    /// it). Costs one pass over the tree's exposed surface.
    bool matches(const Octree& tree) const;

    /// The project-file section ("AOCC", optional): see encode() in the .cpp
    /// for the layout.
    static constexpr char kSectionTag[5] = "AOCC";
    /// AoSettings::threads is not stored (it says how to compute, not what):
    /// decode() gives threads = 0.
    std::vector<std::uint8_t> encode() const;
    /// Inverse of encode() for the tree the values were computed for (the
    /// faces are the tree's exposed faces; only their values are stored).
    /// @throw Error(Format) naming the problem (bad size, version, settings,
    /// a face count that does not match the tree, or stale values: see
    /// isCurrent()).
    /// @note Sections of version 1 (sky and rays) decode as they are.
    static AmbientOcclusion decode(std::span<const std::uint8_t> bytes, const Octree& tree);
    /// False for a section whose values an older algorithm computed (cone
    /// values of version 1): well formed, but not what compute() gives now,
    /// so ProjectFile drops it (the project loads without AO) instead of
    /// decoding it. True for anything else, malformed sections included
    /// (decode() says what is wrong with them).
    static bool isCurrent(std::span<const std::uint8_t> bytes);

    friend bool operator==(const AmbientOcclusion&, const AmbientOcclusion&) = default;

private:
    void computeFaces(const Octree& tree, const OctreeSnapshot& snapshot, std::vector<Face>& faces,
                      const ProgressFn& progress) const;

    AoSettings mSettings;
    int mLevels = 0;
    std::vector<Face> mFaces;
};

} // namespace voxtree
