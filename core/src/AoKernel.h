#pragma once
// The per-face computation of voxtree/AmbientOcclusion.h, one mode at a
// time: given a snapshot and the settings, the value of one exposed face.
// Pure: the value depends only on the snapshot, the settings and the face.

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/OctreeSnapshot.h>

#include <glm/vec3.hpp>

#include <vector>

namespace voxtree {

class AoKernel {
public:
    /// `snapshot` must outlive the kernel. Settings are assumed valid.
    AoKernel(const OctreeSnapshot& snapshot, const AoSettings& settings);

    /// Per-thread state: a cursor, and a direct-mapped cache of node
    /// densities (neighbouring faces' cones read the same nodes; a cached
    /// value is the snapshot's own, so results do not depend on it).
    struct Scratch {
        static constexpr std::size_t kCacheSize = 4096;
        struct Entry {
            std::uint64_t key = ~std::uint64_t{0};
            float value = 0.0f;
        };
        OctreeSnapshot::Cursor cursor;
        std::vector<Entry> cache = std::vector<Entry>(kCacheSize);
    };

    /// Value in [0, 1] of face `face` (see AmbientOcclusion::faceNormal) of
    /// local voxel v, using the caller's scratch (one per thread).
    float evaluate(Index3 v, int face, Scratch& scratch) const;

    /// Largest node level a cone sample may read; it bounds how far a
    /// face's value reaches (see AmbientOcclusion::influenceRadius).
    static int maxConeLevel(const AoSettings& settings);

    /// One cone: its axis in the face's frame (z along the normal), its
    /// half-angle's tangent; all cones weigh the same.
    struct Cone {
        glm::dvec3 axis;
        double tanHalfAngle;
    };
    /// The cone set for C cones: a Fibonacci spiral on Malley's disk, so
    /// each cone stands for 1/C of the cosine-weighted hemisphere.
    static std::vector<Cone> coneSet(int count);

private:
    float sky(Index3 v, int face, OctreeSnapshot::Cursor& cursor) const;
    float rays(Index3 v, int face, OctreeSnapshot::Cursor& cursor) const;
    float cones(Index3 v, int face, Scratch& scratch) const;
    /// Solid fraction around p at `level`, interpolated between node
    /// centres; nodes wholly behind the face's plane count as empty.
    double sampleDensity(const glm::dvec3& p, int level, int axis, std::int64_t plane, int sign,
                         Scratch& scratch) const;
    /// Density of the node of `level` with min corner k * 2^level, cached.
    float nodeDensity(const std::int64_t k[3], int level, Scratch& scratch) const;

    const OctreeSnapshot& mSnapshot;
    AoSettings mSettings;
    glm::dvec3 mUp;
    std::vector<Cone> mCones;
    int mMaxConeLevel;
};

} // namespace voxtree
