#include "TriangleCollector.h"

#include <voxtree/Error.h>

#include <algorithm>
#include <string>

namespace voxtree {

TriangleCollector::VH TriangleCollector::push(const glm::dvec3& p)
{
    if (positions.size() >= mMaxVertices)
        throw LimitExceeded("the reader produced more than the " + std::to_string(mMaxVertices) +
                            " vertices the file can hold");
    positions.push_back(p);
    tick();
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
    tick();
    return FH(int(faceOffsets.size() - 2));
}

void TriangleCollector::report()
{
    double fraction = 0.0;
    if (mExpected > 0)
        fraction = std::min(1.0, double(positions.size() + n_faces()) / double(mExpected));
    if (!(*mProgress)(mFrom + (mTo - mFrom) * fraction))
        throw Error(Error::Kind::Cancelled, "reading the mesh was cancelled");
}

} // namespace voxtree
