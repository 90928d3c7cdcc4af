#include <voxtree/Error.h>
#include <voxtree/NodePool.h>

namespace voxtree {

std::uint32_t NodePool::allocate(unsigned n)
{
    VOXTREE_ASSERT(n >= 1 && n <= kMaxBlock);
    mLive += n;
    if (const std::uint32_t head = mFree[n]; head != kNull) {
        mFree[n] = std::uint32_t(mWords[head]);
        return head;
    }
    const std::size_t at = mWords.size();
    if (at + n >= kNull)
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
    std::vector<std::uint64_t>().swap(mWords);
    mFree = filledFree();
    mLive = 0;
}

} // namespace voxtree
