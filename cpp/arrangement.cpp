// The faces of a polygon cut by chords: node the rings and the chords where they meet
// (exact orientations decide whether and how two segments meet; a new crossing point is
// rounded once and shared), drop the dangling and cut edges, walk the faces of what is
// left, and keep the faces that have the polygon's interior on their left.
#include "arrangement.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "geometry.hpp"

namespace cd {

namespace {

// A map from 64-bit keys to indices, open addressing (no allocation per entry: a call
// makes one per vertex and per edge).
class FlatMap {
  public:
    // The value stored under `key`, or `value` stored there now; second: whether it was.
    template <typename Equal>
    std::pair<index_t, bool> find_or_add(std::uint64_t hash, index_t value, Equal equal) {
        if (2 * (size_ + 1) > slots_.size()) grow();
        std::size_t i = hash & (slots_.size() - 1);
        while (slots_[i].value >= 0) {
            if (slots_[i].hash == hash && equal(slots_[i].value)) return {slots_[i].value, true};
            i = (i + 1) & (slots_.size() - 1);
        }
        slots_[i] = {hash, value};
        ++size_;
        return {value, false};
    }

  private:
    struct Slot {
        std::uint64_t hash = 0;
        index_t value = -1;
    };
    std::vector<Slot> slots_ = std::vector<Slot>(64);
    std::size_t size_ = 0;

    void grow() {
        std::vector<Slot> old(2 * slots_.size());
        old.swap(slots_);
        for (const Slot& slot : old) {
            if (slot.value < 0) continue;
            std::size_t i = slot.hash & (slots_.size() - 1);
            while (slots_[i].value >= 0) i = (i + 1) & (slots_.size() - 1);
            slots_[i] = slot;
        }
    }
};

std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
    std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
    h ^= h >> 31;
    return h * 0xBF58476D1CE4E5B9ull;
}

// Nodes by their exact coordinates: a point met twice (a pinch of two rings, a chord
// snapped onto a vertex, two chords ending at one point) is one node.
class Nodes {
  public:
    std::vector<XY> xy;

    index_t at(XY p) {
        const double x = p.x == 0 ? 0.0 : p.x, y = p.y == 0 ? 0.0 : p.y;  // -0 is 0
        std::uint64_t kx, ky;
        std::memcpy(&kx, &x, 8);
        std::memcpy(&ky, &y, 8);
        const auto [id, known] = index_.find_or_add(
            mix(kx, ky), static_cast<index_t>(xy.size()),
            [&](index_t i) { return xy[i].x == x && xy[i].y == y; });
        if (!known) xy.push_back({x, y});
        return id;
    }

