#pragma once
// Long work (loading, saving, voxelizing, ambient occlusion) reports its
// progress through a callback that can also cancel it.

#include <functional>

namespace voxtree {

/// Called with the fraction done, in [0, 1], from the thread doing the work.
/// Returning false cancels: the work stops at the next safe point and throws
/// Error(Cancelled), leaving its inputs (and files on disk) as they were.
using ProgressFn = std::function<bool(double fraction)>;

} // namespace voxtree
