// Exact Euclidean shortest paths inside a polygonal domain (with holes) split into convex
// polygons: the convex mesh is built from a triangulation of the parts (Hertel-Mehlhorn
// merging within each part), visibility is propagated through it polygon by polygon, and
// paths bend only at the domain's reflex corners, searched with A* over the corners'
// visibility graph. src/convexdecomp/planar/paths.py documents the Python side.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "core.hpp"

namespace cd {

// Convex polygons from CCW triangles: (indptr, vertex ids CCW, the polygon across each
// edge (-1 on the domain's boundary), the face of each polygon); edge j of polygon p is
// at indptr[p] + j and runs from its vertex j to vertex j + 1. Triangles merge only with
// triangles of their own face.
struct ConvexPolygons {
    std::vector<index_t> indptr, vertices, neighbour, face;
};
ConvexPolygons merge_convex(const double* xy, index_t n_vertices, const index_t* triangles,
                            index_t n_triangles, const index_t* face);

class PathMesh {
public:
    PathMesh(std::vector<double> xy, std::vector<index_t> indptr, std::vector<index_t> vertices,
             std::vector<index_t> neighbour, double tolerance);

    // For each point, the first polygon whose closure holds it (within the tolerance), or -1.
    std::vector<index_t> locate(const double* points, index_t n) const;
    // Shortest-path length between each pair (a[i], b[i]); infinity where none exists,
    // NaN where a point lies outside the mesh.
    std::vector<double> distances(const double* a, const double* b, index_t n) const;
    // (n, n) lengths between every two of the points (NaN rows and columns for points
    // outside the mesh).
    std::vector<double> distance_matrix(const double* points, index_t n) const;
    // The path from a to b as points (a first, b last); empty where none exists.
    std::vector<double> path(const double* a, const double* b) const;

    index_t n_polygons() const { return static_cast<index_t>(indptr_.size()) - 1; }
    index_t n_corners() const { return static_cast<index_t>(corner_vertex_.size()); }
    // Links of the corner graph built so far (it is built as searches reach corners).
    index_t n_links() const { return static_cast<index_t>(links_built_.load()); }

private:
    struct Seen {  // the corners one point sees, with their distances
        std::vector<index_t> corners;
        std::vector<double> lengths;
    };
    // The edge after edge j of polygon p.
    index_t following(index_t p, index_t j) const {
        return j + 1 < indptr_[p + 1] ? j + 1 : indptr_[p];
    }
    // Whether polygon p's closure holds (px, py), or lies within `tolerance` of it
    // (0: exactly).
    bool holds(index_t p, double px, double py, double tolerance) const;
    // Whether q lies in the window of rays from p between vertices right and left.
    bool in_window(double px, double py, index_t right, index_t left, double qx,
                   double qy) const;
    // Every polygon whose closure holds p (within the tolerance).
    std::vector<index_t> holders(double px, double py) const;
    // The corners visible from p and tangent there (each once: corner_stamp[c] = stamp);
    // reached(polygon, right, left) is called for every polygon reached, with the
    // window's boundary vertices (-1, -1 for the polygons holding p); the walk stops
    // when it returns true.
    template <typename Reached>
    void propagate(double px, double py, const std::vector<index_t>& start,
                   std::vector<index_t>& corner_stamp, index_t stamp, Seen& seen,
                   Reached&& reached) const;
    // holders() of p, after moving p (if it lies a hair outside) into the first of them.
    std::vector<index_t> settle(double& px, double& py) const;
    bool tangent(index_t corner, double px, double py) const;
    // The side of the line from (wx, wy) to `corner` its obstacle lies on (orientation
    // sign): a shortest path arriving from there turns to that side or goes straight on.
    int obstacle_side(index_t corner, double wx, double wy) const;
    // A* over the corner graph from the corners `from` (the point sx, sy) sees to the goal
    // (gx, gy) through the corners `to` sees: the best length, `last` the corner before
    // the goal, dist and pred over the corners. A plain Dijkstra over all corners when gx
    // is NaN.
    double search(const Seen& from, double sx, double sy, const Seen& to, double gx, double gy,
                  std::vector<double>& dist, std::vector<index_t>& pred, index_t& last) const;
    bool sees(double ax, double ay, const std::vector<index_t>& start_a, double bx, double by,
              const std::vector<index_t>& start_b, Seen& seen_a,
              std::vector<index_t>& stamp, index_t id) const;

    std::vector<double> xy_;
    std::vector<index_t> indptr_, vertices_, neighbour_;
    double tolerance_;
    // Corners: reflex vertices of the domain, with the boundary vertices before and after
    // (a vertex where the boundary touches itself has one corner per wedge, free: tangent
    // to every line, as a path through the pinch may bend there any way).
    std::vector<index_t> corner_vertex_, corner_prev_, corner_next_;
    std::vector<std::uint8_t> corner_free_;
    std::vector<index_t> vertex_corner_start_, vertex_corner_;  // CSR: corners of a vertex
    std::vector<index_t> vertex_polygon_start_, vertex_polygon_;  // CSR: polygons at a vertex
    // The visibility graph of the corners, each corner's links built once, on first use
    // (by whichever thread asks first: the queries release the GIL).
    struct Link {
        index_t to;
        double length;
    };
    const std::vector<Link>& links(index_t corner) const;
    void link_vertex(index_t vertex) const;
    mutable std::vector<std::vector<Link>> corner_links_;
    mutable std::unique_ptr<std::once_flag[]> vertex_linked_;
    mutable std::atomic<std::size_t> links_built_{0};
    // A uniform grid over the bounding box: the polygons whose box meets each cell.
    double grid_x0_, grid_y0_, grid_cell_;
    index_t grid_nx_, grid_ny_;
    std::vector<index_t> grid_start_, grid_polygon_;
};

}  // namespace cd
