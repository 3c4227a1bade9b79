// The cell engine's per-piece measure on a lattice box: see lattice.hpp.
#include "lattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cd {

CellBox cell_box(const index_t* grid_index, index_t dim, const index_t* cells, index_t n_cells) {
    CellBox box;
    box.low.assign(dim, std::numeric_limits<index_t>::max());
    std::vector<index_t> high(dim, std::numeric_limits<index_t>::min());
    for (index_t i = 0; i < n_cells; ++i) {
        const index_t* at = grid_index + cells[i] * dim;
        for (index_t k = 0; k < dim; ++k) {
            box.low[k] = std::min(box.low[k], at[k]);
            high[k] = std::max(high[k], at[k]);
        }
    }
    box.shape.resize(dim);
    index_t total = 1;
    for (index_t k = 0; k < dim; ++k) {
        box.shape[k] = n_cells ? high[k] - box.low[k] + 1 : 0;
        total *= box.shape[k];
    }
    box.mask.assign(static_cast<std::size_t>(total), 0);
    for (index_t i = 0; i < n_cells; ++i) {
        const index_t* at = grid_index + cells[i] * dim;
        index_t flat = 0;
        for (index_t k = 0; k < dim; ++k) flat = flat * box.shape[k] + (at[k] - box.low[k]);
        box.mask[flat] = 1;
    }
    return box;
}

std::vector<index_t> column_ends(const std::uint8_t* mask, const std::vector<index_t>& shape) {
    const std::size_t dim = shape.size();
    index_t total = 1;
    for (index_t n : shape) total *= n;
    if (total == 0) return {};
    // ends[i]: along how many axes cell i is its line's first or last set cell.
    std::vector<std::uint8_t> ends(static_cast<std::size_t>(total), 0);
    index_t stride = total;
    for (std::size_t k = 0; k < dim; ++k) {
        const index_t n = shape[k];
        stride /= n;  // row-major: the stride of axis k is the product of later sizes
        const index_t block = n * stride;
        for (index_t outer = 0; outer < total; outer += block) {
            for (index_t inner = 0; inner < stride; ++inner) {
                const index_t base = outer + inner;
                index_t first = -1, last = -1;
                for (index_t j = 0; j < n; ++j) {
                    if (mask[base + j * stride]) { first = j; break; }
                }
                if (first < 0) continue;
                for (index_t j = n - 1; j >= first; --j) {
                    if (mask[base + j * stride]) { last = j; break; }
                }
                ++ends[base + first * stride];
                if (last != first) ++ends[base + last * stride];
            }
        }
    }
    std::vector<index_t> out;
    for (index_t i = 0; i < total; ++i) {
        if (ends[i] == dim) out.push_back(i);
    }
    return out;
}

std::vector<index_t> side_components(const index_t* grid_index, index_t n_cells,
                                     const std::vector<index_t>& shape,
                                     const std::uint8_t* side, index_t& count) {
    const std::size_t dim = shape.size();
    std::vector<index_t> stride(dim, 1);
    for (std::size_t k = dim - 1; k > 0; --k) stride[k - 1] = stride[k] * shape[k];
    index_t total = 1;
    for (index_t n : shape) total *= n;
    std::vector<index_t> cell_at(static_cast<std::size_t>(total), -1), flat(n_cells);
    for (index_t i = 0; i < n_cells; ++i) {
        index_t f = 0;
        for (std::size_t k = 0; k < dim; ++k) f += grid_index[i * dim + k] * stride[k];
        flat[i] = f;
        cell_at[f] = i;
    }
    std::vector<index_t> label(n_cells, -1), stack;
    count = 0;
    for (index_t seed = 0; seed < n_cells; ++seed) {  // lowest cell first
        if (label[seed] >= 0) continue;
        label[seed] = count;
        stack.assign(1, seed);
        while (!stack.empty()) {
            const index_t i = stack.back();
            stack.pop_back();
            for (std::size_t k = 0; k < dim; ++k) {
                const index_t at = grid_index[i * dim + k];
                for (int step = -1; step <= 1; step += 2) {
                    if ((step < 0 && at == 0) || (step > 0 && at + 1 == shape[k])) continue;
                    const index_t j = cell_at[flat[i] + step * stride[k]];
                    if (j >= 0 && label[j] < 0 && side[j] == side[i]) {
                        label[j] = count;
                        stack.push_back(j);
                    }
                }
            }
        }
        ++count;
    }
    return label;
}

