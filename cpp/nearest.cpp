// Nearest of a fixed point set to each query point: points sorted by x, each query
// searched outwards from its x until the x gap alone exceeds the best distance.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "nearest.hpp"

namespace cd {

NearestPoints::NearestPoints(const double* points, index_t n) : x_(n), y_(n), index_(n) {
    std::vector<index_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](index_t a, index_t b) {
        return points[2 * a] < points[2 * b] || (points[2 * a] == points[2 * b] && a < b);
    });
    for (index_t k = 0; k < n; ++k) {
        x_[k] = points[2 * order[k]];
        y_[k] = points[2 * order[k] + 1];
        index_[k] = order[k];
    }
}

void NearestPoints::query(const double* queries, index_t n, double* distance,
                          index_t* nearest) const {
    const index_t size = static_cast<index_t>(x_.size());
    for (index_t q = 0; q < n; ++q) {
        const double qx = queries[2 * q], qy = queries[2 * q + 1];
        double best = std::numeric_limits<double>::infinity();
        index_t at = -1;
        auto consider = [&](index_t k) {
            const double dx = x_[k] - qx, dy = y_[k] - qy;
            const double d2 = dx * dx + dy * dy;
            // Of equally near points the lowest index, so the answer is one answer.
            if (d2 < best || (d2 == best && index_[k] < at)) {
                best = d2;
                at = index_[k];
            }
        };
        const index_t start = std::lower_bound(x_.begin(), x_.end(), qx) - x_.begin();
        for (index_t k = start; k < size; ++k) {
            const double dx = x_[k] - qx;
            if (dx * dx > best) break;
            consider(k);
        }
        for (index_t k = start - 1; k >= 0; --k) {
            const double dx = qx - x_[k];
            if (dx * dx > best) break;
            consider(k);
        }
        distance[q] = std::sqrt(best);
        nearest[q] = at;
    }
}

}  // namespace cd
