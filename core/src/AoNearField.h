#pragma once
// The near field of the cone mode of voxtree/AmbientOcclusion.h: which of a
// fixed set of kBins directions (each 1/kBins of the cosine-weighted
// hemisphere) from a face's centre are blocked by the solid voxels within
// kRadius voxels of the face (a box: kRadius layers in front of the face's
// plane, kRadius voxels to each side), exactly as a ray in that direction
// would be (entering a solid voxel within the distance D).
//
// Every face with a given normal uses the same directions, so the answer is
// a fixed stencil: a bit mask of blocked directions per voxel offset in the
// box, precomputed once; a face's blocked set is the OR of the masks of the
// solid voxels of its box, read from a window of 3x3x3 bricks around the
// face's brick (faces come in Morton order, so a window serves all the faces
// of a brick).
//
// Pure: the masks depend only on the directions and D, a face's blocked set
// only on the voxels. Thread safety: const after construction; a Window
// belongs to one thread.

#include <voxtree/Coord.h>
#include <voxtree/Octree.h>

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace voxtree {

class AoNearField {
public:
    static constexpr int kRadius = 4;
    static constexpr int kBins = 256;
    static constexpr int kWords = kBins / 64;
    static_assert(kRadius <= 4, "the window holds one brick (4 voxels) of margin on each side");

    /// A set of directions, bit i for direction i.
    struct Mask {
        std::array<std::uint64_t, kWords> w{};
        Mask& operator|=(const Mask& o)
        {
            for (int i = 0; i < kWords; ++i)
                w[std::size_t(i)] |= o.w[std::size_t(i)];
            return *this;
        }
        bool full() const
        {
            for (std::uint64_t x : w)
                if (x != ~std::uint64_t{0})
                    return false;
            return true;
        }
        /// Directions in `this` and not in `blocked`.
        int countOpen(const Mask& blocked) const
        {
            int n = 0;
            for (int i = 0; i < kWords; ++i)
                n += popcount(w[std::size_t(i)] & ~blocked.w[std::size_t(i)]);
            return n;
        }
        /// SWAR bit count (baseline x86-64 has no popcnt: std::popcount
        /// calls a library routine).
        static int popcount(std::uint64_t x)
        {
            x -= (x >> 1) & 0x5555555555555555ull;
            x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
            x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
            return int((x * 0x0101010101010101ull) >> 56);
        }
    };

    /// The voxels of the 12^3 block made of the 3x3x3 bricks around one
    /// brick: rows[z][y] bit x, local coordinates from the block's min corner
    /// (the brick's min corner minus 4 on each axis). Outside the grid is empty.
    struct Window {
        Index3 brick{-1, -1, -1}; ///< min corner of the centre brick; x = -1: none loaded
        std::array<std::array<std::uint16_t, 12>, 12> rows{};
    };

    /// `directions`: kBins unit vectors in the face frame (x, y along the
    /// tangent axes (a+1)%3, (a+2)%3 of the normal's axis a, z along the
    /// outward normal), z > 0. `distance`: D in voxels.
    AoNearField(std::span<const glm::dvec3> directions, double distance);

    /// Makes `window` hold the bricks around the brick of v (a no-op when it
    /// does already).
    static void load(const Octree& tree, Octree::Cursor& cursor, Index3 v, Window& window);

    /// Directions from the centre of face `face` of voxel v blocked within
    /// the box; `window` must hold v's brick (load()).
    Mask blocked(const Window& window, Index3 v, int face) const;

private:
    struct Stencil {
        int lo[3];               ///< offsets from the voxel of the box's min corner
        int dims[3];             ///< extent of the box per axis
        std::vector<Mask> masks; ///< per voxel of the box, x fastest
    };
    std::array<Stencil, 6> mStencils;
};

} // namespace voxtree
