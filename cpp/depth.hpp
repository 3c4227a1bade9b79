// Depth of boundary samples below a convex hull (depth.cpp).
#pragma once

#include <optional>

#include "core.hpp"

namespace cd {

struct HullDepths {
    std::vector<double> depth;  // distance to the nearest hull edge line
    std::vector<index_t> edge;  // that edge
};

HullDepths hull_depths(const double* points, index_t n_points, const double* ring,
                       index_t n_ring);

// The convex hull of points (n, 2) as a closed clockwise ring, from the lowest point (the
// leftmost of those), with no collinear vertices: GEOS's ring, so that ties between equally
// near hull edges go to the same edge. Andrew's monotone chain on the exact orientation.
std::vector<double> convex_hull_ring(const double* points, index_t n);

// Samples of closed rings (coords (n, 2), ring r is coords[offsets[r]:offsets[r+1]], each
// closed) at most `spacing` apart: every edge divided into ceil(length / spacing) equal
// pieces, as GEOS's densify (shapely.segmentize) divides it, closing points kept.
std::vector<double> segmentize_rings(const double* coords, const index_t* offsets,
                                     index_t n_rings, double spacing);

// The depth of a polygon's boundary below its hull (metrics.py): samples at `spacing`,
// each one's distance to the nearest edge line of the outer ring's hull. A hull of more
// than `exact_hull_vertices` is measured through its Douglas-Peucker simplification by
// spacing / 4 (a convex polygon inside it), that slack added to every depth.
struct BoundaryDepths {
    std::vector<double> depth;   // (S,)
    std::vector<double> points;  // (S, 2) the samples
    std::vector<double> normal;  // (S, 2) unit normal of each sample's nearest hull edge
    std::vector<index_t> edge;   // (S,) that edge
};
BoundaryDepths boundary_depths(const double* coords, const index_t* offsets, index_t n_rings,
                               double spacing, index_t exact_hull_vertices);

// The deepest of boundary_depths' samples (the first of equal depths), its point and its
// hull edge's normal, found without measuring every sample over every edge: the same
// values; nothing where the hull has no area.
struct DeepestSample {
    double depth;
    double point[2];
    double normal[2];
};
std::optional<DeepestSample> deepest_sample(const double* coords, const index_t* offsets,
                                            index_t n_rings, double spacing,
                                            index_t exact_hull_vertices);
// The deepest boundary sample of each face of an arrangement (faces as split_faces gives
// them: face f's rings are ring_start[face_start[f]] .. ring_start[face_start[f + 1]],
// ring r's vertices xy[ring_node[ring_start[r]] .. ring_node[ring_start[r + 1] - 1]]):
// its depth, point and hull normal, the first of equal depths; depth 0 and NaN point and
// normal where the hull has no area.
struct FaceDepths {
    std::vector<double> depth;   // (F,)
    std::vector<double> point;   // (F, 2)
    std::vector<double> normal;  // (F, 2)
};
FaceDepths face_depths(const double* xy, const index_t* ring_node, const index_t* ring_start,
                       const index_t* face_start, index_t n_faces, double spacing,
                       index_t exact_hull_vertices);

struct ChainPairs {
    std::vector<index_t> start, partner, deepest;
};

// For each vertex s of an open polyline, the first later vertex t (at most max_span
// further on) such that some vertex between them lies more than eps from the segment
// (s, t), and the farthest such vertex. The cap bounds the work along straight walls.
ChainPairs chain_pairs(const double* chain, index_t n, double eps, index_t max_span);

}  // namespace cd
