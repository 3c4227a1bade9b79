// Shortest paths through a convex mesh (paths.hpp). Every decision that shapes a path
// (which side of a portal a point is on, whether a vertex is inside a window of
// visibility, whether a corner is reflex or a line tangent at it) is an exact orientation
// test (predicates.hpp); only lengths are rounded.
#include "paths.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "predicates.hpp"

namespace cd {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::uint64_t edge_key(index_t from, index_t to) {
    return (static_cast<std::uint64_t>(from) << 32) | static_cast<std::uint64_t>(to);
}

}  // namespace

ConvexPolygons merge_convex(const double* xy, index_t n_vertices, const index_t* triangles,
                            index_t n_triangles, const index_t* face) {
    // A half-edge structure over the triangles: half-edge 3t + i runs from corner i of
    // triangle t to corner i + 1. Hertel-Mehlhorn: remove a diagonal between two
    // polygons of one face wherever the union stays convex (at most four times the
    // fewest convex pieces), longest diagonals first so the pieces come out large.
    const index_t n = 3 * n_triangles;
    std::vector<index_t> from(n), to(n), next(n), prev(n), twin(n, -1);
    std::unordered_map<std::uint64_t, index_t> by_key;
    by_key.reserve(static_cast<std::size_t>(n));
    for (index_t t = 0; t < n_triangles; ++t) {
        for (index_t i = 0; i < 3; ++i) {
            const index_t h = 3 * t + i;
            from[h] = triangles[3 * t + i];
            to[h] = triangles[3 * t + (i + 1) % 3];
            if (from[h] < 0 || from[h] >= n_vertices || to[h] < 0 || to[h] >= n_vertices) {
                throw std::invalid_argument("merge_convex: a vertex index is out of range");
            }
            next[h] = 3 * t + (i + 1) % 3;
            prev[h] = 3 * t + (i + 2) % 3;
            if (!by_key.emplace(edge_key(from[h], to[h]), h).second) {
                throw std::invalid_argument("merge_convex: two triangles share a directed "
                                            "edge (not CCW, or overlapping)");
            }
        }
    }
    for (index_t h = 0; h < n; ++h) {
        auto it = by_key.find(edge_key(to[h], from[h]));
        if (it != by_key.end()) twin[h] = it->second;
    }
    auto length2 = [&](index_t h) {
        const double dx = xy[2 * to[h]] - xy[2 * from[h]], dy = xy[2 * to[h] + 1] - xy[2 * from[h] + 1];
        return dx * dx + dy * dy;
    };
    std::vector<index_t> diagonals;
    for (index_t h = 0; h < n; ++h) {
        if (twin[h] > h && face[h / 3] == face[twin[h] / 3]) diagonals.push_back(h);
    }
    std::stable_sort(diagonals.begin(), diagonals.end(),
                     [&](index_t a, index_t b) { return length2(a) > length2(b); });
    std::vector<std::uint8_t> alive(n, 1);
    auto orient = [&](index_t a, index_t b, index_t c) {
        return orient2d(xy[2 * a], xy[2 * a + 1], xy[2 * b], xy[2 * b + 1], xy[2 * c], xy[2 * c + 1]);
    };
    for (index_t h : diagonals) {
        const index_t g = twin[h];
        // This polygon runs a -> u -> v -> b, the other c -> v -> u -> d.
        const index_t u = from[h], v = to[h];
        const index_t a = from[prev[h]], b = to[next[h]];
        const index_t c = from[prev[g]], d = to[next[g]];
        if (orient(a, u, d) < 0 || orient(c, v, b) < 0) continue;
        next[prev[h]] = next[g];
        prev[next[g]] = prev[h];
        next[prev[g]] = next[h];
        prev[next[h]] = prev[g];
        alive[h] = alive[g] = 0;
    }
    ConvexPolygons out;
    std::vector<index_t> polygon_of(n, -1), first_edge;
    out.indptr.push_back(0);
    for (index_t h0 = 0; h0 < n; ++h0) {
        if (!alive[h0] || polygon_of[h0] >= 0) continue;
        const index_t p = static_cast<index_t>(first_edge.size());
        first_edge.push_back(h0);
        out.face.push_back(face[h0 / 3]);
        index_t h = h0;
        do {
            polygon_of[h] = p;
            out.vertices.push_back(from[h]);
            h = next[h];
        } while (h != h0);
        out.indptr.push_back(static_cast<index_t>(out.vertices.size()));
    }
    out.neighbour.reserve(out.vertices.size());
    for (index_t h0 : first_edge) {
        index_t h = h0;
        do {
            out.neighbour.push_back(twin[h] >= 0 && alive[twin[h]] ? polygon_of[twin[h]] : -1);
            h = next[h];
        } while (h != h0);
    }
    return out;
}

