// The parts of a partition as rings (src/convexdecomp/planar/parts.py): which part holds a
// point, each part's area, and how far points lie from a set of segments, each as GEOS
// decides it (shapely.contains_xy, Polygon.area, shapely.distance), so that the parts need
// no shapely polygon between the split and the result.
#pragma once

#include <vector>

#include "arrangement.hpp"
#include "core.hpp"

namespace cd {

// Parts as flat rings: ring r is xy[ring_start[r]:ring_start[r + 1]] (closed: its first
// point again at the end), part p its rings part_start[p] to part_start[p + 1] (the outer
// ring first, then its holes).
struct PartRings {
    const double* xy;
    const index_t* ring_start;
    const index_t* part_start;
    index_t n_parts;
};

// Index of the part whose interior holds each point, -1 where none does (a point on a
// part's boundary is not in it; a part without rings holds none); of overlapping parts,
// the first.
std::vector<index_t> locate_in_parts(const PartRings& parts, const double* points,
                                     index_t n_points);

// Each part's area: its outer ring's less its holes', each by GEOS's shoelace (from the
// ring's first vertex, in its order).
std::vector<double> part_areas(const PartRings& parts);

// Distance from each point to the nearest of the segments (n_segments x 2 x 2), by GEOS's
// point-segment distance; infinity where there are none.
std::vector<double> segment_distances(const double* points, index_t n_points,
                                      const double* segments, index_t n_segments);

// A part as its own closed rings (x0, y0, ..., x0, y0): the outer ring, then its holes,
// for the stages that change parts one at a time (refinement, the joins).
using PartRingList = std::vector<std::vector<double>>;

// Owned parts laid out as PartRings.
struct FlatParts {
    std::vector<double> xy;
    std::vector<index_t> ring_start{0}, part_start{0};

    explicit FlatParts(const std::vector<PartRingList>& parts);
    PartRings rings() const {
        return {xy.data(), ring_start.data(), part_start.data(),
                static_cast<index_t>(part_start.size()) - 1};
    }
};

// (K, 2): the part whose interior holds each of two points either side of each cut's
// midpoint, `offset` away along its normal (-1 where none does): the parts it separates.
std::vector<index_t> cut_owners(const std::vector<PartRingList>& parts,
                                const std::vector<double>& segments, double offset);

// Whether another cut ends on cut k (segments (K, 2, 2)): an end within `tol` of it that
// is not within `tol` of one of its own ends (a corner both leave from). Only the ends of
// the cuts `counted` marks count (all for nullptr). Such a cut holds the other up.
bool cut_is_held(const std::vector<double>& segments, index_t k, double tol,
                 const std::vector<std::uint8_t>* counted = nullptr);

// Cut k (of segments (K, 2, 2), lengths (K,), directions (K, 2)) put from a to b: its
// length, and its direction the normal of a -> b (a cut is a level line of its normal).
void place_cut(std::vector<double>& segments, std::vector<double>& lengths,
               std::vector<double>& directions, index_t k, double ax, double ay, double bx,
               double by);

// The faces of an arrangement as parts.
std::vector<PartRingList> face_parts(const Faces& faces);

}  // namespace cd
