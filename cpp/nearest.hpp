// Nearest-point queries in the plane (nearest.cpp): the vertex nearest to a chord end or
// a pocket's deepest point.
#pragma once

#include "core.hpp"

namespace cd {

class NearestPoints {
public:
    NearestPoints(const double* points, index_t n);
    // distance[q] and nearest[q]: the nearest point to query q (-1 and inf if none).
    void query(const double* queries, index_t n, double* distance, index_t* nearest) const;
    index_t size() const { return static_cast<index_t>(x_.size()); }

private:
    std::vector<double> x_, y_;
    std::vector<index_t> index_;
};

}  // namespace cd