PathMesh::PathMesh(std::vector<double> xy, std::vector<index_t> indptr,
                   std::vector<index_t> vertices, std::vector<index_t> neighbour,
                   double tolerance)
    : xy_(std::move(xy)), indptr_(std::move(indptr)), vertices_(std::move(vertices)),
      neighbour_(std::move(neighbour)), tolerance_(tolerance) {
    const index_t n_vertices = static_cast<index_t>(xy_.size() / 2);
    const index_t n_polys = n_polygons();
    const index_t n_edges = static_cast<index_t>(vertices_.size());
    if (n_polys < 1 || indptr_.front() != 0 || indptr_.back() != n_edges ||
        static_cast<index_t>(neighbour_.size()) != n_edges) {
        throw std::invalid_argument("PathMesh: indptr, vertices and neighbour disagree");
    }
    for (index_t p = 0; p < n_polys; ++p) {
        if (indptr_[p + 1] - indptr_[p] < 3) {
            throw std::invalid_argument("PathMesh: a polygon has fewer than 3 vertices");
        }
    }
    for (index_t j = 0; j < n_edges; ++j) {
        if (vertices_[j] < 0 || vertices_[j] >= n_vertices || neighbour_[j] < -1 ||
            neighbour_[j] >= n_polys) {
            throw std::invalid_argument("PathMesh: a vertex or neighbour index is out of range");
        }
    }
    std::vector<index_t> polygon_of(n_edges);
    for (index_t p = 0; p < n_polys; ++p) {
        for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) polygon_of[j] = p;
    }
    auto next_edge = [&](index_t j) { return following(polygon_of[j], j); };
    // Twins: the same edge, the other way round, in the neighbouring polygon.
    std::unordered_map<std::uint64_t, index_t> by_key;
    by_key.reserve(static_cast<std::size_t>(n_edges));
    for (index_t j = 0; j < n_edges; ++j) {
        by_key.emplace(edge_key(vertices_[j], vertices_[next_edge(j)]), j);
    }
    std::vector<index_t> twin(n_edges, -1);
    for (index_t j = 0; j < n_edges; ++j) {
        if (neighbour_[j] < 0) continue;
        auto it = by_key.find(edge_key(vertices_[next_edge(j)], vertices_[j]));
        if (it == by_key.end() || polygon_of[it->second] != neighbour_[j]) {
            throw std::invalid_argument("PathMesh: a portal is not an edge of its neighbour");
        }
        twin[j] = it->second;
    }
    // Polygons at each vertex (CSR).
    vertex_polygon_start_.assign(n_vertices + 1, 0);
    for (index_t j = 0; j < n_edges; ++j) ++vertex_polygon_start_[vertices_[j] + 1];
    std::partial_sum(vertex_polygon_start_.begin(), vertex_polygon_start_.end(),
                     vertex_polygon_start_.begin());
    vertex_polygon_.resize(n_edges);
    {
        std::vector<index_t> fill(vertex_polygon_start_.begin(), vertex_polygon_start_.end() - 1);
        for (index_t j = 0; j < n_edges; ++j) vertex_polygon_[fill[vertices_[j]]++] = polygon_of[j];
    }
    // Corners: walk around the vertex t at the end of each boundary edge s -> t, through
    // the polygons there, to the boundary edge t -> y that leaves it; the wedge s, t, y is
    // the domain's at t. Reflex: a right turn, or a spike (y straight back towards s).
    // Where the boundary touches itself (two wedges at one vertex: a hole touching the
    // outline or another hole), the shape is pinched to a point that paths may pass
    // through, bending there as they like: every wedge there is a corner, tangent to
    // every line.
    std::vector<index_t> wedges(n_vertices, 0);
    for (index_t j = 0; j < n_edges; ++j) {
        if (neighbour_[j] < 0) ++wedges[vertices_[next_edge(j)]];
    }
    for (index_t j = 0; j < n_edges; ++j) {
        if (neighbour_[j] >= 0) continue;
        const index_t s = vertices_[j], t = vertices_[next_edge(j)];
        index_t e = next_edge(j);
        for (index_t guard = 0; neighbour_[e] >= 0; ++guard) {
            if (guard > n_edges) throw std::invalid_argument("PathMesh: the mesh is not manifold");
            e = next_edge(twin[e]);
        }
        const index_t y = vertices_[next_edge(e)];
        const double sx = xy_[2 * s], sy = xy_[2 * s + 1], tx = xy_[2 * t], ty = xy_[2 * t + 1];
        const double yx = xy_[2 * y], yy = xy_[2 * y + 1];
        const int turn = orient2d(sx, sy, tx, ty, yx, yy);
        const bool spike = turn == 0 && (sx - tx) * (yx - tx) >= 0 && (sy - ty) * (yy - ty) >= 0;
        if (turn < 0 || spike || wedges[t] > 1) {
            corner_vertex_.push_back(t);
            corner_prev_.push_back(s);
            corner_next_.push_back(y);
            corner_free_.push_back(wedges[t] > 1);
        }
    }
    vertex_corner_start_.assign(n_vertices + 1, 0);
    for (index_t v : corner_vertex_) ++vertex_corner_start_[v + 1];
    std::partial_sum(vertex_corner_start_.begin(), vertex_corner_start_.end(),
                     vertex_corner_start_.begin());
    vertex_corner_.resize(corner_vertex_.size());
    {
        std::vector<index_t> fill(vertex_corner_start_.begin(), vertex_corner_start_.end() - 1);
        for (index_t c = 0; c < n_corners(); ++c) vertex_corner_[fill[corner_vertex_[c]]++] = c;
    }
    // The grid for point location: about four cells a polygon.
    double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
    for (index_t v = 0; v < n_vertices; ++v) {
        x0 = std::min(x0, xy_[2 * v]);
        x1 = std::max(x1, xy_[2 * v]);
        y0 = std::min(y0, xy_[2 * v + 1]);
        y1 = std::max(y1, xy_[2 * v + 1]);
    }
    const double side = std::max({x1 - x0, y1 - y0, std::numeric_limits<double>::min()});
    const double cells = 2.0 * std::ceil(std::sqrt(static_cast<double>(n_polys)));
    grid_cell_ = side / cells;
    grid_x0_ = x0 - tolerance_;
    grid_y0_ = y0 - tolerance_;
    grid_nx_ = static_cast<index_t>((x1 - x0 + 2 * tolerance_) / grid_cell_) + 1;
    grid_ny_ = static_cast<index_t>((y1 - y0 + 2 * tolerance_) / grid_cell_) + 1;
    std::vector<std::vector<index_t>> bins(static_cast<std::size_t>(grid_nx_ * grid_ny_));
    for (index_t p = 0; p < n_polys; ++p) {
        double bx0 = kInf, by0 = kInf, bx1 = -kInf, by1 = -kInf;
        for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) {
            const index_t v = vertices_[j];
            bx0 = std::min(bx0, xy_[2 * v]);
            bx1 = std::max(bx1, xy_[2 * v]);
            by0 = std::min(by0, xy_[2 * v + 1]);
            by1 = std::max(by1, xy_[2 * v + 1]);
        }
        auto cell = [&](double value, double origin, index_t count) {
            return std::clamp<index_t>(static_cast<index_t>((value - origin) / grid_cell_), 0,
                                       count - 1);
        };
        const index_t i0 = cell(bx0 - tolerance_, grid_x0_, grid_nx_);
        const index_t i1 = cell(bx1 + tolerance_, grid_x0_, grid_nx_);
        const index_t k0 = cell(by0 - tolerance_, grid_y0_, grid_ny_);
        const index_t k1 = cell(by1 + tolerance_, grid_y0_, grid_ny_);
        for (index_t k = k0; k <= k1; ++k) {
            for (index_t i = i0; i <= i1; ++i) bins[k * grid_nx_ + i].push_back(p);
        }
    }
    grid_start_.assign(bins.size() + 1, 0);
    for (std::size_t b = 0; b < bins.size(); ++b) {
        grid_start_[b + 1] = grid_start_[b] + static_cast<index_t>(bins[b].size());
        grid_polygon_.insert(grid_polygon_.end(), bins[b].begin(), bins[b].end());
    }
    // The corners' visibility graph is built as the searches reach each corner
    // (links()): a query touches few of them, and a silhouette's full graph is quadratic.
    corner_links_.resize(corner_vertex_.size());
    vertex_linked_.reset(new std::once_flag[static_cast<std::size_t>(n_vertices)]);
}

