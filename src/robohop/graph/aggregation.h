// Neighbourhood aggregation of node descriptors (RoboHop Eq. 2):
//   H^(l+1) = D~^-1 (A + I) H^(l),  with D~ the degree matrix of A + I.
#pragma once

#include <vector>

#include "robohop/core/matrix.h"
#include "robohop/core/types.h"

namespace robohop {

// Returns H^0 .. H^layers (layers + 1 matrices). `edges` are undirected
// (intra- and inter-image edges are used; weights are not). Cross-session
// edges (EdgeType::kCrossSession) are not: each session's nodes aggregate
// over their own traversal, so that linking or merging sessions never
// changes a session's descriptors (a query localizes in a merged map as in
// its sessions alone, and links do not feed on earlier links). A is binary:
// an endpoint pair
// listed several times (in either order, with either type) counts once, and
// a self loop merges with I. Rows are NOT re-normalized (Eq. 2 exactly);
// normalize before cosine retrieval. Sparse: O(layers * (N + E) * D).
// Throws robohop::Error when an edge endpoint is out of range or layers < 0.
std::vector<Matrix> Aggregate(const Matrix& h0, const std::vector<Edge>& edges, int layers);

// The same without the copy of H^0: returns H^1 .. H^layers (`layers`
// matrices, none when layers == 0), bit-identical to Aggregate's. For
// callers that keep h0 themselves or need only the top layer (one fresh
// N x D matrix fewer). Same errors as Aggregate.
std::vector<Matrix> AggregateLayers(const Matrix& h0, const std::vector<Edge>& edges, int layers);

}  // namespace robohop
