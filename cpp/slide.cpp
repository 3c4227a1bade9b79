// A cut slid along a chain of parts (slide.hpp). The ring positions, the slice, the rest,
// and their validity follow planar/merging.py's original shapely formulation step for
// step: GEOS's line_locate_point for positions, Python's modulo for wrapping.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "depth.hpp"
#include "geometry.hpp"
#include "slide.hpp"

namespace cd {

namespace {

using Ring = std::vector<double>;

double py_mod(double a, double b) {  // a % b as Python computes it for floats
    double m = std::fmod(a, b);
    if (m != 0.0) {
        if ((b < 0) != (m < 0)) m += b;
    } else {
        m = std::copysign(0.0, b);
    }
    return m;
}

index_t n_points(const Ring& r) { return static_cast<index_t>(r.size() / 2); }

double signed_area2(const Ring& r) {  // twice the signed area of a closed ring
    double s = 0.0;
    for (index_t i = 0; i + 1 < n_points(r); ++i) {
        s += r[2 * i] * r[2 * i + 3] - r[2 * i + 2] * r[2 * i + 1];
    }
    return s;
}

Ring reversed(const Ring& r) {  // the same closed ring the other way, from the same point
    Ring out(r.size());
    const index_t n = n_points(r);
    for (index_t i = 0; i < n; ++i) {
        out[2 * i] = r[2 * (n - 1 - i)];
        out[2 * i + 1] = r[2 * (n - 1 - i) + 1];
    }
    return out;
}

Ring counter_clockwise(const Ring& r) { return signed_area2(r) < 0 ? reversed(r) : r; }

void close(Ring& r) {  // as shapely's Polygon closes an open ring
    const std::size_t n = r.size();
    if (n >= 2 && (r[0] != r[n - 2] || r[1] != r[n - 1])) r.insert(r.end(), {r[0], r[1]});
}

// Whether a closed ring that is simple but for its edge `chord` (from point chord to
// chord + 1) is simple: the chord meets no other edge, and folds back on neither
// neighbour. The rest of the ring is a stretch of a simple ring, so that is the test.
bool simple_with_chord(const Ring& r, index_t chord) {
    const index_t m = n_points(r) - 1;  // edges
    if (m < 3) return false;
    const auto at = [&](index_t i) { return XY{r[2 * i], r[2 * i + 1]}; };
    const XY p = at(chord), q = at(chord + 1);
    for (index_t k = 0; k < m; ++k) {
        if (k == chord) continue;
        const XY a = at(k), b = at(k + 1);
        const bool before = (k + 1) % m == chord, after = (chord + 1) % m == k;
        if (!before && !after) {
            if (segments_meet(p, q, a, b)) return false;
            continue;
        }
        // a neighbour shares one end with the chord: only folding back onto it meets it
        const XY s = before ? p : q;    // the shared end
        const XY o = before ? a : b;    // the neighbour's other end
        const XY far = before ? q : p;  // the chord's other end
        if (orient(o, s, far) == 0 && (o.x - s.x) * (far.x - s.x) + (o.y - s.y) * (far.y - s.y) > 0) {
            return false;
        }
    }
    return true;
}

// The ring's geometry along its length (GEOS's length-indexed line), and points of it
// that are vertices exactly where they are one.
struct Walk {
    LengthIndexedRing line;
    double length, snap;

    explicit Walk(const Ring& r) : line(open_points(r)), length(line.length), snap(1e-12 * length) {}

    static std::vector<XY> open_points(const Ring& r) {
        std::vector<XY> out;
        for (index_t i = 0; i + 1 < n_points(r); ++i) out.push_back({r[2 * i], r[2 * i + 1]});
        return out;
    }
    index_t n_vertices() const { return static_cast<index_t>(line.ring.size()) - 1; }
    void put(const XY& v, Ring& out) const { out.insert(out.end(), {v.x, v.y}); }

    double locate(const double* p) const { return line.locate({p[0], p[1]}); }

    void point(double position, Ring& out) const {
        const std::vector<double>& cum = line.start;
        position = py_mod(position, length);
        index_t k = static_cast<index_t>(std::upper_bound(cum.begin(), cum.end(), position) -
                                         cum.begin()) - 1;
        k = std::min(k, n_vertices() - 1);
        const XY a = line.ring[k], b = line.ring[k + 1];
        if (position - cum[k] <= snap) {
            put(a, out);
        } else if (cum[k + 1] - position <= snap) {
            put(b, out);
        } else {
            const double f = (position - cum[k]) / (cum[k + 1] - cum[k]);
            put({a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)}, out);
        }
    }