const std::vector<PathMesh::Link>& PathMesh::links(index_t corner) const {
    const index_t v = corner_vertex_[corner];
    std::call_once(vertex_linked_[v], [&] { link_vertex(v); });
    return corner_links_[corner];
}

void PathMesh::link_vertex(index_t v) const {
    // From the corner vertex v: the corners it sees with the line between them tangent
    // at both ends (no shortest path uses another link), for each corner (wedge) at v.
    const double px = xy_[2 * v], py = xy_[2 * v + 1];
    std::vector<index_t> start(vertex_polygon_.begin() + vertex_polygon_start_[v],
                               vertex_polygon_.begin() + vertex_polygon_start_[v + 1]);
    std::sort(start.begin(), start.end());
    start.erase(std::unique(start.begin(), start.end()), start.end());
    std::vector<index_t> stamp(n_corners(), -1);
    Seen seen;
    propagate(px, py, start, stamp, 0, seen, [](index_t, index_t, index_t) { return false; });
    std::size_t count = 0;
    for (index_t k = vertex_corner_start_[v]; k < vertex_corner_start_[v + 1]; ++k) {
        const index_t c = vertex_corner_[k];
        std::vector<Link>& out = corner_links_[c];
        for (std::size_t i = 0; i < seen.corners.size(); ++i) {
            const index_t d = seen.corners[i];
            const index_t w = corner_vertex_[d];
            if (d != c && tangent(c, xy_[2 * w], xy_[2 * w + 1])) {
                out.push_back({d, seen.lengths[i]});
            }
        }
        count += out.size();
    }
    links_built_.fetch_add(count, std::memory_order_relaxed);
}

