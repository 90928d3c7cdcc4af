#pragma once
// The per-face computation of voxtree/AmbientOcclusion.h, one mode at a
// time: given a snapshot and the settings, the value of one exposed face.
// Pure: the value depends only on the snapshot, the settings and the face.

#include "AoNearField.h"

#include <voxtree/AmbientOcclusion.h>
#include <voxtree/Octree.h>
#include <voxtree/OctreeSnapshot.h>

#include <glm/vec3.hpp>

#include <optional>
#include <vector>

namespace voxtree {

class AoKernel {
public:
    /// `tree` and its `snapshot` must outlive the kernel. Settings are
    /// assumed valid.
    AoKernel(const Octree& tree, const OctreeSnapshot& snapshot, const AoSettings& settings);

    /// Per-thread state: cursors, the near field's window of bricks, and a
    /// direct-mapped cache of node densities (neighbouring faces' cones read
    /// the same nodes). Cached values are the tree's own, so results do not
    /// depend on them.
    struct Scratch {
        static constexpr std::size_t kCacheSize = 4096;
        struct Entry {
            std::uint64_t key = ~std::uint64_t{0};
            float value = 0.0f;
        };
        OctreeSnapshot::Cursor cursor;
        Octree::Cursor treeCursor;
        AoNearField::Window window;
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
    /// The near field's directions: kBins points of a Fibonacci spiral on
    /// Malley's disk, each 1/kBins of the cosine-weighted hemisphere.
    static std::vector<glm::dvec3> binDirections();
    /// The cone set for C cones: a Fibonacci spiral on Malley's disk, so
    /// each cone stands for 1/C of the cosine-weighted hemisphere.
    static std::vector<Cone> coneSet(int count);

private:
    struct FaceFrame;
    float sky(Index3 v, int face) const;
    float rays(Index3 v, int face) const;
    float cones(Index3 v, int face, Scratch& scratch) const;
    /// Transmittance from the near box's edge to D along a cone of `axis`
    /// (face frame) and half-angle tangent `tanHalf`.
    double farField(const FaceFrame& f, const glm::dvec3& axis, double tanHalf, Scratch& scratch) const;
    /// Density of the node of `level` with min corner k * 2^level, cached.
    float nodeDensity(const std::int64_t k[3], int level, Scratch& scratch) const;

    const Octree& mTree;
    const OctreeSnapshot& mSnapshot;
    AoSettings mSettings;
    glm::dvec3 mUp;
    std::vector<Cone> mCones;
    /// Per cone: the near field's directions it stands for, and how many.
    std::vector<AoNearField::Mask> mConeBins;
    std::vector<int> mConeSize;
    std::optional<AoNearField> mNear; ///< in the cone mode
    int mMaxConeLevel;
};

} // namespace voxtree