  private:
    FlatMap index_;
};

struct Segment {
    index_t a, b;
    bool ring;  // a ring edge, whose a -> b has the interior on its left; else a chord
    std::vector<std::pair<double, index_t>> inner;  // nodes on it, by parameter along a -> b
};

// Where along a -> b the point p lies (its projection), as a fraction.
double along(const XY& a, const XY& b, const XY& p) {
    const double ex = b.x - a.x, ey = b.y - a.y, ee = ex * ex + ey * ey;
    return ee > 0 ? ((p.x - a.x) * ex + (p.y - a.y) * ey) / ee : 0.0;
}

// Record `node` as a node inside `segment` if it lies on it exactly (not at its ends).
void touch(Segment& segment, index_t node, const Nodes& nodes) {
    const XY &a = nodes.xy[segment.a], &b = nodes.xy[segment.b], &w = nodes.xy[node];
    if (node != segment.a && node != segment.b && orient(a, b, w) == 0 && in_box(a, b, w)) {
        segment.inner.emplace_back(along(a, b, w), node);
    }
}

// Record where segments s and t meet: a crossing inside both becomes a node on both; an
// end of one on the other (exactly, by orientation) is a node of the other.
void meet(std::vector<Segment>& segments, std::size_t s, std::size_t t, Nodes& nodes) {
    const XY p = nodes.xy[segments[s].a], q = nodes.xy[segments[s].b];
    const XY a = nodes.xy[segments[t].a], b = nodes.xy[segments[t].b];
    if (std::max(p.x, q.x) < std::min(a.x, b.x) || std::max(a.x, b.x) < std::min(p.x, q.x) ||
        std::max(p.y, q.y) < std::min(a.y, b.y) || std::max(a.y, b.y) < std::min(p.y, q.y)) {
        return;
    }
    const int o1 = orient(p, q, a), o2 = orient(p, q, b);
    const int o3 = orient(a, b, p), o4 = orient(a, b, q);
    if (o1 * o2 < 0 && o3 * o4 < 0) {
        const double rx = q.x - p.x, ry = q.y - p.y, sx = b.x - a.x, sy = b.y - a.y;
        const double f = ((a.x - p.x) * sy - (a.y - p.y) * sx) / (rx * sy - ry * sx);
        XY x{p.x + f * rx, p.y + f * ry};
        // Rounded into both segments' boxes, so that it lies between their ends.
        x.x = std::min(std::max(x.x, std::max(std::min(p.x, q.x), std::min(a.x, b.x))),
                       std::min(std::max(p.x, q.x), std::max(a.x, b.x)));
        x.y = std::min(std::max(x.y, std::max(std::min(p.y, q.y), std::min(a.y, b.y))),
                       std::min(std::max(p.y, q.y), std::max(a.y, b.y)));
        const index_t n = nodes.at(x);
        segments[s].inner.emplace_back(along(p, q, x), n);
        segments[t].inner.emplace_back(along(a, b, x), n);
        return;
    }
    if (o1 == 0) touch(segments[s], segments[t].a, nodes);
    if (o2 == 0) touch(segments[s], segments[t].b, nodes);
    if (o3 == 0) touch(segments[t], segments[s].a, nodes);
    if (o4 == 0) touch(segments[t], segments[s].b, nodes);
}

// Pairs of segments whose boxes may meet: a uniform grid over the segments' boxes, so
// that a detailed outline (tens of thousands of edges) is not tested edge against edge.
// Only pairs with at least one segment in `probe` are wanted (chords; or all).
std::vector<std::pair<std::size_t, std::size_t>> candidate_pairs(
    const std::vector<Segment>& segments, const Nodes& nodes, const std::vector<std::uint8_t>& probe) {
    const std::size_t n = segments.size();
    double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
    for (const XY& p : nodes.xy) {
        x0 = std::min(x0, p.x);
        y0 = std::min(y0, p.y);
        x1 = std::max(x1, p.x);
        y1 = std::max(y1, p.y);
    }
    const double side = std::max(std::max(x1 - x0, y1 - y0), 1e-300);
    const index_t cells = std::max<index_t>(1, static_cast<index_t>(std::sqrt(static_cast<double>(n))));
    const double cell = side / static_cast<double>(cells) * (1 + 1e-12);
    auto column = [&](double x) {
        return std::min<index_t>(cells - 1, std::max<index_t>(0, static_cast<index_t>((x - x0) / cell)));
    };
    auto row = [&](double y) {
        return std::min<index_t>(cells - 1, std::max<index_t>(0, static_cast<index_t>((y - y0) / cell)));
    };
    std::vector<std::vector<std::size_t>> grid(cells * cells);
    for (std::size_t i = 0; i < n; ++i) {
        const XY a = nodes.xy[segments[i].a], b = nodes.xy[segments[i].b];
        for (index_t r = row(std::min(a.y, b.y)); r <= row(std::max(a.y, b.y)); ++r) {
            for (index_t c = column(std::min(a.x, b.x)); c <= column(std::max(a.x, b.x)); ++c) {
                grid[r * cells + c].push_back(i);
            }
        }
    }
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    for (const auto& bucket : grid) {
        for (std::size_t j = 0; j < bucket.size(); ++j) {
            for (std::size_t k = j + 1; k < bucket.size(); ++k) {
                if (probe[bucket[j]] || probe[bucket[k]]) pairs.emplace_back(bucket[j], bucket[k]);
            }
        }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    return pairs;
}

struct Edge {
    index_t u, v;
    int ring;  // +1: u -> v has the interior on its left; -1: v -> u has; 0: a chord
    bool alive = true;
};

// Counter-clockwise order of the directions from `from` to a and to b (exact).
bool ccw_before(const XY& from, const XY& a, const XY& b) {
    auto half = [&](const XY& p) {  // 0: angle in [0, pi), 1: [pi, 2 pi)
        return (p.y > from.y || (p.y == from.y && p.x > from.x)) ? 0 : 1;
    };
    const int ha = half(a), hb = half(b);
    if (ha != hb) return ha < hb;
    return orient(from, a, b) > 0;
}

// The ring's area, signed (positive counter-clockwise), measured from its first point
// so that coordinates far from the origin keep their digits.
double signed_area(const std::vector<index_t>& ring, const std::vector<XY>& xy) {
    double twice = 0.0;
    const std::size_t n = ring.size();
    const XY& o = xy[ring[0]];
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const XY& p = xy[ring[i]];
        const XY& q = xy[ring[i + 1]];
        twice += (p.x - o.x) * (q.y - o.y) - (q.x - o.x) * (p.y - o.y);
    }
    return twice / 2;
}

// Whether a closed walk of the graph turns counter-clockwise (a bounded face), exactly,
// at its lowest (then leftmost) node, where every edge leaves upwards or to the right:
// a bounded face lies above it, so each of the walk's visits there turns left; the
// boundary of a component has the region below it on its left, and the visit around
// that region turns right (a pinch node is visited more than once, so all are asked).
bool counter_clockwise(const std::vector<index_t>& ring, const std::vector<XY>& xy) {
    const std::size_t n = ring.size();
    std::size_t low = 0;
    for (std::size_t i = 1; i < n; ++i) {
        const XY& p = xy[ring[i]];
        const XY& q = xy[ring[low]];
        if (p.y < q.y || (p.y == q.y && p.x < q.x)) low = i;
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (ring[i] != ring[low]) continue;
        const XY& before = xy[ring[(i + n - 1) % n]];
        const XY& after = xy[ring[(i + 1) % n]];
        if (orient(before, xy[ring[i]], after) <= 0) return false;
    }
    return true;
}

bool point_in_ring(const std::vector<index_t>& ring, const std::vector<XY>& xy, const XY& p) {
    bool inside = false;
    const std::size_t n = ring.size();
    for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
        const XY& a = xy[ring[j]];
        const XY& b = xy[ring[i]];
        if ((a.y > p.y) != (b.y > p.y)) {
            const int o = orient(a, b, p);
            if ((o > 0) == (b.y > a.y)) inside = !inside;
        }
    }
    return inside;
}