bool PathMesh::holds(index_t p, double px, double py, double tolerance) const {
    for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) {
        const index_t s = vertices_[j], t = vertices_[following(p, j)];
        const double sx = xy_[2 * s], sy = xy_[2 * s + 1], tx = xy_[2 * t], ty = xy_[2 * t + 1];
        if (orient2d(sx, sy, tx, ty, px, py) >= 0) continue;
        // Outside this edge's line: still held when within the tolerance of it.
        const double cross = (tx - sx) * (py - sy) - (ty - sy) * (px - sx);
        if (tolerance == 0 || -cross > tolerance * std::hypot(tx - sx, ty - sy)) return false;
    }
    return true;
}

bool PathMesh::in_window(double px, double py, index_t right, index_t left, double qx,
                         double qy) const {
    return orient2d(px, py, xy_[2 * right], xy_[2 * right + 1], qx, qy) >= 0 &&
           orient2d(px, py, xy_[2 * left], xy_[2 * left + 1], qx, qy) <= 0;
}

std::vector<index_t> PathMesh::holders(double px, double py) const {
    std::vector<index_t> out;
    const double fx = (px - grid_x0_) / grid_cell_, fy = (py - grid_y0_) / grid_cell_;
    if (!(fx >= 0 && fy >= 0 && fx < grid_nx_ && fy < grid_ny_)) return out;
    const index_t cell = static_cast<index_t>(fy) * grid_nx_ + static_cast<index_t>(fx);
    for (index_t k = grid_start_[cell]; k < grid_start_[cell + 1]; ++k) {
        if (holds(grid_polygon_[k], px, py, tolerance_)) out.push_back(grid_polygon_[k]);
    }
    return out;
}

