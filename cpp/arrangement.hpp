// The faces of a polygon cut by chords (arrangement.cpp): the planar graph of its rings
// and the chords, noded where they meet, and its bounded faces inside the polygon.
#pragma once

#include "core.hpp"

namespace cd {

struct Faces {
    // The graph's nodes: the polygon's distinct vertices first (in ring order), then the
    // chords' free ends and the points where a chord meets a ring edge or another chord.
    std::vector<double> node_xy;        // (N, 2)
    // Every face's rings, closed (the first node again at the end): the outer ring
    // counter-clockwise, then its holes clockwise (the interior is on the left).
    std::vector<index_t> ring_node;     // (M,) node of each ring point
    std::vector<index_t> ring_start;    // (rings + 1,) offsets into ring_node
    std::vector<index_t> face_start;    // (faces + 1,) offsets into the rings
    std::vector<double> area;           // (faces,) largest first
};

// Split the polygon whose closed rings are coords[offsets[r]:offsets[r+1]] (outer ring
// first, any orientation) along `n_chords` segments (K, 2, 2). A chord end within `snap`
// of a polygon vertex is put on it; every other end is extended by `extend`, so that an
// end computed in floating point crosses the edge (or chord) it lies on, and what pokes
// out is a dangling edge, which no face keeps. Crossings are decided by the exact
// orientation predicate; where they are new points, these are rounded once and shared by
// both segments. Faces are those with the polygon's interior on the left of their ring
// edges; a part of the graph that touches no other (a hole no chord reaches) is a hole
// of the face around it.
Faces split_faces(const double* coords, const index_t* offsets, index_t n_rings,
                  const double* chords, index_t n_chords, double snap, double extend);

}  // namespace cd
