// The join of parts across the cuts the bound does not need (merge.cpp;
// planar/merging.py's merge_parts documents it).
#pragma once

#include <vector>

#include "core.hpp"
#include "parts.hpp"

namespace cd {

struct Merged {
    std::vector<PartRingList> parts;  // largest first
    std::vector<double> depths;
    index_t joined = 0;
};

// Join the two parts on either side of a cut (K cuts, `segments` (K, 2, 2), longest
// first, again until no join holds) while their union's depth, sampled at `spacing`, is
// within that cut's `limits[k]`; the parts on either side are found `offset` beside the
// cut's midpoint.
Merged merge_parts(std::vector<PartRingList> parts, std::vector<double> depths,
                   const std::vector<double>& segments, const std::vector<double>& lengths,
                   const std::vector<double>& limits, double offset, double spacing,
                   index_t exact_hull_vertices);

}  // namespace cd