std::vector<index_t> PathMesh::settle(double& px, double& py) const {
    // A point within the tolerance outside the mesh (a boundary sample computed in
    // floating point) would see along the wall it lies beside from the wrong side: a
    // vertex a rounding inside the wall would hide all the wall beyond it. Moved into its
    // polygon, by the least step towards the polygon's centre that puts it there exactly.
    std::vector<index_t> held = holders(px, py);
    if (held.empty()) return held;
    const index_t p = held.front();
    if (holds(p, px, py, 0)) return held;
    double cx = 0, cy = 0;
    const double k = static_cast<double>(indptr_[p + 1] - indptr_[p]);
    for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) {
        cx += xy_[2 * vertices_[j]] / k;
        cy += xy_[2 * vertices_[j] + 1] / k;
    }
    for (double step = std::ldexp(1.0, -52); step <= 1.0; step *= 2) {
        const double x = px + step * (cx - px), y = py + step * (cy - py);
        if (holds(p, x, y, 0)) {
            px = x;
            py = y;
            return holders(px, py);
        }
    }
    return held;
}

bool PathMesh::tangent(index_t corner, double px, double py) const {
    if (corner_free_[corner]) return true;
    const index_t u = corner_vertex_[corner], a = corner_prev_[corner], b = corner_next_[corner];
    const double ux = xy_[2 * u], uy = xy_[2 * u + 1];
    const int sa = orient2d(px, py, ux, uy, xy_[2 * a], xy_[2 * a + 1]);
    const int sb = orient2d(px, py, ux, uy, xy_[2 * b], xy_[2 * b + 1]);
    return sa * sb >= 0;
}

template <typename Reached>
void PathMesh::propagate(double px, double py, const std::vector<index_t>& start,
                         std::vector<index_t>& corner_stamp, index_t stamp, Seen& seen,
                         Reached&& reached) const {
    // A window is the wedge of rays from p between its right and left boundary vertices
    // (right first, counterclockwise); it enters a polygon through a portal and leaves
    // through the portals that face away from p, narrowed to each. Every polygon it
    // reaches lies within one wedge of under 180 degrees, so orientation orders the rays.
    struct Window {
        index_t polygon, right, left;
    };
    auto x = [&](index_t v) { return xy_[2 * v]; };
    auto y = [&](index_t v) { return xy_[2 * v + 1]; };
    auto in_start = [&](index_t p) { return std::find(start.begin(), start.end(), p) != start.end(); };
    // Whether v is a corner not yet seen: only those are worth a window test.
    auto unseen_corner = [&](index_t v) {
        for (index_t k = vertex_corner_start_[v]; k < vertex_corner_start_[v + 1]; ++k) {
            if (corner_stamp[vertex_corner_[k]] != stamp) return true;
        }
        return false;
    };
    auto see_vertex = [&](index_t v) {
        for (index_t k = vertex_corner_start_[v]; k < vertex_corner_start_[v + 1]; ++k) {
            const index_t c = vertex_corner_[k];
            if (corner_stamp[c] == stamp) continue;
            corner_stamp[c] = stamp;
            if (!tangent(c, px, py)) continue;
            seen.corners.push_back(c);
            seen.lengths.push_back(std::hypot(x(v) - px, y(v) - py));
        }
    };
    std::vector<Window> stack;
    for (index_t p : start) {
        if (reached(p, index_t{-1}, index_t{-1})) return;
        for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) see_vertex(vertices_[j]);
    }
    for (index_t p : start) {
        for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) {
            const index_t q = neighbour_[j];
            if (q < 0 || in_start(q)) continue;
            const index_t s = vertices_[j], t = vertices_[following(p, j)];
            if (orient2d(x(s), y(s), x(t), y(t), px, py) > 0) stack.push_back({q, s, t});
        }
    }
    while (!stack.empty()) {
        const Window w = stack.back();
        stack.pop_back();
        const index_t p = w.polygon;
        if (reached(p, w.right, w.left)) return;
        const double rx = x(w.right), ry = y(w.right), lx = x(w.left), ly = y(w.left);
        for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) {
            const index_t v = vertices_[j];
            if (unseen_corner(v) && in_window(px, py, w.right, w.left, x(v), y(v))) {
                see_vertex(v);
            }
        }
        for (index_t j = indptr_[p]; j < indptr_[p + 1]; ++j) {
            const index_t q = neighbour_[j];
            if (q < 0 || in_start(q)) continue;
            const index_t s = vertices_[j], t = vertices_[following(p, j)];
            if (orient2d(x(s), y(s), x(t), y(t), px, py) <= 0) continue;  // faces p
            const index_t right = orient2d(px, py, rx, ry, x(s), y(s)) > 0 ? s : w.right;
            const index_t left = orient2d(px, py, lx, ly, x(t), y(t)) < 0 ? t : w.left;
            // A window narrowed to one ray passes exactly through a vertex: what lies
            // beyond along it is reached through that vertex (a corner: the path bends
            // there at no extra length), so it stops; carried on, it would fork at every
            // vertex the ray meets, and rays along a pixel staircase meet many.
            if (orient2d(px, py, x(right), y(right), x(left), y(left)) > 0) {
                stack.push_back({q, right, left});
            }
        }
    }
}