// A closed walk cut into simple loops where it passes a node again: a face that goes round
// a hole reached only at one point (two chords meeting at a hole's corner) is one walk,
// and its valid polygon has that hole as a ring of its own, touching the outer one.
std::vector<std::vector<index_t>> simple_loops(const std::vector<index_t>& walk,
                                               std::vector<index_t>& position) {
    // position: -1 for every node on entry, and again on return.
    std::vector<std::vector<index_t>> loops;
    std::vector<index_t> path;
    for (index_t node : walk) {
        if (position[node] >= 0) {
            const std::size_t j = static_cast<std::size_t>(position[node]);
            loops.emplace_back(path.begin() + static_cast<std::ptrdiff_t>(j), path.end());
            for (std::size_t k = j + 1; k < path.size(); ++k) position[path[k]] = -1;
            path.resize(j + 1);
            continue;
        }
        position[node] = static_cast<index_t>(path.size());
        path.push_back(node);
    }
    for (index_t node : path) position[node] = -1;
    loops.push_back(std::move(path));
    return loops;
}

index_t find(std::vector<index_t>& parent, index_t v) {
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}

// The ring rotated to start at its lowest node (a polygon vertex where it has one):
// the same faces come out with the same coordinates however they were walked.
std::vector<index_t> rotated(std::vector<index_t> ring) {
    std::rotate(ring.begin(), std::min_element(ring.begin(), ring.end()), ring.end());
    return ring;
}

}  // namespace

