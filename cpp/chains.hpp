// The chain walk (chains.cpp; planar/merging.py's shift_joins documents it): parts removed
// from chains of parts by sliding their cuts along the chain.
#pragma once

#include <vector>

#include "core.hpp"
#include "parts.hpp"

namespace cd {

struct ChainSettings {
    double spacing;           // the depth measure's sampling step
    double limit;             // the depth every part the walk makes must keep
    double tol;               // how near counts as on the boundary, on a cut, beside a cut
    index_t exact_hull_vertices;
    double slide_tolerance;   // slide_cut's
    index_t slide_evals;
    double room;              // a closed chain is walked only with this much room (ROOM)
    bool closed_only;         // walk only the chains that close on themselves
};

struct ShiftedChains {
    std::vector<PartRingList> parts;  // the parts left, in their order
    std::vector<double> depths;
    std::vector<double> segments;     // the cuts left, (K', 2, 2), in their order
    std::vector<double> lengths;
    std::vector<double> directions;
    index_t joined = 0;               // parts removed
    index_t moved = 0;                // cuts slid (of the walks that removed a part)
};

// Walk every chain of the partition `parts` (by the cuts `segments` (K, 2, 2)) until no
// walk removes a part; `boundary` are the polygon's edges (E, 2, 2).
ShiftedChains shift_joins(const std::vector<double>& boundary, std::vector<PartRingList> parts,
                          std::vector<double> depths, std::vector<double> segments,
                          std::vector<double> lengths, std::vector<double> directions,
                          const ChainSettings& settings);

}  // namespace cd