bool PathMesh::sees(double ax, double ay, const std::vector<index_t>& start_a, double bx,
                    double by, const std::vector<index_t>& start_b, Seen& seen_a,
                    std::vector<index_t>& stamp, index_t id) const {
    // In one convex polygon they see each other; else b is seen if a window that
    // reaches one of its polygons holds it (and the walk stops there).
    for (index_t p : start_a) {
        if (std::find(start_b.begin(), start_b.end(), p) != start_b.end()) return true;
    }
    bool visible = false;
    propagate(ax, ay, start_a, stamp, id, seen_a, [&](index_t p, index_t right, index_t left) {
        if (right < 0 || std::find(start_b.begin(), start_b.end(), p) == start_b.end()) {
            return false;
        }
        visible = in_window(ax, ay, right, left, bx, by);
        return visible;
    });
    return visible;
}

int PathMesh::obstacle_side(index_t corner, double wx, double wy) const {
    // A path from w that bends at the corner turns around the obstacle there, or it could
    // cut the bend short through the free side: the corner's obstacle lies on one side
    // of the line w -> corner (the line is tangent), and the turn must go to that side
    // (or straight on). 0 where any turn will do: a pinch, or w in line with the wedge.
    if (corner_free_[corner]) return 0;
    const index_t u = corner_vertex_[corner];
    const double ux = xy_[2 * u], uy = xy_[2 * u + 1];
    const index_t a = corner_prev_[corner], b = corner_next_[corner];
    const int side = orient2d(wx, wy, ux, uy, xy_[2 * a], xy_[2 * a + 1]);
    return side != 0 ? side : orient2d(wx, wy, ux, uy, xy_[2 * b], xy_[2 * b + 1]);
}