Faces split_faces(const double* coords, const index_t* offsets, index_t n_rings,
                  const double* chords, index_t n_chords, double snap, double extend) {
    Nodes nodes;
    std::vector<Segment> segments;
    segments.reserve(offsets[n_rings] + n_chords);
    nodes.xy.reserve(offsets[n_rings] + 4 * n_chords);
    // Rings: their distinct vertices are the first nodes; each edge oriented so that the
    // interior lies on its left (outer ring counter-clockwise, holes clockwise).
    std::vector<index_t> vertex_nodes;
    for (index_t r = 0; r < n_rings; ++r) {
        index_t lo = offsets[r], hi = offsets[r + 1];
        if (hi - lo >= 2 && coords[2 * lo] == coords[2 * (hi - 1)] &&
            coords[2 * lo + 1] == coords[2 * (hi - 1) + 1]) {
            --hi;  // closed
        }
        if (hi - lo < 3) continue;
        std::vector<index_t> ring;
        for (index_t i = lo; i < hi; ++i) {
            const index_t node = nodes.at({coords[2 * i], coords[2 * i + 1]});
            if (ring.empty() || ring.back() != node) ring.push_back(node);
        }
        if (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
        if (ring.size() < 3) continue;
        if (counter_clockwise(ring, nodes.xy) != (r == 0)) std::reverse(ring.begin(), ring.end());
        for (std::size_t i = 0; i < ring.size(); ++i) {
            segments.push_back({ring[i], ring[(i + 1) % ring.size()], true, {}});
        }
        vertex_nodes.insert(vertex_nodes.end(), ring.begin(), ring.end());
    }
    const std::size_t n_ring_segments = segments.size();
    // Chords: an end near a vertex is that vertex; the others reach a hair further, and
    // far from the origin at least 16 units in the coordinates' last place, which is
    // how far off an end computed there can be.
    double far = 0.0;
    for (const XY& p : nodes.xy) far = std::max(far, std::max(std::fabs(p.x), std::fabs(p.y)));
    extend = std::max(extend, 16 * (std::nextafter(far, INFINITY) - far));
    for (index_t k = 0; k < n_chords; ++k) {
        XY end[2] = {{chords[4 * k], chords[4 * k + 1]}, {chords[4 * k + 2], chords[4 * k + 3]}};
        bool snapped[2] = {false, false};
        for (int e = 0; e < 2; ++e) {
            double best = snap * snap;
            const XY at = end[e];
            for (index_t v : vertex_nodes) {
                const double dx = nodes.xy[v].x - at.x, dy = nodes.xy[v].y - at.y;
                const double d = dx * dx + dy * dy;
                if (d < best) {
                    best = d;
                    end[e] = nodes.xy[v];
                    snapped[e] = true;
                }
            }
        }
        const double dx = end[1].x - end[0].x, dy = end[1].y - end[0].y;
        const double length = std::hypot(dx, dy);
        if (length == 0) continue;
        const double ux = dx / length, uy = dy / length;
        if (!snapped[0]) end[0] = {end[0].x - ux * extend, end[0].y - uy * extend};
        if (!snapped[1]) end[1] = {end[1].x + ux * extend, end[1].y + uy * extend};
        const index_t a = nodes.at(end[0]), b = nodes.at(end[1]);
        if (a != b) segments.push_back({a, b, false, {}});
    }
    // Node everything: every chord against every segment near it, and, with several
    // rings, ring edges against each other (a hole touching the outer ring at a point of
    // one of its edges is valid, and that edge must be split there).
    std::vector<std::uint8_t> probe(segments.size(), 0);
    for (std::size_t i = n_ring_segments; i < segments.size(); ++i) probe[i] = 1;
    if (n_rings > 1) std::fill(probe.begin(), probe.end(), 1);
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    if (n_rings == 1 && (segments.size() - n_ring_segments) * segments.size() < 200000) {
        // A few chords: each against every segment (their boxes are compared first).
        for (std::size_t t = n_ring_segments; t < segments.size(); ++t) {
            for (std::size_t u = 0; u < t; ++u) pairs.emplace_back(u, t);
        }
    } else {
        pairs = candidate_pairs(segments, nodes, probe);
    }
    for (const auto& [s, t] : pairs) {
        if (s < n_ring_segments && t < n_ring_segments) {
            // Ring against ring: only a vertex exactly on another ring's edge.
            for (index_t node : {segments[t].a, segments[t].b}) touch(segments[s], node, nodes);
            for (index_t node : {segments[s].a, segments[s].b}) touch(segments[t], node, nodes);
            continue;
        }
        meet(segments, s, t, nodes);
    }
    // Edges between consecutive nodes along each segment, one per pair of nodes (a ring
    // edge's orientation wins over a chord along it).
    std::vector<Edge> edges;
    FlatMap edge_of;
    edges.reserve(segments.size() + 8);
    std::vector<index_t> chain;
    for (Segment& segment : segments) {
        std::stable_sort(segment.inner.begin(), segment.inner.end(),
                         [](const auto& x, const auto& y) { return x.first < y.first; });
        chain.assign(1, segment.a);
        for (const auto& [t, node] : segment.inner) {
            if (node != chain.back()) chain.push_back(node);
        }
        if (segment.b != chain.back()) chain.push_back(segment.b);
        for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
            const index_t u = chain[i], v = chain[i + 1];
            if (u == v) continue;
            const index_t lo = std::min(u, v), hi = std::max(u, v);
            const int ring = segment.ring ? 1 : 0;
            const auto [at, known] = edge_of.find_or_add(
                mix(static_cast<std::uint64_t>(lo), static_cast<std::uint64_t>(hi)),
                static_cast<index_t>(edges.size()), [&](index_t e) {
                    return std::min(edges[e].u, edges[e].v) == lo && std::max(edges[e].u, edges[e].v) == hi;
                });
            if (!known) {
                edges.push_back({u, v, ring});
            } else if (ring && !edges[at].ring) {
                edges[at] = {u, v, ring};
            }
        }
    }
    const index_t n_nodes = static_cast<index_t>(nodes.xy.size());
    const std::size_t n_edges = edges.size();
    std::vector<index_t> face_of(2 * n_edges, -1);
    std::vector<std::vector<index_t>> face_rings;  // half-edges of each face
    for (int pass = 0;; ++pass) {
        // Dangling edges (a node of one edge) bound no face: drop them, repeatedly.
        std::vector<index_t> degree(n_nodes, 0);
        for (const Edge& e : edges) {
            if (e.alive) {
                ++degree[e.u];
                ++degree[e.v];
            }
        }
        // Each node's half-edges (CSR): 2i is u -> v and 2i + 1 is v -> u.
        std::vector<index_t> first(n_nodes + 1, 0), out(2 * n_edges);
        for (const Edge& e : edges) {
            if (e.alive) {
                ++first[e.u + 1];
                ++first[e.v + 1];
            }
        }
        for (index_t v = 0; v < n_nodes; ++v) first[v + 1] += first[v];
        {
            std::vector<index_t> fill(first.begin(), first.end() - 1);
            for (std::size_t i = 0; i < n_edges; ++i) {
                if (!edges[i].alive) continue;
                out[fill[edges[i].u]++] = static_cast<index_t>(2 * i);
                out[fill[edges[i].v]++] = static_cast<index_t>(2 * i + 1);
            }
        }
        std::vector<index_t> stack;
        for (index_t v = 0; v < n_nodes; ++v) {
            if (degree[v] == 1) stack.push_back(v);
        }
        while (!stack.empty()) {
            const index_t v = stack.back();
            stack.pop_back();
            for (index_t k = first[v]; k < first[v + 1]; ++k) {
                Edge& e = edges[out[k] / 2];
                if (!e.alive) continue;
                e.alive = false;
                const index_t w = e.u == v ? e.v : e.u;
                --degree[v];
                if (--degree[w] == 1) stack.push_back(w);
            }
        }
        // Around each node, its live half-edges counter-clockwise (dead ones dropped).
        auto head = [&](index_t h) { return h % 2 ? edges[h / 2].u : edges[h / 2].v; };
        std::vector<index_t> slot(2 * n_edges, -1), live(n_nodes + 1, 0);
        for (index_t v = 0; v < n_nodes; ++v) {
            const auto begin = out.begin() + first[v], end = out.begin() + first[v + 1];
            const auto last = std::remove_if(begin, end, [&](index_t h) { return !edges[h / 2].alive; });
            live[v] = static_cast<index_t>(last - begin);
            const XY from = nodes.xy[v];
            std::sort(begin, last, [&](index_t a, index_t b) {
                return ccw_before(from, nodes.xy[head(a)], nodes.xy[head(b)]);
            });
            for (index_t k = 0; k < live[v]; ++k) slot[begin[k]] = k;
        }
        // Walk: after u -> v, leave v by the edge just clockwise of v -> u.
        std::fill(face_of.begin(), face_of.end(), -1);
        face_rings.clear();
        for (index_t start = 0; start < static_cast<index_t>(2 * n_edges); ++start) {
            if (!edges[start / 2].alive || face_of[start] >= 0) continue;
            const index_t face = static_cast<index_t>(face_rings.size());
            face_rings.emplace_back();
            index_t h = start;
            do {
                face_of[h] = face;
                face_rings.back().push_back(h);
                const index_t v = head(h), k = slot[h ^ 1];
                h = out[first[v] + (k + live[v] - 1) % live[v]];
            } while (h != start);
        }
        // An edge with one face on both sides (a chord end poking across a slit into
        // nothing but itself) separates nothing: drop it and walk again.
        bool cut = false;
        for (std::size_t i = 0; i < n_edges; ++i) {
            if (edges[i].alive && face_of[2 * i] == face_of[2 * i + 1]) {
                edges[i].alive = false;
                cut = true;
            }
        }
        if (!cut || pass > 64) break;
    }
    // Faces: bounded ones (counter-clockwise) with the interior on their left; the
    // components' outer boundaries (clockwise) are holes of the face around them.
    auto node_ring = [&](const std::vector<index_t>& halves) {
        std::vector<index_t> ring;
        for (index_t h : halves) ring.push_back(h % 2 ? edges[h / 2].v : edges[h / 2].u);
        return ring;
    };
    std::vector<index_t> parent(n_nodes);
    std::iota(parent.begin(), parent.end(), 0);
    for (const Edge& e : edges) {
        if (e.alive) parent[find(parent, e.u)] = find(parent, e.v);
    }
    struct Face {
        std::vector<index_t> outer;
        std::vector<std::vector<index_t>> holes;
        double area;
        index_t component;
    };
    std::vector<Face> inside;
    std::vector<std::vector<index_t>> boundaries;
    std::vector<index_t> position(n_nodes, -1);
    for (const auto& halves : face_rings) {
        const std::vector<index_t> walk = node_ring(halves);
        if (counter_clockwise(walk, nodes.xy)) {
            bool interior = true;  // a face of chords alone lies inside the polygon
            for (index_t h : halves) {
                const Edge& e = edges[h / 2];
                if (e.ring) {
                    interior = (h % 2 == 0);
                    break;
                }
            }
            if (!interior) continue;
            Face face{{}, {}, signed_area(walk, nodes.xy), find(parent, walk[0])};
            for (auto& loop : simple_loops(walk, position)) {
                if (loop.size() < 3) continue;
                if (face.outer.empty() && counter_clockwise(loop, nodes.xy)) {
                    face.outer = rotated(std::move(loop));
                } else {
                    face.holes.push_back(rotated(std::move(loop)));
                }
            }
            if (!face.outer.empty()) inside.push_back(std::move(face));
        } else {
            for (auto& loop : simple_loops(walk, position)) {
                if (loop.size() >= 3 && !counter_clockwise(loop, nodes.xy)) {
                    boundaries.push_back(std::move(loop));
                }
            }
        }
    }
    for (auto& boundary : boundaries) {
        const index_t component = find(parent, boundary[0]);
        const XY probe_point = nodes.xy[boundary[0]];
        Face* around = nullptr;
        for (Face& face : inside) {
            if (face.component == component) continue;
            if ((around == nullptr || face.area < around->area) &&
                point_in_ring(face.outer, nodes.xy, probe_point)) {
                around = &face;
            }
        }
        if (around != nullptr) {
            around->holes.push_back(rotated(boundary));
            around->area += signed_area(boundary, nodes.xy);
        }
    }
    std::stable_sort(inside.begin(), inside.end(),
                     [](const Face& a, const Face& b) { return a.area > b.area; });
    Faces out;
    out.node_xy = flat(nodes.xy);
    out.ring_start.push_back(0);
    out.face_start.push_back(0);
    auto emit = [&](const std::vector<index_t>& ring) {
        out.ring_node.insert(out.ring_node.end(), ring.begin(), ring.end());
        out.ring_node.push_back(ring.front());
        out.ring_start.push_back(static_cast<index_t>(out.ring_node.size()));
    };
    for (const Face& face : inside) {
        emit(face.outer);
        for (const auto& hole : face.holes) emit(hole);
        out.face_start.push_back(static_cast<index_t>(out.ring_start.size()) - 1);
        out.area.push_back(face.area);
    }
    return out;
}

}  // namespace cd
