#pragma once
// Private to the core: the one home for the run-time CPU checks behind the
// core's dispatched code paths. Each path has a baseline twin (plain
// x86-64) that gives the same results bit for bit, and an environment
// variable that forces the baseline (set to anything but "0"), so that the
// tests run both paths on one machine (tests/core/CMakeLists.txt). Each
// answer is computed once, at its first call, and then fixed for the
// process.
//
// @note The dispatched paths enable integer and vector instructions only,
// never FMA: the build's -std=gnu++20 contracts a * b + c into a fused
// multiply-add wherever the target has one, which would change the
// rounding of ray parameters and voxel tests from one CPU to another.

namespace voxtree {

class CpuFeatures {
public:
    /// AVX-512F, unless VOXTREE_NO_AVX512 is set: the voxelizer's
    /// small-triangle path (SurfaceRasterizer::smallBox).
    static bool avx512();
    /// popcnt, lzcnt, BMI1 and BMI2 (x86-64-v3's bit instructions, without
    /// its AVX2 and FMA), unless VOXTREE_NO_POPCNT is set: the second
    /// compilation of castLocal's and castMany's snapshot walks
    /// (Raycaster.cpp, VOXTREE_BIT_TARGET), whose child slot counts are one
    /// popcnt instead of a dozen shifts and masks.
    static bool bitInstructions();
};

} // namespace voxtree