double PathMesh::search(const Seen& from, double sx, double sy, const Seen& to, double gx,
                        double gy, std::vector<double>& dist, std::vector<index_t>& pred,
                        index_t& last) const {
    // Dijkstra over the corners (A* towards the goal when there is one: the straight
    // distance to it never overestimates); the goal is reached from the corners it sees.
    // A link that would not turn around its corner (obstacle_side()) is never on a
    // shortest path: through it, the path could be cut strictly shorter, so the length it
    // offers beats the best one for no corner, whatever ties the search breaks.
    const index_t r = n_corners();
    const bool goal = !std::isnan(gx);
    dist.assign(r, kInf);
    pred.assign(r, -1);
    std::vector<double> to_goal;
    if (goal) {
        to_goal.assign(r, kInf);
        for (std::size_t i = 0; i < to.corners.size(); ++i) {
            to_goal[to.corners[i]] = std::min(to_goal[to.corners[i]], to.lengths[i]);
        }
    }
    auto h = [&](index_t c) {
        if (!goal) return 0.0;
        const index_t v = corner_vertex_[c];
        return std::hypot(xy_[2 * v] - gx, xy_[2 * v + 1] - gy);
    };
    using Item = std::pair<double, index_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    for (std::size_t i = 0; i < from.corners.size(); ++i) {
        const index_t c = from.corners[i];
        if (from.lengths[i] < dist[c]) {
            dist[c] = from.lengths[i];
            heap.push({dist[c] + h(c), c});
        }
    }
    std::vector<std::uint8_t> closed(r, 0);
    double best = kInf;
    last = -1;
    while (!heap.empty()) {
        const auto [f, u] = heap.top();
        heap.pop();
        if (f >= best) break;
        if (closed[u]) continue;
        closed[u] = 1;
        if (goal && to_goal[u] < kInf && dist[u] + to_goal[u] < best) {
            best = dist[u] + to_goal[u];
            last = u;
        }
        const index_t w = pred[u] >= 0 ? corner_vertex_[pred[u]] : -1;
        const double wx = w >= 0 ? xy_[2 * w] : sx, wy = w >= 0 ? xy_[2 * w + 1] : sy;
        const int side = obstacle_side(u, wx, wy);
        const double ux = xy_[2 * corner_vertex_[u]], uy = xy_[2 * corner_vertex_[u] + 1];
        for (const Link& link : links(u)) {
            const index_t v = link.to;
            const double d = dist[u] + link.length;
            if (d >= dist[v]) continue;
            const index_t t = corner_vertex_[v];
            if (side != 0 && orient2d(wx, wy, ux, uy, xy_[2 * t], xy_[2 * t + 1]) == -side) {
                continue;  // turns away from the obstacle: never on a shortest path
            }
            dist[v] = d;
            pred[v] = u;
            heap.push({d + h(v), v});
        }
    }
    return best;
}

std::vector<index_t> PathMesh::locate(const double* points, index_t n) const {
    std::vector<index_t> out(n, -1);
    for (index_t i = 0; i < n; ++i) {
        const auto held = holders(points[2 * i], points[2 * i + 1]);
        if (!held.empty()) out[i] = held.front();
    }
    return out;
}

std::vector<double> PathMesh::distances(const double* a, const double* b, index_t n) const {
    std::vector<double> out(n, kInf);
    std::vector<index_t> stamp(n_corners(), -1), pred;
    std::vector<double> dist;
    Seen seen_a, seen_b;
    for (index_t i = 0; i < n; ++i) {
        double ax = a[2 * i], ay = a[2 * i + 1], bx = b[2 * i], by = b[2 * i + 1];
        const auto start_a = settle(ax, ay), start_b = settle(bx, by);
        if (start_a.empty() || start_b.empty()) {  // outside: the caller names it
            out[i] = std::numeric_limits<double>::quiet_NaN();
            continue;
        }
        seen_a.corners.clear();
        seen_a.lengths.clear();
        if (sees(ax, ay, start_a, bx, by, start_b, seen_a, stamp, 2 * i)) {
            out[i] = std::hypot(bx - ax, by - ay);
            continue;
        }
        seen_b.corners.clear();
        seen_b.lengths.clear();
        propagate(bx, by, start_b, stamp, 2 * i + 1, seen_b, [](index_t, index_t, index_t) { return false; });
        index_t last;
        out[i] = search(seen_a, ax, ay, seen_b, bx, by, dist, pred, last);
    }
    return out;
}

