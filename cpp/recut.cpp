// A cut tried in a new place between the two parts it separates (recut.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "depth.hpp"
#include "predicates.hpp"
#include "recut.hpp"

namespace cd {

namespace {

struct Rings {
    const double* coords;
    const index_t* offsets;
    index_t n_rings;

    template <typename Edge>
    void each_edge(Edge&& edge) const {
        for (index_t r = 0; r < n_rings; ++r) {
            for (index_t i = offsets[r]; i + 1 < offsets[r + 1]; ++i) edge(coords + 2 * i, coords + 2 * i + 2);
        }
    }

    double distance(const double* p) const {  // to the nearest boundary point
        double best = std::numeric_limits<double>::infinity();
        each_edge([&](const double* a, const double* b) {
            const double dx = b[0] - a[0], dy = b[1] - a[1], len2 = dx * dx + dy * dy;
            double f = len2 > 0 ? ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2 : 0.0;
            f = std::clamp(f, 0.0, 1.0);
            best = std::min(best, std::hypot(p[0] - a[0] - f * dx, p[1] - a[1] - f * dy));
        });
        return best;
    }

    bool inside(const double* p) const {  // even-odd over every ring
        bool in = false;
        each_edge([&](const double* a, const double* b) {
            if ((a[1] > p[1]) != (b[1] > p[1])) {
                const int o = orient2d(a[0], a[1], b[0], b[1], p[0], p[1]);
                if ((o > 0) == (b[1] > a[1])) in = !in;
            }
        });
        return in;
    }
};

// Whether every point of the chord a-b lies within tol of the polygon: between the
// places where it meets the boundary, each stretch is inside, or so short that its
// ends (on the boundary) are near all of it, or near the boundary at its middle.
bool covers(const Rings& rings, const double* a, const double* b, double tol) {
    std::vector<double> at{0.0, 1.0};
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    rings.each_edge([&](const double* p, const double* q) {
        const double ex = q[0] - p[0], ey = q[1] - p[1];
        const double den = dx * ey - dy * ex;
        if (den == 0) {  // parallel: where its ends project on the chord
            for (const double* e : {p, q}) {
                const double t = ((e[0] - a[0]) * dx + (e[1] - a[1]) * dy) / (dx * dx + dy * dy);
                if (t > 0 && t < 1) at.push_back(t);
            }
            return;
        }
        const double t = ((p[0] - a[0]) * ey - (p[1] - a[1]) * ex) / den;
        const double s = ((p[0] - a[0]) * dy - (p[1] - a[1]) * dx) / den;
        if (t > 0 && t < 1 && s >= 0 && s <= 1) at.push_back(t);
    });
    std::sort(at.begin(), at.end());
    const double length = std::hypot(dx, dy);
    for (std::size_t i = 0; i + 1 < at.size(); ++i) {
        const double span = (at[i + 1] - at[i]) * length;
        if (span <= 2 * tol) continue;
        const double m = (at[i] + at[i + 1]) / 2;
        const double mid[2] = {a[0] + m * dx, a[1] + m * dy};
        if (!rings.inside(mid) && rings.distance(mid) > tol) return false;
    }
    return true;
}

}  // namespace

std::optional<TwoPieces> split_in_two(const double* coords, const index_t* offsets,
                                      index_t n_rings, const double* a, const double* b,
                                      double snap, double extend, double tol, double spacing,
                                      index_t exact_hull_vertices) {
    if (std::hypot(b[0] - a[0], b[1] - a[1]) <= tol) return std::nullopt;
    const Rings rings{coords, offsets, n_rings};
    if (!covers(rings, a, b, tol)) return std::nullopt;
    for (const double f : {0.25, 0.5, 0.75}) {  // not along the boundary
        const double p[2] = {a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])};
        if (rings.distance(p) < tol) return std::nullopt;
    }
    const double chord[4] = {a[0], a[1], b[0], b[1]};
    TwoPieces out{split_faces(coords, offsets, n_rings, chord, 1, snap, extend), {}};
    if (out.faces.face_start.size() != 3) return std::nullopt;
    const FaceDepths d = face_depths(out.faces.node_xy.data(), out.faces.ring_node.data(),
                                     out.faces.ring_start.data(), out.faces.face_start.data(), 2,
                                     spacing, exact_hull_vertices);
    out.depth = d.depth;
    return out;
}

}  // namespace cd
