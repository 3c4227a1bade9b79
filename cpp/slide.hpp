// A cut slid along a chain of parts (slide.cpp; planar/merging.py's chain walk).
#pragma once

#include <optional>

#include "core.hpp"
#include "parts.hpp"

namespace cd {

// Rings are closed coordinate lists (x0, y0, ..., x0, y0), as shapely gives them.
struct Slid {
    double chord[4];           // the cut's new place
    std::vector<double> grown; // the part behind grown by the slice, counter-clockwise
    double grown_depth;
    std::vector<double> rest;  // the rest of the part slid into, counter-clockwise
    double rest_depth;
};

struct SlideSettings {
    double limit;       // the depth every part it leaves must keep
    double tol;         // how near counts as on the ring
    double spacing;     // the depth measure's sampling step
    index_t exact_hull_vertices;
    double tolerance;   // the root is placed to this fraction of the chains
    index_t evals;      // at most this many measures of the grown part
};

// `cut` (between `behind` and `part`, an edge of both) slid into `part` towards its other
// cut `far`, both ends along part's boundary at the same fraction t of their chains, as
// far as behind grown by the slice keeps the limit (regula falsi on the square root of the
// depth, from t = 0, behind's own depth, to t = 1, `union_depth`); nothing if it cannot
// move or the rest would not keep the limit.
std::optional<Slid> slide_cut(const std::vector<double>& behind, const std::vector<double>& part,
                              const double* cut, const double* far, double union_depth,
                              const SlideSettings& settings);

// The union of two rings that share one stretch of boundary (the same points, in opposite
// directions once both run counter-clockwise): the two boundaries spliced along it,
// counter-clockwise; nothing if they share no edge or the splice touches itself at a
// vertex (they meet elsewhere too).
// join_rings of two parts without holes; nothing for a part around a hole (no part of a
// partition cut by chords from the boundary has one: it joins nothing).
std::optional<std::vector<double>> join_parts(const PartRingList& a, const PartRingList& b);

std::optional<std::vector<double>> join_rings(const std::vector<double>& a,
                                              const std::vector<double>& b);

// Largest sampled depth of a closed ring's boundary below its hull (metrics.py's depth
// concavity of a polygon without holes).
double ring_depth(const std::vector<double>& ring, double spacing, index_t exact_hull_vertices);

// The same of a counter-clockwise ring, measured clockwise: as GEOS's union returns a
// part (each edge is sampled from its first end, so the direction decides the samples).
double clockwise_depth(const std::vector<double>& ring, double spacing,
                       index_t exact_hull_vertices);

}  // namespace cd