std::vector<double> PathMesh::path(const double* a, const double* b) const {
    double ax = a[0], ay = a[1], bx = b[0], by = b[1];
    const auto start_a = settle(ax, ay), start_b = settle(bx, by);
    if (start_a.empty() || start_b.empty()) return {};
    std::vector<index_t> stamp(n_corners(), -1), pred;
    std::vector<double> dist;
    Seen seen_a, seen_b;
    if (sees(ax, ay, start_a, bx, by, start_b, seen_a, stamp, 0)) return {a[0], a[1], b[0], b[1]};
    propagate(bx, by, start_b, stamp, 1, seen_b, [](index_t, index_t, index_t) { return false; });
    index_t last;
    if (search(seen_a, ax, ay, seen_b, bx, by, dist, pred, last) == kInf) return {};
    std::vector<double> out{bx, by};
    for (index_t c = last; c >= 0; c = pred[c]) {
        out.push_back(xy_[2 * corner_vertex_[c]]);
        out.push_back(xy_[2 * corner_vertex_[c] + 1]);
    }
    out.push_back(ax);
    out.push_back(ay);
    std::vector<double> forward(out.size());
    for (std::size_t i = 0; i < out.size() / 2; ++i) {
        forward[2 * i] = out[out.size() - 2 * i - 2];
        forward[2 * i + 1] = out[out.size() - 2 * i - 1];
    }
    // It runs between the points given, not their settled stand-ins.
    std::copy(a, a + 2, forward.begin());
    std::copy(b, b + 2, forward.end() - 2);
    return forward;
}

std::vector<double> PathMesh::distance_matrix(const double* points, index_t n) const {
    // Each point's view once (the corners it sees, the other points it sees straight),
    // then one Dijkstra over the corners from each point: the length to another point is
    // the straight one when they see each other, else the best over the corners it sees.
    std::vector<double> settled(points, points + 2 * n);
    points = settled.data();
    std::vector<std::vector<index_t>> start(n);
    std::vector<index_t> point_start(n_polygons() + 1, 0), point_of;
    for (index_t i = 0; i < n; ++i) {
        start[i] = settle(settled[2 * i], settled[2 * i + 1]);
        for (index_t p : start[i]) ++point_start[p + 1];
    }
    std::partial_sum(point_start.begin(), point_start.end(), point_start.begin());
    point_of.resize(point_start.back());
    {
        std::vector<index_t> fill(point_start.begin(), point_start.end() - 1);
        for (index_t i = 0; i < n; ++i) {
            for (index_t p : start[i]) point_of[fill[p]++] = i;
        }
    }
    std::vector<double> out(static_cast<std::size_t>(n * n), kInf);
    std::vector<Seen> seen(n);
    std::vector<index_t> stamp(n_corners(), -1);
    for (index_t i = 0; i < n; ++i) {
        if (start[i].empty()) continue;
        const double px = points[2 * i], py = points[2 * i + 1];
        auto straight = [&](index_t k) {
            out[i * n + k] = std::hypot(points[2 * k] - px, points[2 * k + 1] - py);
        };
        propagate(px, py, start[i], stamp, i, seen[i], [&](index_t p, index_t right, index_t left) {
            for (index_t m = point_start[p]; m < point_start[p + 1]; ++m) {
                const index_t k = point_of[m];
                const double qx = points[2 * k], qy = points[2 * k + 1];
                if (right < 0 || in_window(px, py, right, left, qx, qy)) {
                    straight(k);
                }
            }
            return false;
        });
    }
    std::vector<double> dist;
    std::vector<index_t> pred;
    const Seen none;
    for (index_t i = 0; i < n; ++i) {
        if (start[i].empty()) continue;
        index_t last;
        search(seen[i], points[2 * i], points[2 * i + 1], none,
               std::numeric_limits<double>::quiet_NaN(), 0.0, dist, pred, last);
        for (index_t k = 0; k < n; ++k) {
            if (out[i * n + k] < kInf) continue;
            double best = kInf;
            for (std::size_t m = 0; m < seen[k].corners.size(); ++m) {
                best = std::min(best, dist[seen[k].corners[m]] + seen[k].lengths[m]);
            }
            out[i * n + k] = best;
        }
    }
    // A point outside the mesh has a row and a column of NaN (the caller names it).
    for (index_t i = 0; i < n; ++i) {
        if (!start[i].empty()) continue;
        for (index_t k = 0; k < n; ++k) {
            out[i * n + k] = out[k * n + i] = std::numeric_limits<double>::quiet_NaN();
        }
    }
    // Both directions are paths between the same two points; keep the shorter sum.
    for (index_t i = 0; i < n; ++i) {
        for (index_t k = i + 1; k < n; ++k) {
            const double d = std::min(out[i * n + k], out[k * n + i]);
            out[i * n + k] = out[k * n + i] = d;
        }
    }
    return out;
}

}  // namespace cd