    void path(double start, double end, Ring& out) const {  // from start forwards to end
        const double span = py_mod(end - start, length);
        std::vector<std::pair<double, index_t>> inside;
        for (index_t k = 0; k < n_vertices(); ++k) {
            const double ahead = py_mod(line.start[k] - start, length);
            if (ahead > snap && ahead < span - snap) inside.emplace_back(ahead, k);
        }
        std::stable_sort(inside.begin(), inside.end(),
                         [](const auto& x, const auto& y) { return x.first < y.first; });
        point(start, out);
        for (const auto& [_, k] : inside) put(line.ring[k], out);
        point(end, out);
    }
};

}  // namespace

double ring_depth(const Ring& ring, double spacing, index_t exact_hull_vertices) {
    const index_t offsets[2] = {0, n_points(ring)};
    const std::optional<DeepestSample> d = deepest_sample(ring.data(), offsets, 1, spacing,
                                                          exact_hull_vertices);
    return d ? d->depth : 0.0;
}

double clockwise_depth(const Ring& ring, double spacing, index_t exact_hull_vertices) {
    return ring_depth(reversed(ring), spacing, exact_hull_vertices);
}

std::optional<Ring> join_parts(const PartRingList& a, const PartRingList& b) {
    if (a.size() != 1 || b.size() != 1) return std::nullopt;
    return join_rings(a[0], b[0]);
}

std::optional<Ring> join_rings(const Ring& a_in, const Ring& b_in) {
    const Ring a = counter_clockwise(a_in), b = counter_clockwise(b_in);
    const index_t na = n_points(a) - 1, nb = n_points(b) - 1;
    const auto at = [](index_t i, index_t n) { return ((i % n) + n) % n; };
    const auto same = [&](index_t i, index_t j) {  // a's vertex i is b's vertex j
        i = at(i, na);
        j = at(j, nb);
        return a[2 * i] == b[2 * j] && a[2 * i + 1] == b[2 * j + 1];
    };
    // b's vertices in order of position, to find where a's edges end in b
    std::vector<index_t> by_point(nb);
    std::iota(by_point.begin(), by_point.end(), 0);
    const auto point_less = [&](index_t x, index_t y) {
        return b[2 * x] < b[2 * y] || (b[2 * x] == b[2 * y] && b[2 * x + 1] < b[2 * y + 1]);
    };
    std::sort(by_point.begin(), by_point.end(), point_less);
    for (index_t i = 0; i < na; ++i) {
        const index_t next = (i + 1) % na;
        const double x = a[2 * next], y = a[2 * next + 1];
        auto found = std::lower_bound(by_point.begin(), by_point.end(), x, [&](index_t k, double) {
            return b[2 * k] < x || (b[2 * k] == x && b[2 * k + 1] < y);
        });
        for (; found != by_point.end() && b[2 * *found] == x && b[2 * *found + 1] == y; ++found) {
            const index_t j = *found;  // b's vertex j is a's vertex i + 1
            if (!same(i, j + 1)) continue;
            // The whole shared stretch (a cut split where another ends on it): a runs
            // from vertex s to e along it, b the other way.
            index_t f = 0, g = 0;
            while (f + g + 1 < std::min(na, nb) && same(i + 2 + f, j - 1 - f)) ++f;
            while (f + g + 1 < std::min(na, nb) && same(i - 1 - g, j + 2 + g)) ++g;
            const index_t shared = f + g + 1;  // edges
            if (shared >= na - 1 || shared >= nb - 1) return std::nullopt;
            // a from the stretch's end around to its start, then b on from there
            Ring out;
            for (index_t k = 0; k <= na - shared; ++k) {
                const index_t v = at(i + 1 + f + k, na);
                out.insert(out.end(), {a[2 * v], a[2 * v + 1]});
            }
            for (index_t k = 1; k < nb - shared; ++k) {
                const index_t v = at(j + 1 + g + k, nb);
                out.insert(out.end(), {b[2 * v], b[2 * v + 1]});
            }
            std::vector<std::pair<double, double>> vertices;
            for (index_t k = 0; k < n_points(out); ++k) vertices.emplace_back(out[2 * k], out[2 * k + 1]);
            std::sort(vertices.begin(), vertices.end());
            if (std::adjacent_find(vertices.begin(), vertices.end()) != vertices.end()) {
                return std::nullopt;  // the two touch elsewhere too
            }
            close(out);
            return out;
        }
    }
    return std::nullopt;
}

