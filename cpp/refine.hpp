// Cut refinement (refine.cpp; planar/refine.py documents the method): each cut slid and
// turned towards the concave extremes near its ends while its two parts keep the limit.
#pragma once

#include <vector>

#include "core.hpp"
#include "parts.hpp"

namespace cd {

// The polygon's boundary and what refinement measures on it.
struct RefineBoundary {
    const double* vertices;   // (V, 2)
    index_t n_vertices;
    const index_t* edges;     // (E, 2) vertex pairs
    index_t n_edges;
    const double* concavity;  // (V,) boundary concavity k at each vertex
    const index_t* extremes;  // vertices at the boundary's concave extremes, increasing
    index_t n_extremes;
};

struct RefineSettings {
    double eps_abs;          // epsilon in input units
    double spacing;          // the depth measure's sampling step
    double limit;            // the depth every part must keep
    double scale;            // R of the shape (tolerances)
    double snap, extend;     // split_in_two's, as fractions of R
    index_t exact_hull_vertices;
    double slide_fraction;   // how far an end may slide, as a fraction of its cut's length
    double gain;             // the least fraction of the minima cost a move must save
    double minima_strength;  // costs.py's MINIMA_STRENGTH
};

struct Refined {
    std::vector<PartRingList> parts;
    std::vector<double> depths;      // (P,)
    std::vector<double> segments;    // (K, 2, 2)
    std::vector<double> lengths;     // (K,)
    std::vector<double> directions;  // (K, 2)
    index_t moved = 0;               // cuts moved
    double shift = 0;                // the farthest an end moved
    index_t tried = 0;               // places whose parts were measured
};

// Refinement of the cuts between `parts` (their depths `depths`), one cut at a time,
// longest first, each judged on the parts as they stand after the moves before it.
Refined refine_cuts(std::vector<PartRingList> parts, std::vector<double> depths,
                    std::vector<double> segments, std::vector<double> lengths,
                    std::vector<double> directions, const RefineBoundary& boundary,
                    const RefineSettings& settings);

}  // namespace cd
