// Python bindings of the compiled core (nanobind): convexdecomp._core.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/vector.h>

#include <limits>
#include <string>

#include "arrangement.hpp"
#include "band.hpp"
#include "candidates.hpp"
#include "chains.hpp"
#include "contours.hpp"
#include "depth.hpp"
#include "lattice.hpp"
#include "merge.hpp"
#include "nearest.hpp"
#include "core.hpp"
#include "cover.hpp"
#include "partpairs.hpp"
#include "parts.hpp"
#include "paths.hpp"
#include "pockets.hpp"
#include "rounding.hpp"
#include "recut.hpp"
#include "refine.hpp"
#include "slide.hpp"

namespace nb = nanobind;
using namespace nb::literals;
using cd::index_t;

namespace {

template <typename T>
using In = nb::ndarray<const T, nb::c_contig, nb::device::cpu>;

// A numpy array that owns a moved std::vector.
template <typename T>
nb::ndarray<nb::numpy, T> owned(std::vector<T>&& v, std::initializer_list<std::size_t> shape) {
    auto* p = new std::vector<T>(std::move(v));
    nb::capsule owner(p, [](void* q) noexcept { delete static_cast<std::vector<T>*>(q); });
    return nb::ndarray<nb::numpy, T>(p->data(), shape, owner);
}

// A read-only numpy view of a vector held by a bound object (which it keeps alive).
template <typename T>
nb::ndarray<nb::numpy, const T> view(const std::vector<T>& v, const cd::Sweep* self,
                                     std::initializer_list<std::size_t> shape) {
    return nb::ndarray<nb::numpy, const T>(v.data(), shape, nb::find(const_cast<cd::Sweep*>(self)));
}

// (node_xy, ring_node, ring_start, face_start, last): faces as split_faces gives them,
// and one more array about them (their areas, or their depths).
nb::tuple faces_tuple(cd::Faces&& f, nb::object last) {
    const std::size_t n = f.node_xy.size() / 2, m = f.ring_node.size();
    const std::size_t rings = f.ring_start.size(), faces = f.face_start.size();
    return nb::make_tuple(owned(std::move(f.node_xy), {n, 2}), owned(std::move(f.ring_node), {m}),
                          owned(std::move(f.ring_start), {rings}),
                          owned(std::move(f.face_start), {faces}), last);
}

void check_rows(std::size_t got, std::size_t want, const char* what) {
    if (got != want) throw std::invalid_argument(std::string(what) + ": lengths differ");
}

// Closed rings as the core takes polygons: coords (n, 2), ring r is
// coords[offsets[r]:offsets[r+1]], offsets from 0 to n, each ring `at_least` points.
index_t check_rings(const In<double>& coords, const In<index_t>& offsets, index_t at_least) {
    const index_t n_rings = static_cast<index_t>(offsets.size()) - 1;
    if (coords.ndim() != 2 || coords.shape(1) != 2 || n_rings < 1 || offsets.data()[0] != 0 ||
        offsets.data()[n_rings] != static_cast<index_t>(coords.shape(0))) {
        throw std::invalid_argument("coords must be (n, 2) and offsets the ring starts from 0 to n");
    }
    for (index_t r = 0; r < n_rings; ++r) {
        if (offsets.data()[r + 1] - offsets.data()[r] < at_least) {
            throw std::invalid_argument(at_least > 0 ? "a ring needs two points at least (closed)"
                                                     : "ring offsets must not decrease");
        }
    }
    return n_rings;
}

// Parts as flat rings (parts.hpp): xy (n, 2), ring_start from 0 to n, part_start from 0
// to the number of rings; every ring closed and of 4 points or more, every part a ring.
cd::PartRings part_rings(const In<double>& xy, const In<index_t>& ring_start,
                         const In<index_t>& part_start) {
    const index_t n_rings = static_cast<index_t>(ring_start.size()) - 1;
    const index_t n_parts = static_cast<index_t>(part_start.size()) - 1;
    if (xy.ndim() != 2 || xy.shape(1) != 2 || n_rings < 0 || n_parts < 0 ||
        ring_start.data()[0] != 0 || ring_start.data()[n_rings] != static_cast<index_t>(xy.shape(0)) ||
        part_start.data()[0] != 0 || part_start.data()[n_parts] != n_rings) {
        throw std::invalid_argument(
            "parts must be xy (n, 2), ring starts from 0 to n and part starts from 0 to the rings");
    }
    for (index_t r = 0; r < n_rings; ++r) {
        const index_t a = ring_start.data()[r], b = ring_start.data()[r + 1];
        if (b - a < 4 || xy.data()[2 * a] != xy.data()[2 * b - 2] ||
            xy.data()[2 * a + 1] != xy.data()[2 * b - 1]) {
            throw std::invalid_argument("every ring must be closed, of 4 points or more");
        }
    }
    for (index_t p = 0; p < n_parts; ++p) {
        if (part_start.data()[p + 1] <= part_start.data()[p]) {
            throw std::invalid_argument("every part needs its outer ring");
        }
    }
    return {xy.data(), ring_start.data(), part_start.data(), n_parts};
}

// Parts given as flat rings (part_rings), each its own ring list.
std::vector<cd::PartRingList> part_lists(const cd::PartRings& given) {
    std::vector<cd::PartRingList> parts(given.n_parts);
    for (index_t p = 0; p < given.n_parts; ++p) {
        for (index_t r = given.part_start[p]; r < given.part_start[p + 1]; ++r) {
            parts[p].emplace_back(given.xy + 2 * given.ring_start[r],
                                  given.xy + 2 * given.ring_start[r + 1]);
        }
    }
    return parts;
}

// (xy, ring_start, part_start): parts as flat rings, as part_rings takes them.
nb::tuple flat_parts_tuple(const std::vector<cd::PartRingList>& parts) {
    cd::FlatParts flat(parts);
    const std::size_t n_xy = flat.xy.size() / 2, n_rings = flat.ring_start.size(),
                      n_parts = flat.part_start.size();
    return nb::make_tuple(owned(std::move(flat.xy), {n_xy, 2}),
                          owned(std::move(flat.ring_start), {n_rings}),
                          owned(std::move(flat.part_start), {n_parts}));
}

std::vector<double> copied(const In<double>& a) {
    return std::vector<double>(a.data(), a.data() + a.size());
}

// Nodes are -1 (outside) or a node of the sweep.
void check_nodes(const cd::Sweep& s, const In<index_t>& nodes) {
    const index_t n = static_cast<index_t>(s.node_slab.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (nodes.data()[i] < -1 || nodes.data()[i] >= n) {
            throw std::invalid_argument("a node index is out of range");
        }
    }
}

// hull_band_max for float (the solid's field) and double (a piece's own transform) values.
template <typename T>
nb::tuple band_max(In<T> values, In<double> normals, In<double> offsets, In<double> axes,
                   In<index_t> shape, In<index_t> start, double tol_out, bool inner,
                   double tol_in) {
    const std::size_t dim = shape.size();
    if (dim < 2 || values.ndim() != dim || start.size() != dim ||
        normals.ndim() != 2 || normals.shape(1) != dim || offsets.size() != normals.shape(0)) {
        throw std::invalid_argument("hull_band_max: the box, the values and the facets "
                                    "must have one dimension");
    }
    std::vector<index_t> box(shape.data(), shape.data() + dim), at(start.data(), start.data() + dim),
        full(dim);
    std::size_t coordinates = 0;
    for (std::size_t k = 0; k < dim; ++k) {
        full[k] = static_cast<index_t>(values.shape(k));
        coordinates += static_cast<std::size_t>(box[k]);
        if (box[k] < 1 || at[k] < 0 || at[k] + box[k] > full[k]) {
            throw std::invalid_argument("hull_band_max: the box does not lie in the values");
        }
    }
    check_rows(axes.size(), coordinates, "axes and the box");
    cd::BandMax best;
    {
        nb::gil_scoped_release release;
        best = cd::hull_band_max(normals.data(), offsets.data(),
                                 static_cast<index_t>(offsets.size()), axes.data(), box,
                                 values.data(), full, at, tol_out, inner, tol_in);
    }
    return nb::make_tuple(best.value, best.flat);
}

// A (n, 2) array of points.
index_t point_rows(const In<double>& points, const char* what) {
    if (points.ndim() != 2 || points.shape(1) != 2) {
        throw std::invalid_argument(std::string(what) + " must be an (n, 2) array");
    }
    return static_cast<index_t>(points.shape(0));
}

// Pairs with their windows and directions as numpy arrays.
nb::tuple directed(cd::DirectedPairs&& p) {
    const std::size_t k = p.direction.size();
    return nb::make_tuple(owned(std::move(p.a), {k, 2}), owned(std::move(p.b), {k, 2}),
                          owned(std::move(p.window), {k, 2}), owned(std::move(p.direction), {k}));
}

}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "The compiled planar core of convexdecomp (sweeps, mutex pairs, cover rows).";
    nb::exception<cd::SweepError>(m, "SweepError", PyExc_RuntimeError);
    nb::exception<cd::CoverTooLarge>(m, "CoverTooLarge", PyExc_MemoryError);

    nb::class_<cd::Sweep>(m, "Sweep")
        .def_prop_ro("n_nodes", [](const cd::Sweep& s) { return s.node_slab.size(); })