std::optional<Slid> slide_cut(const Ring& behind, const Ring& part, const double* cut,
                              const double* far, double union_depth, const SlideSettings& set) {
    const Walk ring(part);
    const double length = ring.length;
    double pos[4];
    for (int i = 0; i < 4; ++i) pos[i] = ring.locate(i < 2 ? cut + 2 * i : far + 2 * (i - 2));
    const double cut_len = norm(cut[2] - cut[0], cut[3] - cut[1]);
    const double far_len = norm(far[2] - far[0], far[3] - far[1]);
    const double near = 1e-6 * length + set.tol;
    double u, v;
    if (std::fabs(py_mod(pos[1] - pos[0], length) - cut_len) < near) {
        u = pos[0];
        v = pos[1];
    } else if (std::fabs(py_mod(pos[0] - pos[1], length) - cut_len) < near) {
        u = pos[1];
        v = pos[0];
    } else {
        return std::nullopt;  // the cut is not one edge of the part
    }
    const bool first = py_mod(pos[2] - v, length) <= py_mod(pos[3] - v, length);
    const double w1 = first ? pos[2] : pos[3], w2 = first ? pos[3] : pos[2];
    if (std::fabs(py_mod(w2 - w1, length) - far_len) > near) return std::nullopt;
    const double len1 = py_mod(w1 - v, length), len2 = py_mod(u - w2, length);
    if (len1 <= near || len2 <= near) return std::nullopt;
    const double area = std::fabs(signed_area2(part)) / 2;

    // The grown part and the rest with the cut at t, or nothing where that chord leaves
    // the part (a side kept under three corners makes no slice either).
    const auto grown_at = [&](double t) -> std::optional<Slid> {
        const double e1 = py_mod(v + t * len1, length), e2 = py_mod(u - t * len2, length);
        Ring slice, rest;
        ring.path(v, e1, slice);
        const index_t chord = n_points(slice) - 1;
        ring.path(e2, u, slice);
        ring.path(e1, e2, rest);
        if (std::min(n_points(slice), n_points(rest)) < 3) return std::nullopt;
        const index_t rest_chord = n_points(rest) - 1;
        close(slice);
        close(rest);
        if (!simple_with_chord(slice, chord) || !simple_with_chord(rest, rest_chord)) {
            return std::nullopt;
        }
        const double a_slice = std::fabs(signed_area2(slice)) / 2;
        const double a_rest = std::fabs(signed_area2(rest)) / 2;
        if (!(std::fabs(a_slice + a_rest - area) <= 1e-9 * area)) return std::nullopt;
        std::optional<Ring> grown = join_rings(behind, slice);
        if (!grown) return std::nullopt;
        Slid out;
        Ring ends;
        ring.point(e2, ends);
        ring.point(e1, ends);
        std::copy(ends.begin(), ends.end(), out.chord);
        out.grown_depth = clockwise_depth(*grown, set.spacing, set.exact_hull_vertices);
        out.grown = std::move(*grown);
        out.rest = counter_clockwise(rest);
        return out;
    };

    const double root = std::sqrt(set.limit);
    double lo = 0.0, hi = 1.0;
    double f_lo = std::sqrt(std::max(ring_depth(behind, set.spacing, set.exact_hull_vertices), 0.0)) - root;
    double f_hi = std::sqrt(union_depth) - root;
    std::optional<Slid> best;
    for (index_t step = 0; step < set.evals; ++step) {
        if (hi - lo <= set.tolerance) break;
        double t = f_hi > f_lo ? lo - f_lo * (hi - lo) / (f_hi - f_lo) : (lo + hi) / 2;
        t = std::min(std::max(t, lo + 0.1 * (hi - lo)), hi - 0.01 * (hi - lo));
        std::optional<Slid> found = grown_at(t);
        if (!found) {
            hi = t;
            f_hi = std::numeric_limits<double>::infinity();
            continue;
        }
        const double f = std::sqrt(found->grown_depth) - root;
        if (f <= 0) {
            lo = t;
            f_lo = f;
            best = std::move(found);
        } else {
            hi = t;
            f_hi = f;
        }
    }
    if (!best) return std::nullopt;
    best->rest_depth = ring_depth(best->rest, set.spacing, set.exact_hull_vertices);
    if (best->rest_depth > set.limit) return std::nullopt;
    return best;
}

}  // namespace cd
