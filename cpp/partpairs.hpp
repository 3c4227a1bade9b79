// The mutex pairs of one part of a split (partpairs.cpp): what the verification asks of
// a part deeper than epsilon, read straight from the arrangement's faces.
#pragma once

#include <functional>
#include <vector>

#include "core.hpp"
#include "pockets.hpp"

namespace cd {

struct PartPairSettings {
    double eps;            // the pairs are eps-mutex
    double margin;         // band margin of the sweeps' pairs (mutex.MARGIN)
    double pocket_factor;  // the pocket pairs are (pocket_factor * eps)-mutex
    PocketSettings pocket;
};

// The part whose outer ring is `closed` (n points, the first again at the end, counter-
// clockwise) prepared as src/convexdecomp/planar/shape.py's PlanarShape prepares a
// polygon (points within 1e-9 of its size of the previous one dropped as GEOS drops
// them, the ring started at its lowest vertex, pinches opened), swept in each of the
// `n_dirs` directions (turned by a few 1e-9 rad where ties break a sweep, as
// PlanarShape.sweep turns them), its pairs in each and then its pocket pairs (each given
// the direction nearest its own). `check` is called before each direction (the
// deadline). A direction whose sweep fails five times leaves the part no pairs at all.
DirectedPairs part_pairs(const double* closed, index_t n, const double* directions,
                         index_t n_dirs, const PartPairSettings& settings,
                         const std::function<void()>& check);

}  // namespace cd
