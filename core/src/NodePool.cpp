#include <voxtree/Error.h>
#include <voxtree/NodePool.h>

#include <cstdlib>
#include <new>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace voxtree {

template <> void* PoolAllocator<std::uint64_t>::allocateBytes(std::size_t bytes)
{
    if (bytes < kHugePage)
        return ::operator new(bytes);
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p)
        throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    ::madvise(p, rounded, MADV_HUGEPAGE); // a hint: failure only costs speed
#endif
    return p;
}

template <> void PoolAllocator<std::uint64_t>::deallocateBytes(void* p, std::size_t bytes) noexcept
{
    if (bytes < kHugePage)
        ::operator delete(p);
    else
        std::free(p);
}

void NodePool::reserve(std::size_t words)
{
    mWords.reserve(reservedWords(words));
}

std::uint32_t NodePool::allocate(unsigned n)
{
    VOXTREE_ASSERT(n >= 1 && n <= kMaxBlock);
    mLive += n;
    if (const std::uint32_t head = mFree[n]; head != kNull) {
        mFree[n] = std::uint32_t(mWords[head]);
        return head;
    }
    const std::size_t at = mWords.size();
    if (at + n > kIndexLimit)
        throw Error(Error::Kind::Budget,
                    "the octree needs more than 32 GiB of nodes; use fewer levels or a coarser voxel size");
    mWords.resize(at + n);
    return std::uint32_t(at);
}

void NodePool::release(std::uint32_t index, unsigned n)
{
    VOXTREE_ASSERT(n >= 1 && n <= kMaxBlock && index + n <= mWords.size());
    mLive -= n;
    mWords[index] = mFree[n];
    mFree[n] = index;
}

void NodePool::reset()
{
    decltype(mWords)().swap(mWords);
    mFree = filledFree();
    mLive = 0;
}

} // namespace voxtree
