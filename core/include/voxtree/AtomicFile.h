#pragma once
// Writes a file so that a failure at any point (full disk, permissions, a
// crash, a cancel) leaves the previous file at that path untouched: the
// bytes go to a temporary file in the same directory, which is flushed to
// disk and then renamed over the target.

#include <voxtree/Progress.h>

#include <cstdint>
#include <filesystem>
#include <span>

namespace voxtree {

class AtomicFile {
public:
    /// @throw Error(Io) with the path and the system's reason, or
    /// Error(Cancelled) when progress returns false; in both cases the
    /// temporary file is removed and `path` is as it was.
    static void write(const std::filesystem::path& path, std::span<const std::uint8_t> bytes,
                      const ProgressFn& progress = {});
};

} // namespace voxtree
