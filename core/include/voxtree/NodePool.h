#pragma once
// A pool of 64-bit words handed out in blocks of 1 to 8 words, with one
// free list per block size, so a node's children can be stored contiguously
// and freed blocks are reused by later edits (timings do not depend on what
// ran before in the process). Blocks are named by index, never by pointer:
// growing the pool moves the words.

#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

namespace voxtree {

/// The allocator of NodePool's words: blocks of 2 MiB and more are 2 MiB
/// aligned and, on Linux, marked for transparent huge pages (madvise), so
/// that random access to a large tree does not pay a TLB miss per level.
template <class T> struct PoolAllocator {
    using value_type = T;
    PoolAllocator() = default;
    template <class U> PoolAllocator(const PoolAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) { return static_cast<T*>(allocateBytes(n * sizeof(T))); }
    void deallocate(T* p, std::size_t n) noexcept { deallocateBytes(p, n * sizeof(T)); }
    template <class U> bool operator==(const PoolAllocator<U>&) const noexcept { return true; }
    /// Default-initialises (does not zero) the words a resize adds: allocate()
    /// hands them out with unspecified contents anyway.
    template <class U> void construct(U* p) noexcept { ::new (static_cast<void*>(p)) U; }
    template <class U, class... Args> void construct(U* p, Args&&... args)
    {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    static constexpr std::size_t kHugePage = std::size_t{2} << 20;
    static void* allocateBytes(std::size_t bytes);
    static void deallocateBytes(void* p, std::size_t bytes) noexcept;
};

class NodePool {
public:
    static constexpr unsigned kMaxBlock = 8;
    static constexpr std::uint32_t kNull = 0xFFFFFFFFu;
    /// Every index handed out is below kIndexLimit (the values from there
    /// on are free for users to mark other things, like Octree's cursor).
    static constexpr std::uint32_t kIndexLimit = 0xFFFFFF00u;

    /// A block of n words (1 <= n <= kMaxBlock); contents unspecified.
    /// @throw Error(Budget) when the pool would exceed kIndexLimit words (32 GiB).
    std::uint32_t allocate(unsigned n);
    /// Returns a block obtained from allocate(n) with the same n.
    void release(std::uint32_t index, unsigned n);

    std::uint64_t& operator[](std::uint32_t i) { return mWords[i]; }
    std::uint64_t operator[](std::uint32_t i) const { return mWords[i]; }
    std::uint64_t* data() { return mWords.data(); }
    const std::uint64_t* data() const { return mWords.data(); }

    /// Words in blocks currently handed out.
    std::size_t liveWords() const { return mLive; }
    /// Words the pool holds, live or free, including growth slack.
    std::size_t capacityWords() const { return mWords.capacity(); }

    /// Words in use or on free lists (the high-water mark).
    std::size_t sizeWords() const { return mWords.size(); }
    /// Grows the storage to hold `words` without reallocating in allocate():
    /// to reservedWords(words).
    void reserve(std::size_t words);
    /// What reserve(words) makes the capacity: from 2 MiB on, whole huge pages.
    static std::size_t reservedWords(std::size_t words)
    {
        constexpr std::size_t kHugeWords = PoolAllocator<std::uint64_t>::kHugePage / sizeof(std::uint64_t);
        return words >= kHugeWords ? (words + kHugeWords - 1) / kHugeWords * kHugeWords : words;
    }

    /// Releases every block and the memory behind them.
    void reset();

private:
    std::vector<std::uint64_t, PoolAllocator<std::uint64_t>> mWords;
    std::array<std::uint32_t, kMaxBlock + 1> mFree = filledFree();
    std::size_t mLive = 0;

    static constexpr std::array<std::uint32_t, kMaxBlock + 1> filledFree()
    {
        std::array<std::uint32_t, kMaxBlock + 1> a{};
        a.fill(kNull);
        return a;
    }
};

} // namespace voxtree