#define CD_VIEW(name, ...) \
        .def_prop_ro(#name, [](const cd::Sweep& s) { return view(s.name, &s, {__VA_ARGS__}); })
        CD_VIEW(level, s.level.size())
        CD_VIEW(vertex_rank, s.vertex_rank.size())
        CD_VIEW(edge_h0, s.edge_h0.size())
        CD_VIEW(edge_u0, s.edge_u0.size())
        CD_VIEW(edge_dh, s.edge_dh.size())
        CD_VIEW(edge_du, s.edge_du.size())
        CD_VIEW(edge_rank_lo, s.edge_rank_lo.size())
        CD_VIEW(edge_rank_hi, s.edge_rank_hi.size())
        CD_VIEW(cross_start, s.cross_start.size())
        CD_VIEW(cross_edge, s.cross_edge.size())
        CD_VIEW(node_slab, s.node_slab.size())
        CD_VIEW(node_left, s.node_left.size())
        CD_VIEW(node_right, s.node_right.size())
        CD_VIEW(node_start, s.node_start.size())
        CD_VIEW(adjacency, s.adjacency.size() / 2, 2)
        CD_VIEW(chord_level, s.chord_level.size())
        CD_VIEW(chord_segment, s.chord_length.size(), 2, 2)
        CD_VIEW(chord_length, s.chord_length.size())
        CD_VIEW(chord_is_bridge, s.chord_is_bridge.size())
        CD_VIEW(chord_far_node, s.chord_far_node.size())
        CD_VIEW(chord_end_edge, s.chord_end_edge.size() / 2, 2)
        CD_VIEW(preorder_pos, s.preorder_pos.size())
        CD_VIEW(subtree_size, s.subtree_size.size())
#undef CD_VIEW
        ;

    m.def("build_sweep",
          [](In<double> vertices, In<index_t> edges, double dx, double dy) {
              if (vertices.ndim() != 2 || vertices.shape(1) != 2 || edges.ndim() != 2 ||
                  edges.shape(1) != 2) {
                  throw std::invalid_argument("vertices and edges must be (n, 2) arrays");
              }
              const index_t nv = static_cast<index_t>(vertices.shape(0));
              for (std::size_t i = 0; i < 2 * edges.shape(0); ++i) {
                  if (edges.data()[i] < 0 || edges.data()[i] >= nv) {
                      throw std::invalid_argument("an edge names a vertex that does not exist");
                  }
              }
              nb::gil_scoped_release release;
              return cd::build_sweep(vertices.data(), nv, edges.data(),
                                     static_cast<index_t>(edges.shape(0)), dx, dy);
          },
          "vertices"_a, "edges"_a, "dx"_a, "dy"_a,
          "The trapezoid / Reeb structure of a polygon for the height along (dx, dy).");

    m.def("edge_u_at",
          [](const cd::Sweep& s, In<index_t> edges, In<double> height, In<double> level_pos) {
              check_rows(height.size(), edges.size(), "edges and heights");
              check_rows(level_pos.size(), edges.size(), "edges and level positions");
              const index_t n_edges = static_cast<index_t>(s.edge_dh.size());
              std::vector<double> u(edges.size());
              for (std::size_t i = 0; i < edges.size(); ++i) {
                  const index_t e = edges.data()[i];
                  if (e < 0 || e >= n_edges) throw std::invalid_argument("an edge index is out of range");
                  u[i] = cd::edge_u_at(s, e, height.data()[i], level_pos.data()[i]);
              }
              return owned(std::move(u), {edges.size()});
          },
          "sweep"_a, "edges"_a, "height"_a, "level_pos"_a,
          "u where each boundary edge meets the level line at its height (edges of no height "
          "extent: interpolated by rank at the fractional level index).");

    m.def("locate",
          [](const cd::Sweep& s, In<double> points) {
              const index_t n = static_cast<index_t>(points.size() / 2);
              return owned(cd::locate(s, points.data(), n), {static_cast<std::size_t>(n)});
          },
          "sweep"_a, "points"_a, "Node of the sweep containing each point, -1 outside.");

    m.def("chords_at",
          [](const cd::Sweep& s, In<double> corners, double tolerance) {
              const std::size_t m = s.chord_length.size();
              std::vector<std::uint8_t> out(m, 0);
              cd::mark_chords_at(s, corners.data(), static_cast<index_t>(corners.size() / 2),
                                 tolerance, out.data());
              return owned(std::move(out), {m});
          },
          "sweep"_a, "corners"_a, "tolerance"_a,
          "Chords of positive length with an end within `tolerance` of one of `corners`.");

    m.def("tree_sides",
          [](index_t n_nodes, In<index_t> lower, In<index_t> upper) {
              check_rows(lower.size(), upper.size(), "lower and upper");
              for (std::size_t i = 0; i < lower.size(); ++i) {
                  if (lower.data()[i] < 0 || lower.data()[i] >= n_nodes || upper.data()[i] < 0 ||
                      upper.data()[i] >= n_nodes) {
                      throw std::invalid_argument("an adjacency names a node that does not exist");
                  }
              }
              cd::TreeSides t = cd::tree_sides(n_nodes, lower.data(), upper.data(),
                                               static_cast<index_t>(lower.size()));
              const std::size_t n = static_cast<std::size_t>(n_nodes), k = lower.size();
              return nb::make_tuple(owned(std::move(t.preorder_pos), {n}),
                                    owned(std::move(t.subtree_size), {n}),
                                    owned(std::move(t.far_node), {k}),
                                    owned(std::move(t.is_bridge), {k}));
          },
          "n_nodes"_a, "lower"_a, "upper"_a,
          "Preorder position and subtree size of each node of a depth-first tree from node "
          "0, and for each adjacency its far node and whether it is a bridge.");

    m.def("band_pairs",
          [](In<double> node_lo, In<double> node_hi, In<double> chord_h, In<index_t> adjacency,
             In<double> levels, double eps) {
              check_rows(node_lo.size(), node_hi.size(), "node_lo and node_hi");
              check_rows(2 * chord_h.size(), adjacency.size(), "chord_h and adjacency");
              cd::BandPairs p;
              {
                  nb::gil_scoped_release release;
                  p = cd::band_pairs(node_lo.data(), node_hi.data(),
                                     static_cast<index_t>(node_lo.size()), chord_h.data(),
                                     adjacency.data(), static_cast<index_t>(chord_h.size()),
                                     levels.data(), static_cast<index_t>(levels.size()), eps);
              }
              const std::size_t n = p.a.size();
              return nb::make_tuple(owned(std::move(p.level), {n}), owned(std::move(p.a), {n}),
                                    owned(std::move(p.b), {n}));
          },
          "node_lo"_a, "node_hi"_a, "chord_h"_a, "adjacency"_a, "levels"_a, "eps"_a,
          "(level, a, b): node pairs crossing a level in different components of the "
          "structure clipped to the open band (level - eps, level + eps).");

    m.def("critical_levels",
          [](In<double> node_lo, In<double> node_hi, In<index_t> adjacency, double eps,
             double margin) {
              check_rows(node_lo.size(), node_hi.size(), "node_lo and node_hi");
              if (adjacency.size() % 2) throw std::invalid_argument("adjacency must be (m, 2)");
              const index_t n = static_cast<index_t>(node_lo.size());
              for (std::size_t i = 0; i < adjacency.size(); ++i) {
                  if (adjacency.data()[i] < 0 || adjacency.data()[i] >= n) {
                      throw std::invalid_argument("an adjacency names a node out of range");
                  }
              }
              cd::CriticalLevels c = cd::critical_levels(
                  node_lo.data(), node_hi.data(), n, adjacency.data(),
                  static_cast<index_t>(adjacency.size() / 2), eps, margin);
              const std::size_t k = c.level.size();
              return nb::make_tuple(owned(std::move(c.level), {k}), owned(std::move(c.window), {k, 2}));
          },
          "node_lo"_a, "node_hi"_a, "adjacency"_a, "eps"_a, "margin"_a,
          "(levels, windows): the heights to look for mutex pairs at and each one's window "
          "of cut heights, sorted by (level, window).");

    m.def("sweeps_mutex_pairs",
          [](std::vector<const cd::Sweep*> sweeps, double eps, double margin,
             std::optional<nb::callable> check) {
              // sweep_mutex_pairs of each sweep in turn (`check` before each), in one list.
              std::vector<double> a, b, window;
              std::vector<index_t> found_in;
              for (std::size_t k = 0; k < sweeps.size(); ++k) {
                  if (check) (*check)();
                  cd::PointPairs p;
                  {
                      nb::gil_scoped_release release;
                      p = cd::sweep_mutex_pairs(*sweeps[k], eps, margin);
                  }
                  a.insert(a.end(), p.a.begin(), p.a.end());
                  b.insert(b.end(), p.b.begin(), p.b.end());
                  window.insert(window.end(), p.window.begin(), p.window.end());
                  found_in.resize(a.size() / 2, static_cast<index_t>(k));
              }
              const std::size_t n = found_in.size();
              return nb::make_tuple(owned(std::move(a), {n, 2}), owned(std::move(b), {n, 2}),
                                    owned(std::move(window), {n, 2}),
                                    owned(std::move(found_in), {n}));
          },
          "sweeps"_a, "eps"_a, "margin"_a, "check"_a.none(),
          "(points_a, points_b, windows, sweep): each sweep's epsilon-mutex point pairs in turn "
          "(each at its node interval's middle, only neighbours along a level; `check` "
          "called before each sweep), their cut windows, and the sweep that found each.");

    m.def("activate_pairs",
          [](const cd::Sweep& s, In<double> cost, In<index_t> nodes_a, In<index_t> nodes_b,
             In<double> windows, double tolerance,
             nb::ndarray<std::uint8_t, nb::c_contig, nb::device::cpu> active) {
              const std::size_t n_chords = s.chord_length.size();
              check_rows(cost.size(), n_chords, "cost and chords");
              check_rows(active.size(), n_chords, "active and chords");
              check_rows(nodes_a.size(), nodes_b.size(), "nodes_a and nodes_b");
              check_rows(windows.size(), 2 * nodes_a.size(), "windows and pairs");
              check_nodes(s, nodes_a);
              check_nodes(s, nodes_b);
              auto separable = cd::activate_pairs(s, cost.data(), nodes_a.data(), nodes_b.data(),
                                                  windows.data(),
                                                  static_cast<index_t>(nodes_a.size()),
                                                  tolerance, active.data());
              return owned(std::move(separable), {nodes_a.size()});
          },
          "sweep"_a, "cost"_a, "nodes_a"_a, "nodes_b"_a, "windows"_a, "tolerance"_a,
          "active"_a,
          "Marks in `active` the cheapest separating chord on each branch of each pair "
          "within its window; returns which pairs some chord separates.");

    m.def("cover_rows",
          [](std::vector<const cd::Sweep*> sweeps, std::vector<In<index_t>> nodes_a,
             std::vector<In<index_t>> nodes_b, std::vector<In<index_t>> column_of,
             index_t n_cols, index_t max_entries) {
              const std::size_t k = sweeps.size();
              if (nodes_a.size() != k || nodes_b.size() != k || column_of.size() != k) {
                  throw std::invalid_argument("one array of nodes and columns per sweep");
              }
              const std::size_t n_pairs = k ? nodes_a[0].size() : 0;
              std::vector<const index_t*> pa, pb, pc;
              for (std::size_t i = 0; i < k; ++i) {
                  check_rows(nodes_a[i].size(), n_pairs, "nodes_a of every sweep");
                  check_rows(nodes_b[i].size(), n_pairs, "nodes_b of every sweep");
                  check_rows(column_of[i].size(), sweeps[i]->chord_length.size(),
                             "column_of and chords");
                  check_nodes(*sweeps[i], nodes_a[i]);
                  check_nodes(*sweeps[i], nodes_b[i]);
                  for (std::size_t c = 0; c < column_of[i].size(); ++c) {
                      if (column_of[i].data()[c] >= n_cols) {
                          throw std::invalid_argument("a column index is out of range");
                      }
                  }
                  pa.push_back(nodes_a[i].data());
                  pb.push_back(nodes_b[i].data());
                  pc.push_back(column_of[i].data());
              }
              cd::SparseRows rows;
              {
                  nb::gil_scoped_release release;
                  rows = cd::cover_rows(sweeps, cd::climbs(sweeps, pc), pa, pb, pc,
                                        static_cast<index_t>(n_pairs), n_cols, max_entries);
              }
              const std::size_t nnz = rows.indices.size();
              const std::size_t n_rows = rows.indptr.size();
              const std::size_t n_pairs_out = rows.row_of.size();
              return nb::make_tuple(owned(std::move(rows.indptr), {n_rows}),
                                    owned(std::move(rows.indices), {nnz}),
                                    owned(std::move(rows.row_of), {n_pairs_out}));
          },
          "sweeps"_a, "nodes_a"_a, "nodes_b"_a, "column_of"_a, "n_cols"_a, "max_entries"_a,
          "(indptr, indices, row_of): the sorted columns whose chord alone separates a "
          "pair, over all sweeps (column_of[k][chord] is -1 for chords that are no column), "
          "and each pair's row: a pair in the same two nodes of every sweep as an earlier "
          "one shares its row. CoverTooLarge past max_entries entries.");

    nb::class_<cd::Candidates>(m, "Candidates")
        .def(nb::init<double>(), "tolerance"_a)
        .def("add_sweep",
             [](cd::Candidates& c, const cd::Sweep& s, std::optional<In<double>> cost,
                std::optional<In<bool>> blocked) {
                 const std::size_t m = s.chord_length.size();
                 std::vector<double> chord_cost = s.chord_length;
                 std::vector<std::uint8_t> flags(m, 0);
                 if (cost) {
                     check_rows(cost->size(), m, "cost and chords");
                     chord_cost.assign(cost->data(), cost->data() + m);
                 }
                 if (blocked) {
                     check_rows(blocked->size(), m, "blocked and chords");
                     const auto* b = reinterpret_cast<const std::uint8_t*>(blocked->data());
                     flags.assign(b, b + m);
                 }
                 return c.add_sweep(&s, std::move(chord_cost), std::move(flags));
             },
             "sweep"_a, "cost"_a.none(), "blocked"_a.none(), nb::keep_alive<1, 2>(),
             "Adds a sweep (kept alive with this object), its chords' costs (infinity where "
             "blocked; None: their lengths) and which chords may not be candidates (None: "
             "none); returns its index.")
        .def("find_direction", &cd::Candidates::find_direction, "dx"_a, "dy"_a, "tolerance"_a,
             "The first sweep whose direction is within `tolerance` of (dx, dy) (the cross "
             "product's size), or -1.")
        .def("activate_pairs",
             [](cd::Candidates& c, In<index_t> direction, In<double> a, In<double> b,
                In<double> windows, std::optional<nb::callable> check) {
                 const index_t n = point_rows(a, "points_a");
                 check_rows(static_cast<std::size_t>(point_rows(b, "points_b")),
                            static_cast<std::size_t>(n), "points_a and points_b");
                 check_rows(direction.size(), static_cast<std::size_t>(n), "directions and pairs");
                 check_rows(windows.size(), 2 * static_cast<std::size_t>(n), "windows and pairs");
                 auto ok = c.activate_pairs(direction.data(), a.data(), b.data(), windows.data(),
                                            n, [&] { if (check) (*check)(); });
                 return owned(std::move(ok), {static_cast<std::size_t>(n)});
             },
             "direction"_a, "points_a"_a, "points_b"_a, "windows"_a, "check"_a.none(),
             "Makes candidates of the cheapest chords separating each pair in its window, in "
             "the sweep that found it; returns which pairs some chord separates at all.")
        .def("activate_from",
             [](cd::Candidates& c, In<double> corners) {
                 c.activate_from(corners.data(), point_rows(corners, "corners"));
             },
             "corners"_a, "Makes candidates of the chords out of `corners`, in every sweep.")
        .def("refresh",
             [](cd::Candidates& c) {
                 cd::CandidateColumns f = c.refresh();
                 const std::size_t k = f.length.size();
                 return nb::make_tuple(owned(std::move(f.segment), {k, 2, 2}),
                                       owned(std::move(f.length), {k}),
                                       owned(std::move(f.cost), {k}),
                                       owned(std::move(f.direction), {k, 2}));
             },
             "(segments, lengths, costs, directions) of the candidates, frozen as the "
             "columns of the rows to come.")
        .def("rows",
             [](cd::Candidates& c, In<double> a, In<double> b, std::optional<In<index_t>> pairs,
                index_t max_entries, index_t block, std::optional<nb::callable> check) {
                 const index_t n = point_rows(a, "points_a");
                 check_rows(static_cast<std::size_t>(point_rows(b, "points_b")),
                            static_cast<std::size_t>(n), "points_a and points_b");
                 if (block < 1) throw std::invalid_argument("block must be positive");
                 cd::SparseRows rows = c.rows(
                     a.data(), b.data(), n, pairs ? pairs->data() : nullptr,
                     pairs ? static_cast<index_t>(pairs->size()) : 0, max_entries, block,
                     [&] { if (check) (*check)(); });
                 const std::size_t nnz = rows.indices.size(), n_rows = rows.indptr.size(),
                                   n_of = rows.row_of.size();
                 return nb::make_tuple(owned(std::move(rows.indptr), {n_rows}),
                                       owned(std::move(rows.indices), {nnz}),
                                       owned(std::move(rows.row_of), {n_of}));
             },
             "points_a"_a, "points_b"_a, "pairs"_a.none(), "max_entries"_a, "block"_a,
             "check"_a.none(),
             "(indptr, indices, row_of): the cover's rows of `pairs` (all when None) over the "
             "frozen columns, `block` pairs at a time; the points only ever grow by "
             "appending. CoverTooLarge past max_entries entries.")
        .def("separated",
             [](cd::Candidates& c, In<double> a, In<double> b, In<index_t> columns,
                std::optional<nb::callable> check) {
                 const index_t n = point_rows(a, "points_a");
                 check_rows(static_cast<std::size_t>(point_rows(b, "points_b")),
                            static_cast<std::size_t>(n), "points_a and points_b");
                 std::vector<std::uint8_t> out =
                     c.separated(a.data(), b.data(), n, columns.data(),
                                 static_cast<index_t>(columns.size()), [&] { if (check) (*check)(); });
                 return owned(std::move(out), {static_cast<std::size_t>(n)});
             },
             "points_a"_a, "points_b"_a, "columns"_a, "check"_a.none(),
             "(P,) uint8: the pairs that some of `columns` (frozen column numbers) alone "
             "separates; the points only ever grow by appending.")
        .def_prop_ro("n_sweeps", &cd::Candidates::n_sweeps)
        .def_prop_ro("n_columns", &cd::Candidates::n_columns);

    // CSR rows (sorted 32-bit columns): a selection of them, and which some columns cover.
    auto check_csr = [](const In<index_t>& indptr, const In<std::int32_t>& indices) {
        if (indptr.size() < 1 || indptr.data()[0] != 0 ||
            indptr.data()[indptr.size() - 1] != static_cast<index_t>(indices.size())) {
            throw std::invalid_argument("indptr must run from 0 to the number of entries");
        }
        for (std::size_t r = 1; r < indptr.size(); ++r) {
            if (indptr.data()[r] < indptr.data()[r - 1]) {
                throw std::invalid_argument("indptr must not decrease");
            }
        }
        return static_cast<index_t>(indptr.size()) - 1;
    };
    m.def("take_rows",
          [check_csr](In<index_t> indptr, In<std::int32_t> indices, In<index_t> rows) {
              const index_t n_rows = check_csr(indptr, indices);
              std::vector<index_t> out_ptr{0};
              std::vector<std::int32_t> out;
              for (std::size_t i = 0; i < rows.size(); ++i) {
                  const index_t r = rows.data()[i];
                  if (r < 0 || r >= n_rows) throw std::invalid_argument("a row is out of range");
                  out.insert(out.end(), indices.data() + indptr.data()[r],
                             indices.data() + indptr.data()[r + 1]);
                  out_ptr.push_back(static_cast<index_t>(out.size()));
              }
              const std::size_t n = out_ptr.size(), nnz = out.size();
              return nb::make_tuple(owned(std::move(out_ptr), {n}), owned(std::move(out), {nnz}));
          },
          "indptr"_a, "indices"_a, "rows"_a, "(indptr, indices) of only `rows`, in their order.");
    m.def("take_columns",
          [check_csr](In<index_t> indptr, In<std::int32_t> indices, index_t n_cols,
                      In<index_t> cols) {
              const index_t n_rows = check_csr(indptr, indices);
              std::vector<std::int32_t> position(n_cols, -1);
              for (std::size_t i = 0; i < cols.size(); ++i) {
                  const index_t c = cols.data()[i];
                  if (c < 0 || c >= n_cols) throw std::invalid_argument("a column is out of range");
                  position[c] = static_cast<std::int32_t>(i);
              }
              std::vector<index_t> out_ptr{0};
              std::vector<std::int32_t> out;
              for (index_t r = 0; r < n_rows; ++r) {
                  for (index_t i = indptr.data()[r]; i < indptr.data()[r + 1]; ++i) {
                      const std::int32_t c = indices.data()[i];
                      if (c < 0 || c >= n_cols) throw std::invalid_argument("an entry's column is out of range");
                      if (position[c] >= 0) out.push_back(position[c]);
                  }
                  out_ptr.push_back(static_cast<index_t>(out.size()));
              }
              const std::size_t n = out_ptr.size(), nnz = out.size();
              return nb::make_tuple(owned(std::move(out_ptr), {n}), owned(std::move(out), {nnz}));
          },
          "indptr"_a, "indices"_a, "n_cols"_a, "cols"_a,
          "(indptr, indices) of only the columns `cols`, numbered 0, 1, ... in their order.");
    m.def("by_column",
          [check_csr](In<index_t> indptr, In<std::int32_t> indices, index_t n_cols) {
              const index_t n_rows = check_csr(indptr, indices);
              std::vector<std::int32_t> start(n_cols + 1, 0);
              for (std::size_t i = 0; i < indices.size(); ++i) {
                  const std::int32_t c = indices.data()[i];
                  if (c < 0 || c >= n_cols) throw std::invalid_argument("an entry's column is out of range");
                  ++start[c + 1];
              }
              for (index_t c = 0; c < n_cols; ++c) start[c + 1] += start[c];
              std::vector<std::int32_t> rows(indices.size());
              std::vector<std::int32_t> fill(start.begin(), start.end() - 1);
              for (index_t r = 0; r < n_rows; ++r) {  // each column's rows in order
                  for (index_t i = indptr.data()[r]; i < indptr.data()[r + 1]; ++i) {
                      rows[fill[indices.data()[i]]++] = static_cast<std::int32_t>(r);
                  }
              }
              const std::size_t n = start.size(), nnz = rows.size();
              return nb::make_tuple(owned(std::move(start), {n}), owned(std::move(rows), {nnz}));
          },
          "indptr"_a, "indices"_a, "n_cols"_a,
          "(start, rows), 32-bit: the rows of each column, increasing, column c's being "
          "rows[start[c]:start[c + 1]].");
    m.def("rows_covered",
          [check_csr](In<index_t> indptr, In<std::int32_t> indices, In<index_t> columns,
                      index_t n_cols) {
              const index_t n_rows = check_csr(indptr, indices);
              std::vector<std::uint8_t> chosen(n_cols, 0), out(n_rows, 0);
              for (std::size_t i = 0; i < columns.size(); ++i) {
                  const index_t c = columns.data()[i];
                  if (c < 0 || c >= n_cols) throw std::invalid_argument("a column is out of range");
                  chosen[c] = 1;
              }
              for (index_t r = 0; r < n_rows; ++r) {
                  for (index_t i = indptr.data()[r]; i < indptr.data()[r + 1] && !out[r]; ++i) {
                      const std::int32_t c = indices.data()[i];
                      if (c < 0 || c >= n_cols) throw std::invalid_argument("a column is out of range");
                      out[r] = chosen[c];
                  }
              }
              return owned(std::move(out), {static_cast<std::size_t>(n_rows)});
          },
          "indptr"_a, "indices"_a, "columns"_a, "n_cols"_a,
          "(R,) 0/1: the rows that some of `columns` covers.");

    m.def("binary_contours",
          [](In<std::uint8_t> image) {
              if (image.ndim() != 2 || image.shape(0) < 2 || image.shape(1) < 2) {
                  throw std::invalid_argument("the image must be a 2-D array, 2 x 2 at least");
              }
              cd::Contours c;
              {
                  nb::gil_scoped_release release;
                  c = cd::binary_contours(image.data(), static_cast<index_t>(image.shape(0)),
                                          static_cast<index_t>(image.shape(1)));
              }
              const std::size_t n = c.points.size() / 2, k = c.start.size();
              return nb::make_tuple(owned(std::move(c.points), {n, 2}), owned(std::move(c.start), {k}));
          },
          "image"_a,
          "(points, start): the 0.5 level lines of a 0/1 image as (row, column) points, "
          "contour i being points[start[i]:start[i+1]], exactly as "
          "skimage.measure.find_contours(image, 0.5, positive_orientation='high') gives them.");

    // A cover's rows as sorted column lists (CSR without values): the number of rows,
    // after checking that every column is in range and each row's are sorted and unique.
    auto check_cover_rows = [](const In<index_t>& indptr, const In<std::int32_t>& indices,
                               index_t n_cols) {
        if (indptr.size() < 1) throw std::invalid_argument("indptr needs at least one entry");
        const std::size_t n_rows = indptr.size() - 1;
        if (indptr.data()[0] != 0 || indptr.data()[n_rows] != static_cast<index_t>(indices.size())) {
            throw std::invalid_argument("indptr must run from 0 to the number of entries");
        }
        for (std::size_t r = 0; r < n_rows; ++r) {
            if (indptr.data()[r + 1] < indptr.data()[r]) {
                throw std::invalid_argument("indptr must not decrease");
            }
            for (index_t i = indptr.data()[r]; i < indptr.data()[r + 1]; ++i) {
                const std::int32_t c = indices.data()[i];
                if (c < 0 || c >= n_cols || (i > indptr.data()[r] && c <= indices.data()[i - 1])) {
                    throw std::invalid_argument("row columns must be sorted, unique, in range");
                }
            }
        }
        return n_rows;
    };
    m.def("reduce_cover",
          [check_cover_rows](In<index_t> indptr, In<std::int32_t> indices, index_t n_cols,
                             In<double> cost) {
              const std::size_t n_rows = check_cover_rows(indptr, indices, n_cols);
              check_rows(cost.size(), static_cast<std::size_t>(n_cols), "cost");
              cd::Reduced r;
              {
                  nb::gil_scoped_release release;
                  r = cd::reduce_cover(indptr.data(), indices.data(),
                                       static_cast<index_t>(n_rows), n_cols, cost.data());
              }
              const std::size_t nr = r.rows.size(), nc = r.cols.size();
              return nb::make_tuple(owned(std::move(r.rows), {nr}), owned(std::move(r.cols), {nc}));
          },
          "indptr"_a, "indices"_a, "n_cols"_a, "cost"_a,
          "(rows, cols) left after duplicate and dominance removal of a 0/1 matrix given "
          "as sorted column lists (32-bit columns).");

    // The roundings of a reduced cover: its rows (as reduce_cover takes them), held both ways.
    auto matrix_of = [check_cover_rows](const In<index_t>& indptr, const In<std::int32_t>& indices,
                                        index_t n_cols) {
        const std::size_t n_rows = check_cover_rows(indptr, indices, n_cols);
        return cd::cover_matrix(indptr.data(), indices.data(), static_cast<index_t>(n_rows), n_cols);
    };
    auto as_array = [](std::vector<index_t>&& v) {
        const std::size_t n = v.size();
        return owned(std::move(v), {n});
    };
    m.def("round_cover",
          [matrix_of, as_array](In<index_t> indptr, In<std::int32_t> indices, index_t n_cols,
                                In<double> cost, In<double> x, In<index_t> known) {
              const cd::CoverMatrix mat = matrix_of(indptr, indices, n_cols);
              check_rows(cost.size(), static_cast<std::size_t>(mat.n_cols), "cost");
              check_rows(x.size(), static_cast<std::size_t>(mat.n_cols), "x");
              for (std::size_t i = 0; i < known.size(); ++i) {
                  if (known.data()[i] < 0 || known.data()[i] >= mat.n_cols) {
                      throw std::invalid_argument("a known column is out of range");
                  }
              }
              std::vector<std::vector<index_t>> covers;
              {
                  nb::gil_scoped_release release;
                  covers.push_back(cd::lp_order_cover(mat, cost.data(), x.data()));
                  covers.push_back(cd::ratio_greedy_cover(mat, cost.data(), {}));
                  if (known.size()) {
                      covers.push_back(cd::ratio_greedy_cover(
                          mat, cost.data(),
                          std::vector<index_t>(known.data(), known.data() + known.size())));
                  }
                  for (auto& c : covers) c = cd::improve_cover(mat, cost.data(), std::move(c));
              }
              nb::list out;
              for (auto& c : covers) out.append(as_array(std::move(c)));
              return out;
          },
          "indptr"_a, "indices"_a, "n_cols"_a, "cost"_a, "x"_a, "known"_a,
          "[covers]: the LP-order rounding, Chvatal's greedy and (with `known` columns) "
          "that greedy after them, each improved by single drops and swaps.");
    m.def("lp_order_cover",
          [matrix_of, as_array](In<index_t> indptr, In<std::int32_t> indices, index_t n_cols,
                                In<double> cost, In<double> x) {
              const cd::CoverMatrix mat = matrix_of(indptr, indices, n_cols);
              check_rows(cost.size(), static_cast<std::size_t>(mat.n_cols), "cost");
              check_rows(x.size(), static_cast<std::size_t>(mat.n_cols), "x");
              return as_array(cd::lp_order_cover(mat, cost.data(), x.data()));
          },
          "indptr"_a, "indices"_a, "n_cols"_a, "cost"_a, "x"_a,
          "The paper's rounding of the LP solution `x`: columns by decreasing value until "
          "every row is covered, then those the others cover dropped.");
    m.def("cover_blocks",
          [matrix_of](In<index_t> indptr, In<std::int32_t> indices, index_t n_cols) {
              return cd::cover_blocks(matrix_of(indptr, indices, n_cols));
          },
          "indptr"_a, "indices"_a, "n_cols"_a,
          "Independent sub-covers: components of the row-column graph.");

    m.def("boundary_depths",
          [](In<double> coords, In<index_t> offsets, double spacing,
             index_t exact_hull_vertices) {
              const index_t n_rings = check_rings(coords, offsets, 2);
              if (!(spacing > 0)) throw std::invalid_argument("spacing must be positive");
              cd::BoundaryDepths d = cd::boundary_depths(coords.data(), offsets.data(), n_rings,
                                                         spacing, exact_hull_vertices);
              const std::size_t n = d.depth.size();
              return nb::make_tuple(owned(std::move(d.depth), {n}),
                                    owned(std::move(d.points), {n, 2}),
                                    owned(std::move(d.normal), {n, 2}),
                                    owned(std::move(d.edge), {n}));
          },
          "coords"_a, "offsets"_a, "spacing"_a, "exact_hull_vertices"_a,
          "(depth, points, normal, edge): the boundary of the polygon whose closed rings "
          "(outer first) are coords[offsets[r]:offsets[r+1]], sampled at `spacing`, each "
          "sample's depth below the outer ring's hull, that hull edge's unit normal and "
          "index (empty for a hull of no area).");

    m.def("slide_cut",
          [](In<double> behind, In<double> part, In<double> cut, In<double> far,
             double union_depth, double limit, double tol, double spacing,
             index_t exact_hull_vertices, double tolerance, index_t evals) -> nb::object {
              const auto ring = [](const In<double>& r, const char* name) {
                  if (point_rows(r, name) < 4) {
                      throw std::invalid_argument(std::string(name) + " must be a closed ring");
                  }
                  return std::vector<double>(r.data(), r.data() + r.size());
              };
              if (cut.size() != 4 || far.size() != 4) {
                  throw std::invalid_argument("cut and far must be (2, 2) segments");
              }
              const std::vector<double> b = ring(behind, "behind"), p = ring(part, "part");
              const cd::SlideSettings settings{limit, tol, spacing, exact_hull_vertices,
                                               tolerance, evals};
              std::optional<cd::Slid> s;
              {
                  nb::gil_scoped_release release;
                  s = cd::slide_cut(b, p, cut.data(), far.data(), union_depth, settings);
              }
              if (!s) return nb::none();
              const std::size_t ng = s->grown.size() / 2, nr = s->rest.size() / 2;
              return nb::make_tuple(owned(std::vector<double>(s->chord, s->chord + 4), {2, 2}),
                                    owned(std::move(s->grown), {ng, 2}), s->grown_depth,
                                    owned(std::move(s->rest), {nr, 2}), s->rest_depth);
          },
          "behind"_a, "part"_a, "cut"_a, "far"_a, "union_depth"_a, "limit"_a, "tol"_a,
          "spacing"_a, "exact_hull_vertices"_a, "tolerance"_a, "evals"_a,
          "(chord, grown ring, its depth, rest ring, its depth) of `cut` slid from `behind` "
          "into `part` towards `far` (closed rings, (n, 2)), or None (slide.hpp).");

    m.def("shift_joins",
          [](In<double> boundary, In<double> xy, In<index_t> ring_start, In<index_t> part_start,
             In<double> depths, In<double> segments, In<double> lengths, In<double> directions,
             double spacing, double limit, double tol, index_t exact_hull_vertices,
             double slide_tolerance, index_t slide_evals, double room, bool closed_only) {
              const cd::PartRings given = part_rings(xy, ring_start, part_start);
              check_rows(depths.size(), static_cast<std::size_t>(given.n_parts), "depths");
              const std::size_t k = lengths.size();
              check_rows(segments.size(), 4 * k, "segments");
              check_rows(directions.size(), 2 * k, "directions");
              if (boundary.size() % 4 != 0) throw std::invalid_argument("boundary must be (E, 2, 2)");
              if (!(spacing > 0)) throw std::invalid_argument("spacing must be positive");
              const cd::ChainSettings settings{spacing, limit, tol, exact_hull_vertices,
                                               slide_tolerance, slide_evals, room, closed_only};
              cd::ShiftedChains r;
              {
                  nb::gil_scoped_release release;
                  r = cd::shift_joins(copied(boundary), part_lists(given), copied(depths),
                                      copied(segments), copied(lengths), copied(directions),
                                      settings);
              }
              const std::size_t n = r.depths.size(), left = r.lengths.size();
              return nb::make_tuple(flat_parts_tuple(r.parts), owned(std::move(r.depths), {n}),
                                    owned(std::move(r.segments), {left, 2, 2}),
                                    owned(std::move(r.lengths), {left}),
                                    owned(std::move(r.directions), {left, 2}), r.joined, r.moved);
          },
          "boundary"_a, "xy"_a, "ring_start"_a, "part_start"_a, "depths"_a, "segments"_a,
          "lengths"_a, "directions"_a, "spacing"_a, "limit"_a, "tol"_a, "exact_hull_vertices"_a,
          "slide_tolerance"_a, "slide_evals"_a, "room"_a, "closed_only"_a,
          "((xy, ring_start, part_start), depths, segments, lengths, directions, joined, "
          "moved): the parts (flat rings) and cuts after the chain walk, and how many parts "
          "it removed and cuts it slid (chains.hpp; planar/merging.py's shift_joins).");

    m.def("locate_in_parts",
          [](In<double> xy, In<index_t> ring_start, In<index_t> part_start, In<double> points) {
              const cd::PartRings parts = part_rings(xy, ring_start, part_start);
              const index_t n = point_rows(points, "points");
              std::vector<index_t> out;
              {
                  nb::gil_scoped_release release;
                  out = cd::locate_in_parts(parts, points.data(), n);
              }
              return owned(std::move(out), {static_cast<std::size_t>(n)});
          },
          "xy"_a, "ring_start"_a, "part_start"_a, "points"_a,
          "(N,) int64: the part whose interior holds each point, -1 where none does (a "
          "point on a part's boundary is not in it), as shapely.contains_xy (parts.hpp).");

    m.def("cut_owners",
          [](In<double> xy, In<index_t> ring_start, In<index_t> part_start, In<double> segments,
             double offset) {
              const cd::PartRings given = part_rings(xy, ring_start, part_start);
              if (segments.size() % 4 != 0) throw std::invalid_argument("segments must be (K, 2, 2)");
              const std::size_t k = segments.size() / 4;
              std::vector<index_t> out;
              {
                  nb::gil_scoped_release release;
                  out = cd::cut_owners(part_lists(given), copied(segments), offset);
              }
              return owned(std::move(out), {k, 2});
          },
          "xy"_a, "ring_start"_a, "part_start"_a, "segments"_a, "offset"_a,
          "(K, 2) int64: the part on either side of each cut (points `offset` beside its "
          "midpoint, as locate_in_parts finds them), -1 where none is (parts.hpp).");

    m.def("part_areas",
          [](In<double> xy, In<index_t> ring_start, In<index_t> part_start) {
              const cd::PartRings parts = part_rings(xy, ring_start, part_start);
              return owned(cd::part_areas(parts), {static_cast<std::size_t>(parts.n_parts)});
          },
          "xy"_a, "ring_start"_a, "part_start"_a,
          "(P,) float: each part's area as GEOS measures a polygon's (parts.hpp).");

    m.def("segment_distances",
          [](In<double> points, In<double> segments) {
              const index_t n = point_rows(points, "points");
              if (segments.size() % 4 != 0) {
                  throw std::invalid_argument("segments must be (K, 2, 2)");
              }
              const index_t k = static_cast<index_t>(segments.size() / 4);
              std::vector<double> out;
              {
                  nb::gil_scoped_release release;
                  out = cd::segment_distances(points.data(), n, segments.data(), k);
              }
              return owned(std::move(out), {static_cast<std::size_t>(n)});
          },
          "points"_a, "segments"_a,
          "(N,) float: the distance from each point to the nearest segment (infinity for "
          "none), as shapely.distance to their lines (parts.hpp).");

    m.def("join_rings",
          [](In<double> a, In<double> b, double spacing, index_t exact_hull_vertices)
              -> nb::object {
              if (point_rows(a, "a") < 4 || point_rows(b, "b") < 4) {
                  throw std::invalid_argument("a and b must be closed rings");
              }
              if (!(spacing >= 0)) throw std::invalid_argument("spacing must be 0 or more");
              std::optional<std::vector<double>> j;
              double depth = std::numeric_limits<double>::quiet_NaN();
              {
                  nb::gil_scoped_release release;
                  j = cd::join_rings(std::vector<double>(a.data(), a.data() + a.size()),
                                     std::vector<double>(b.data(), b.data() + b.size()));
                  if (j && spacing > 0) depth = cd::clockwise_depth(*j, spacing, exact_hull_vertices);
              }
              if (!j) return nb::none();
              const std::size_t n = j->size() / 2;
              return nb::make_tuple(owned(std::move(*j), {n, 2}), depth);
          },
          "a"_a, "b"_a, "spacing"_a, "exact_hull_vertices"_a,
          "(ring, depth): the union of two closed rings that share a stretch of boundary, "
          "counter-clockwise (n, 2), and its depth concavity sampled at `spacing` (NaN for "
          "spacing 0: not measured); None where they share none or would touch at a vertex "
          "too (slide.hpp).");

    m.def("face_depths",
          [](In<double> xy, In<index_t> ring_node, In<index_t> ring_start, In<index_t> face_start,
             double spacing, index_t exact_hull_vertices) {
              if (!(spacing > 0)) throw std::invalid_argument("spacing must be positive");
              const index_t n_nodes = point_rows(xy, "xy");
              const index_t n_faces = static_cast<index_t>(face_start.size()) - 1;
              const index_t n_rings = static_cast<index_t>(ring_start.size()) - 1;
              if (n_faces < 0 || n_rings < 0 || face_start.data()[0] != 0 ||
                  face_start.data()[n_faces] != n_rings || ring_start.data()[0] != 0 ||
                  ring_start.data()[n_rings] != static_cast<index_t>(ring_node.size())) {
                  throw std::invalid_argument("faces must be given as split_faces gives them");
              }
              for (std::size_t i = 0; i < ring_node.size(); ++i) {
                  if (ring_node.data()[i] < 0 || ring_node.data()[i] >= n_nodes) {
                      throw std::invalid_argument("a ring names a node that does not exist");
                  }
              }
              cd::FaceDepths d;
              {
                  nb::gil_scoped_release release;
                  d = cd::face_depths(xy.data(), ring_node.data(), ring_start.data(),
                                      face_start.data(), n_faces, spacing, exact_hull_vertices);
              }
              const std::size_t n = d.depth.size();
              return nb::make_tuple(owned(std::move(d.depth), {n}), owned(std::move(d.point), {n, 2}),
                                    owned(std::move(d.normal), {n, 2}));
          },
          "xy"_a, "ring_node"_a, "ring_start"_a, "face_start"_a, "spacing"_a,
          "exact_hull_vertices"_a,
          "(depth, point, normal): each face's deepest boundary sample below its hull (as "
          "boundary_depths measures it), the first of equal depths; 0 and NaN where the "
          "hull has no area.");

    m.def("split_faces",
          [](In<double> coords, In<index_t> offsets, In<double> chords, double snap,
             double extend) {
              const index_t n_rings = check_rings(coords, offsets, 0);
              if (chords.ndim() != 3 || chords.shape(1) != 2 || chords.shape(2) != 2) {
                  throw std::invalid_argument("chords must be a (k, 2, 2) array");
              }
              cd::Faces f;
              {
                  nb::gil_scoped_release release;
                  f = cd::split_faces(coords.data(), offsets.data(), n_rings, chords.data(),
                                      static_cast<index_t>(chords.shape(0)), snap, extend);
              }
              const std::size_t n_area = f.area.size();
              nb::object area = nb::cast(owned(std::move(f.area), {n_area}));
              return faces_tuple(std::move(f), area);
          },
          "coords"_a, "offsets"_a, "chords"_a, "snap"_a, "extend"_a,
          "(node_xy, ring_node, ring_start, face_start, area): the faces inside the polygon "
          "of closed rings coords[offsets[r]:offsets[r+1]] (outer first) cut by the chords "
          "(k, 2, 2), largest first: face f's rings are ring_start[face_start[f]:"
          "face_start[f+1] + 1], each a closed ring of nodes, outer counter-clockwise then "
          "holes clockwise.");

    m.def("split_in_two",
          [](In<double> coords, In<index_t> offsets, In<double> a, In<double> b, double snap,
             double extend, double tol, double spacing, index_t exact_hull_vertices)
              -> nb::object {
              const index_t n_rings = check_rings(coords, offsets, 1);
              if (a.size() != 2 || b.size() != 2) throw std::invalid_argument("a and b must be points");
              if (!(spacing > 0)) throw std::invalid_argument("spacing must be positive");
              std::optional<cd::TwoPieces> t;
              {
                  nb::gil_scoped_release release;
                  t = cd::split_in_two(coords.data(), offsets.data(), n_rings, a.data(), b.data(),
                                       snap, extend, tol, spacing, exact_hull_vertices);
              }
              if (!t) return nb::none();
              return faces_tuple(std::move(t->faces), nb::cast(owned(std::move(t->depth), {2})));
          },
          "coords"_a, "offsets"_a, "a"_a, "b"_a, "snap"_a, "extend"_a, "tol"_a, "spacing"_a,
          "exact_hull_vertices"_a,
          "(node_xy, ring_node, ring_start, face_start, depths): the two faces (as "
          "split_faces gives them) that the chord a-b cuts the polygon into, and their "
          "depths; None where it is shorter than tol, leaves the polygon, runs along its "
          "boundary or does not cut it in two (recut.hpp).");

    m.def("refine_cuts",
          [](In<double> xy, In<index_t> ring_start, In<index_t> part_start, In<double> depths,
             In<double> segments, In<double> lengths, In<double> directions, In<double> vertices,
             In<index_t> edges, In<double> concavity, In<index_t> extremes, double eps_abs,
             double spacing, double limit, double scale, double snap, double extend,
             index_t exact_hull_vertices, double slide_fraction, double gain,
             double minima_strength) {
              const cd::PartRings given = part_rings(xy, ring_start, part_start);
              check_rows(depths.size(), static_cast<std::size_t>(given.n_parts), "depths");
              const std::size_t k = lengths.size();
              check_rows(segments.size(), 4 * k, "segments");
              check_rows(directions.size(), 2 * k, "directions");
              const index_t n_vertices = point_rows(vertices, "vertices");
              check_rows(concavity.size(), static_cast<std::size_t>(n_vertices), "concavity");
              if (edges.size() % 2 != 0) throw std::invalid_argument("edges must be (E, 2)");
              for (std::size_t i = 0; i < edges.size(); ++i) {
                  if (edges.data()[i] < 0 || edges.data()[i] >= n_vertices) {
                      throw std::invalid_argument("an edge names a vertex that does not exist");
                  }
              }
              for (std::size_t i = 0; i < extremes.size(); ++i) {
                  if (extremes.data()[i] < 0 || extremes.data()[i] >= n_vertices) {
                      throw std::invalid_argument("an extreme names a vertex that does not exist");
                  }
              }
              if (!(spacing > 0)) throw std::invalid_argument("spacing must be positive");
              std::vector<cd::PartRingList> parts = part_lists(given);
              const cd::RefineBoundary boundary{
                  vertices.data(), n_vertices, edges.data(),
                  static_cast<index_t>(edges.size() / 2), concavity.data(), extremes.data(),
                  static_cast<index_t>(extremes.size())};
              const cd::RefineSettings settings{eps_abs, spacing, limit, scale, snap, extend,
                                                exact_hull_vertices, slide_fraction, gain,
                                                minima_strength};
              cd::Refined r;
              {
                  nb::gil_scoped_release release;
                  r = cd::refine_cuts(std::move(parts), copied(depths), copied(segments),
                                      copied(lengths), copied(directions), boundary, settings);
              }
              const std::size_t n_depths = r.depths.size();
              return nb::make_tuple(
                  flat_parts_tuple(r.parts), owned(std::move(r.depths), {n_depths}),
                  owned(std::move(r.segments), {k, 2, 2}), owned(std::move(r.lengths), {k}),
                  owned(std::move(r.directions), {k, 2}), r.moved, r.shift, r.tried);
          },
          "xy"_a, "ring_start"_a, "part_start"_a, "depths"_a, "segments"_a, "lengths"_a,
          "directions"_a, "vertices"_a, "edges"_a, "concavity"_a, "extremes"_a, "eps_abs"_a,
          "spacing"_a, "limit"_a, "scale"_a, "snap"_a, "extend"_a, "exact_hull_vertices"_a,
          "slide_fraction"_a, "gain"_a, "minima_strength"_a,
          "((xy, ring_start, part_start), depths, segments, lengths, directions, moved, "
          "shift, tried): the parts (flat rings, as locate_in_parts takes them) and cuts "
          "after refinement (refine.hpp; planar/refine.py).");

    m.def("merge_parts",
          [](In<double> xy, In<index_t> ring_start, In<index_t> part_start, In<double> depths,
             In<double> segments, In<double> lengths, In<double> limits, double offset,
             double spacing, index_t exact_hull_vertices) {
              const cd::PartRings given = part_rings(xy, ring_start, part_start);
              check_rows(depths.size(), static_cast<std::size_t>(given.n_parts), "depths");
              check_rows(segments.size(), 4 * lengths.size(), "segments");
              check_rows(limits.size(), lengths.size(), "limits");
              if (!(spacing > 0)) throw std::invalid_argument("spacing must be positive");
              cd::Merged r;
              {
                  nb::gil_scoped_release release;
                  r = cd::merge_parts(part_lists(given), copied(depths), copied(segments),
                                      copied(lengths), copied(limits), offset, spacing,
                                      exact_hull_vertices);
              }
              const std::size_t n = r.depths.size();
              return nb::make_tuple(flat_parts_tuple(r.parts), owned(std::move(r.depths), {n}),
                                    r.joined);
          },
          "xy"_a, "ring_start"_a, "part_start"_a, "depths"_a, "segments"_a, "lengths"_a,
          "limits"_a, "offset"_a, "spacing"_a, "exact_hull_vertices"_a,
          "((xy, ring_start, part_start), depths, joined): the parts (flat rings) after "
          "joining across the cuts while each union keeps its cut's limit, largest first "
          "(merge.hpp; planar/merging.py).");

    m.def("part_pairs",
          [](In<double> ring, In<double> directions, double eps, double margin,
             double pocket_factor, double start_spacing, double inset, double slide,
             index_t bisections, index_t max_span, std::optional<nb::callable> check) {
              const index_t n = point_rows(ring, "ring");
              if (n < 4 || ring.data()[0] != ring.data()[2 * n - 2] ||
                  ring.data()[1] != ring.data()[2 * n - 1]) {
                  throw std::invalid_argument(
                      "ring must be closed (its first point again at the end), of 4 points or more");
              }
              if (!(eps > 0)) throw std::invalid_argument("eps must be positive");
              const index_t n_dirs = point_rows(directions, "directions");
              if (n_dirs == 0) throw std::invalid_argument("directions must not be empty");
              const cd::PartPairSettings settings{
                  eps, margin, pocket_factor,
                  cd::PocketSettings{start_spacing, inset, slide, bisections, max_span}};
              return directed(cd::part_pairs(ring.data(), n, directions.data(), n_dirs, settings,
                                             [&] { if (check) (*check)(); }));
          },
          "ring"_a, "directions"_a, "eps"_a, "margin"_a, "pocket_factor"_a, "start_spacing"_a,
          "inset"_a, "slide"_a, "bisections"_a, "max_span"_a, "check"_a.none(),
          "(points_a, points_b, windows, direction_index): the mutex pairs of the part whose "
          "outer ring is `ring` (closed, counter-clockwise) in every direction and along its "
          "pockets, the part prepared as PlanarShape prepares a polygon (partpairs.hpp).");

    m.def("pocket_pairs",
          [](In<double> ring, In<double> directions, double eps, double factor,
             double start_spacing, double inset, double slide, index_t bisections,
             index_t max_span) {
              if (ring.ndim() != 2 || ring.shape(1) != 2 || ring.shape(0) < 3) {
                  throw std::invalid_argument("ring must be an (n, 2) array of 3 points or more");
              }
              if (!(eps > 0)) throw std::invalid_argument("eps must be positive");
              const index_t n_dirs = point_rows(directions, "directions");
              if (n_dirs == 0) throw std::invalid_argument("directions must not be empty");
              const cd::PocketSettings settings{start_spacing, inset, slide, bisections, max_span};
              cd::DirectedPairs p = cd::directed_pocket_pairs(
                  ring.data(), static_cast<index_t>(ring.shape(0)), directions.data(), n_dirs,
                  eps, factor, settings);
              return directed(std::move(p));
          },
          "ring"_a, "directions"_a, "eps"_a, "factor"_a, "start_spacing"_a, "inset"_a,
          "slide"_a, "bisections"_a, "max_span"_a,
          "(points_a, points_b, windows, direction_index): the (factor * eps)-mutex pairs "
          "along the pockets deeper than eps of the polygon whose outer ring "
          "(counter-clockwise, not closed) is `ring`, each given the direction nearest its "
          "own and its window of cut heights there (pockets.hpp).");

    m.def("cell_box",
          [](In<index_t> grid_index, In<index_t> cells) {
              if (grid_index.ndim() != 2) throw std::invalid_argument("grid_index must be (n, dim)");
              const index_t n = static_cast<index_t>(grid_index.shape(0));
              const index_t dim = static_cast<index_t>(grid_index.shape(1));
              for (std::size_t i = 0; i < cells.size(); ++i) {
                  if (cells.data()[i] < 0 || cells.data()[i] >= n) {
                      throw std::invalid_argument("a cell index is out of range");
                  }
              }
              if (cells.size() == 0) throw std::invalid_argument("cell_box needs a cell");
              cd::CellBox box;
              {
                  nb::gil_scoped_release release;
                  box = cd::cell_box(grid_index.data(), dim, cells.data(),
                                     static_cast<index_t>(cells.size()));
              }
              std::vector<std::size_t> shape(box.shape.begin(), box.shape.end());
              auto* mask = new std::vector<std::uint8_t>(std::move(box.mask));
              nb::capsule owner(mask, [](void* q) noexcept {
                  delete static_cast<std::vector<std::uint8_t>*>(q);
              });
              nb::ndarray<nb::numpy, bool> array(mask->data(), shape.size(), shape.data(), owner);
              return nb::make_tuple(array, owned(std::move(box.low), {static_cast<std::size_t>(dim)}));
          },
          "grid_index"_a, "cells"_a,
          "(mask, low): the bool mask of the cells' bounding box and its low corner.");

    m.def("column_ends",
          [](In<std::uint8_t> mask) {
              std::vector<index_t> shape(mask.ndim());
              for (std::size_t k = 0; k < mask.ndim(); ++k) shape[k] = static_cast<index_t>(mask.shape(k));
              std::vector<index_t> out;
              {
                  nb::gil_scoped_release release;
                  out = cd::column_ends(mask.data(), shape);
              }
              const std::size_t k = out.size();
              return owned(std::move(out), {k});
          },
          "mask"_a,
          "Row-major indices of the set cells that are the first or the last set cell of "
          "their line along every axis (the only possible vertices of their hull).");

    m.def("side_components",
          [](In<index_t> grid_index, In<index_t> shape, In<std::uint8_t> side) {
              const std::size_t dim = shape.size();
              if (grid_index.ndim() != 2 || grid_index.shape(1) != dim) {
                  throw std::invalid_argument("grid_index must be (n, len(shape))");
              }
              const index_t n = static_cast<index_t>(grid_index.shape(0));
              check_rows(side.size(), static_cast<std::size_t>(n), "side and cells");
              std::vector<index_t> box(shape.data(), shape.data() + dim);
              for (index_t i = 0; i < n; ++i) {
                  for (std::size_t k = 0; k < dim; ++k) {
                      const index_t at = grid_index.data()[i * dim + k];
                      if (at < 0 || at >= box[k]) throw std::invalid_argument("a cell lies outside the box");
                  }
              }
              index_t count = 0;
              std::vector<index_t> label;
              {
                  nb::gil_scoped_release release;
                  label = cd::side_components(grid_index.data(), n, box, side.data(), count);
              }
              return nb::make_tuple(count, owned(std::move(label), {static_cast<std::size_t>(n)}));
          },
          "grid_index"_a, "shape"_a, "side"_a,
          "(count, label): components of face-adjacent cells on the same side, numbered by "
          "their lowest cell.");

    m.def("hull_band_max", &band_max<float>, "values"_a, "normals"_a, "offsets"_a, "axes"_a,
          "shape"_a, "start"_a, "tol_out"_a, "inner"_a, "tol_in"_a);
    m.def("hull_band_max", &band_max<double>, "values"_a, "normals"_a, "offsets"_a, "axes"_a,
          "shape"_a, "start"_a, "tol_out"_a, "inner"_a, "tol_in"_a,
          "(value, flat): the largest positive value at the lattice points of a box (axes: "
          "each axis's coordinates in turn; the box at `start` in `values`) inside the "
          "hull {normals x + offsets <= tol_out} and, with `inner`, not inside "
          "{... <= tol_in}; flat is its row-major index in the box, -1 if none.");

    nb::class_<cd::NearestPoints>(m, "NearestPoints",
                                  "The nearest of a fixed set of points in the plane.")
        .def("__init__",
             [](cd::NearestPoints* self, In<double> points) {
                 if (points.ndim() != 2 || points.shape(1) != 2) {
                     throw std::invalid_argument("points must be an (n, 2) array");
                 }
                 new (self) cd::NearestPoints(points.data(), static_cast<index_t>(points.shape(0)));
             },
             "points"_a)
        .def("query",
             [](const cd::NearestPoints& tree, In<double> queries) {
                 if (queries.size() % 2) throw std::invalid_argument("queries must be (n, 2)");
                 const std::size_t n = queries.size() / 2;
                 std::vector<double> distance(n);
                 std::vector<index_t> nearest(n);
                 tree.query(queries.data(), static_cast<index_t>(n), distance.data(),
                            nearest.data());
                 return nb::make_tuple(owned(std::move(distance), {n}),
                                       owned(std::move(nearest), {n}));
             },
             "queries"_a,
             "(distance, index) of the nearest point to each query (lowest index on ties).");

    m.def("directional_concavity",
          [](In<double> node_lo, In<double> node_hi, In<index_t> adjacency) {
              check_rows(node_lo.size(), node_hi.size(), "node_lo and node_hi");
              const index_t n = static_cast<index_t>(node_lo.size());
              for (std::size_t i = 0; i < adjacency.size(); ++i) {
                  if (adjacency.data()[i] < 0 || adjacency.data()[i] >= n) {
                      throw std::invalid_argument("an adjacency names a node that does not exist");
                  }
              }
              return cd::directional_concavity(node_lo.data(), node_hi.data(), n, adjacency.data(),
                                               static_cast<index_t>(adjacency.size() / 2));
          },
          "node_lo"_a, "node_hi"_a, "adjacency"_a,
          "Largest directional concavity over the splits and merges of a Reeb structure.");
    m.def("sweep_directional_concavity",
          [](const cd::Sweep& s) {
              // The same figure from a sweep's own arrays: a node spans its slab.
              const std::size_t n = s.node_slab.size();
              std::vector<double> lo(n), hi(n);
              for (std::size_t i = 0; i < n; ++i) {
                  lo[i] = s.level[s.node_slab[i]];
                  hi[i] = s.level[s.node_slab[i] + 1];
              }
              return cd::directional_concavity(lo.data(), hi.data(), static_cast<index_t>(n),
                                               s.adjacency.data(),
                                               static_cast<index_t>(s.adjacency.size() / 2));
          },
          "sweep"_a,
          "directional_concavity of a sweep's Reeb structure (its nodes' slabs and "
          "adjacencies), without reading them out.");

    m.def("merge_convex",
          [](In<double> xy, In<index_t> triangles, In<index_t> face) {
              const index_t n_vertices = point_rows(xy, "xy");
              if (triangles.ndim() != 2 || triangles.shape(1) != 3) {
                  throw std::invalid_argument("triangles must be a (t, 3) array");
              }
              const index_t n = static_cast<index_t>(triangles.shape(0));
              check_rows(face.size(), static_cast<std::size_t>(n), "face and triangles");
              cd::ConvexPolygons out;
              {
                  nb::gil_scoped_release release;
                  out = cd::merge_convex(xy.data(), n_vertices, triangles.data(), n, face.data());
              }
              const std::size_t n_indptr = out.indptr.size(), n_edges = out.vertices.size();
              const std::size_t n_polygons = out.face.size();
              return nb::make_tuple(owned(std::move(out.indptr), {n_indptr}),
                                    owned(std::move(out.vertices), {n_edges}),
                                    owned(std::move(out.neighbour), {n_edges}),
                                    owned(std::move(out.face), {n_polygons}));
          },
          "xy"_a, "triangles"_a, "face"_a,
          "(indptr, vertices, neighbour, face): convex polygons (CCW) from CCW triangles, "
          "merged across the diagonals inside one face while the union stays convex; "
          "neighbour[j] is the polygon across edge j (-1 on the boundary), face[p] the "
          "face polygon p lies in.");

    nb::class_<cd::PathMesh>(m, "PathMesh")
        .def("__init__",
             [](cd::PathMesh* self, In<double> xy, In<index_t> indptr, In<index_t> vertices,
                In<index_t> neighbour, double tolerance) {
                 point_rows(xy, "xy");
                 std::vector<double> xyv(xy.data(), xy.data() + xy.size());
                 std::vector<index_t> ip(indptr.data(), indptr.data() + indptr.size());
                 std::vector<index_t> vs(vertices.data(), vertices.data() + vertices.size());
                 std::vector<index_t> nb_(neighbour.data(), neighbour.data() + neighbour.size());
                 nb::gil_scoped_release release;
                 new (self) cd::PathMesh(std::move(xyv), std::move(ip), std::move(vs),
                                         std::move(nb_), tolerance);
             },
             "xy"_a, "indptr"_a, "vertices"_a, "neighbour"_a, "tolerance"_a)
        .def_prop_ro("n_polygons", &cd::PathMesh::n_polygons)
        .def_prop_ro("n_corners", &cd::PathMesh::n_corners)
        .def_prop_ro("n_links", &cd::PathMesh::n_links)
        .def("locate",
             [](const cd::PathMesh& mesh, In<double> points) {
                 const index_t n = point_rows(points, "points");
                 std::vector<index_t> out;
                 {
                     nb::gil_scoped_release release;
                     out = mesh.locate(points.data(), n);
                 }
                 return owned(std::move(out), {static_cast<std::size_t>(n)});
             },
             "points"_a, "The polygon holding each point (within the tolerance), or -1.")
        .def("distances",
             [](const cd::PathMesh& mesh, In<double> a, In<double> b) {
                 const index_t n = point_rows(a, "a");
                 check_rows(static_cast<std::size_t>(point_rows(b, "b")), static_cast<std::size_t>(n),
                            "a and b");
                 std::vector<double> out;
                 {
                     nb::gil_scoped_release release;
                     out = mesh.distances(a.data(), b.data(), n);
                 }
                 return owned(std::move(out), {static_cast<std::size_t>(n)});
             },
             "a"_a, "b"_a, "Shortest-path length from a[i] to b[i] (inf where none, NaN where a "
             "point lies outside).")
        .def("distance_matrix",
             [](const cd::PathMesh& mesh, In<double> points) {
                 const index_t n = point_rows(points, "points");
                 std::vector<double> out;
                 {
                     nb::gil_scoped_release release;
                     out = mesh.distance_matrix(points.data(), n);
                 }
                 return owned(std::move(out), {static_cast<std::size_t>(n), static_cast<std::size_t>(n)});
             },
             "points"_a, "(n, n) shortest-path lengths between the points (inf where none, NaN "
             "rows and columns for points outside).")
        .def("path",
             [](const cd::PathMesh& mesh, In<double> a, In<double> b) {
                 if (a.size() != 2 || b.size() != 2) {
                     throw std::invalid_argument("a and b must be points (2 numbers each)");
                 }
                 std::vector<double> out;
                 {
                     nb::gil_scoped_release release;
                     out = mesh.path(a.data(), b.data());
                 }
                 const std::size_t k = out.size() / 2;
                 return owned(std::move(out), {k, 2});
             },
             "a"_a, "b"_a, "The shortest path from a to b, (k, 2) points; (0, 2) if none.");
}