template <typename T>
BandMax hull_band_max(const double* normals, const double* offsets, index_t n_facets,
                      const double* axes, const std::vector<index_t>& shape,
                      const T* values, const std::vector<index_t>& full_shape,
                      const std::vector<index_t>& start, double tol_out, bool inner,
                      double tol_in) {
    const std::size_t dim = shape.size();
    const double inf = std::numeric_limits<double>::infinity();
    // Where each axis's coordinates start in `axes`, and the strides of the full array.
    std::vector<index_t> axis_start(dim, 0), full_stride(dim, 1);
    for (std::size_t k = 1; k < dim; ++k) axis_start[k] = axis_start[k - 1] + shape[k - 1];
    for (std::size_t k = dim - 1; k > 0; --k) full_stride[k - 1] = full_stride[k] * full_shape[k];
    const double* along = axes + axis_start[dim - 1];
    const index_t n_along = shape[dim - 1];
    index_t columns = 1;
    for (std::size_t k = 0; k + 1 < dim; ++k) columns *= shape[k];

    // Facet f bounds each line from above where it faces up (slope > 0), from below
    // where it faces down, at the height -(n'.x + c - tol) / slope: an affine map of the
    // line's position x, kept as (the n - 1 coefficients, the constants at both
    // tolerances). A level facet (slope 0) empties the lines on its outer side.
    const std::size_t width = dim + 1;
    std::vector<double> up, down, level;
    for (index_t f = 0; f < n_facets; ++f) {
        const double* normal = normals + f * static_cast<index_t>(dim);
        const double slope = normal[dim - 1];
        std::vector<double>& into = slope > 1e-12 ? up : slope < -1e-12 ? down : level;
        const double scale = (slope > 1e-12 || slope < -1e-12) ? -1.0 / slope : 1.0;
        for (std::size_t k = 0; k + 1 < dim; ++k) into.push_back(normal[k] * scale);
        into.push_back((offsets[f] - tol_out) * scale);
        into.push_back((offsets[f] - tol_in) * scale);
    }
    const auto evaluate = [&](const double* map, const double* x, double& out, double& in) {
        double v = 0.0;
        for (std::size_t k = 0; k + 1 < dim; ++k) v += map[k] * x[k];
        out = v + map[dim - 1];
        in = v + map[dim];
    };

    BandMax best;
    std::vector<index_t> at(dim - 1, 0);  // the column's index on the first dim - 1 axes
    std::vector<double> x(dim - 1, 0.0);
    for (index_t column = 0; column < columns; ++column) {
        if (column > 0) {  // row-major successor of `at`
            for (std::size_t k = dim - 1; k-- > 0;) {
                if (++at[k] < shape[k]) break;
                at[k] = 0;
            }
        }
        for (std::size_t k = 0; k + 1 < dim; ++k) x[k] = axes[axis_start[k] + at[k]];
        double bottom_out = -inf, top_out = inf, bottom_in = -inf, top_in = inf, out, in;
        for (std::size_t f = 0; f < level.size(); f += width) {
            evaluate(&level[f], x.data(), out, in);
            if (out > 0) top_out = -inf;
            if (in > 0) top_in = -inf;
        }
        if (top_out == -inf) continue;
        for (std::size_t f = 0; f < up.size(); f += width) {
            evaluate(&up[f], x.data(), out, in);
            top_out = std::min(top_out, out);
            top_in = std::min(top_in, in);
        }
        for (std::size_t f = 0; f < down.size() && top_out >= bottom_out; f += width) {
            evaluate(&down[f], x.data(), out, in);
            bottom_out = std::max(bottom_out, out);
            bottom_in = std::max(bottom_in, in);
        }
        if (!(top_out >= bottom_out)) continue;
        const index_t lo = std::lower_bound(along, along + n_along, bottom_out) - along;
        const index_t hi = std::upper_bound(along, along + n_along, top_out) - along;
        index_t base = 0;
        for (std::size_t k = 0; k + 1 < dim; ++k) base += (start[k] + at[k]) * full_stride[k];
        base += start[dim - 1];
        for (index_t j = lo; j < hi; ++j) {
            if (inner && along[j] >= bottom_in && along[j] <= top_in) continue;
            const double value = static_cast<double>(values[base + j]);
            if (value > 0 && value > best.value) {
                best.value = value;
                index_t flat = 0;
                for (std::size_t k = 0; k + 1 < dim; ++k) flat = flat * shape[k] + at[k];
                best.flat = flat * n_along + j;
            }
        }
    }
    return best;
}

template BandMax hull_band_max<float>(const double*, const double*, index_t, const double*,
                                      const std::vector<index_t>&, const float*,
                                      const std::vector<index_t>&, const std::vector<index_t>&,
                                      double, bool, double);
template BandMax hull_band_max<double>(const double*, const double*, index_t, const double*,
                                       const std::vector<index_t>&, const double*,
                                       const std::vector<index_t>&, const std::vector<index_t>&,
                                       double, bool, double);

}  // namespace cd
