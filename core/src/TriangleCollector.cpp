#include "TriangleCollector.h"

#include <string>

namespace voxtree {

TriangleCollector::VH TriangleCollector::push(const glm::dvec3& p)
{
    if (positions.size() >= mMaxVertices)
        throw LimitExceeded("the reader produced more than the " + std::to_string(mMaxVertices) +
                            " vertices the file can hold");
    positions.push_back(p);
    return VH(int(positions.size() - 1));
}

TriangleCollector::FH TriangleCollector::add_face(const VHandles& vs)
{
    if (faceOffsets.size() > mMaxFaces)
        throw LimitExceeded("the reader produced more than the " + std::to_string(mMaxFaces) +
                            " faces the file declares or can hold");
    if (indices.size() + vs.size() > mMaxIndices)
        throw LimitExceeded("the reader produced more face indices than the file can hold");
    for (const VH& v : vs)
        indices.push_back(v.idx());
    faceOffsets.push_back(indices.size());
    return FH(int(faceOffsets.size() - 2));
}

} // namespace voxtree
