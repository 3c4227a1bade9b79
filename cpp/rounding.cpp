// Roundings of a reduced cover's LP solution and their local search (see rounding.hpp).
#include <algorithm>
#include <limits>
#include <numeric>

#include "rounding.hpp"

namespace cd {

CoverMatrix cover_matrix(const index_t* indptr, const std::int32_t* indices, index_t n_rows,
                         index_t n_cols) {
    CoverMatrix m;
    m.n_rows = n_rows;
    m.n_cols = n_cols;
    m.row_cols.resize(n_rows);
    m.col_rows.resize(n_cols);
    for (index_t r = 0; r < n_rows; ++r) {  // rows in order: each column's rows increase
        m.row_cols[r].assign(indices + indptr[r], indices + indptr[r + 1]);
        for (index_t c : m.row_cols[r]) m.col_rows[c].push_back(r);
    }
    return m;
}

namespace {

// How many of the taken columns cover each row.
std::vector<index_t> times_covered(const CoverMatrix& m, const std::vector<index_t>& taken) {
    std::vector<index_t> times(m.n_rows, 0);
    for (index_t c : taken) {
        for (index_t r : m.col_rows[c]) ++times[r];
    }
    return times;
}

// The columns whose flag is set, in increasing order.
std::vector<index_t> flagged(const std::vector<std::uint8_t>& flags) {
    std::vector<index_t> out;
    for (std::size_t j = 0; j < flags.size(); ++j) {
        if (flags[j]) out.push_back(static_cast<index_t>(j));
    }
    return out;
}

}  // namespace

std::vector<index_t> lp_order_cover(const CoverMatrix& m, const double* cost, const double* x) {
    std::vector<index_t> order(m.n_cols);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](index_t a, index_t b) {
        if (x[a] != x[b]) return x[a] > x[b];
        if (cost[a] != cost[b]) return cost[a] < cost[b];
        return a < b;
    });
    std::vector<std::uint8_t> covered(m.n_rows, 0);
    index_t left = m.n_rows;
    std::vector<index_t> taken;
    for (index_t j : order) {
        if (left == 0) break;
        bool adds = false;
        for (index_t r : m.col_rows[j]) adds = adds || !covered[r];
        if (!adds) continue;
        taken.push_back(j);
        for (index_t r : m.col_rows[j]) {
            left -= !covered[r];
            covered[r] = 1;
        }
    }
    // Most expensive first (in LP order among equal costs): drop what the rest covers.
    std::stable_sort(taken.begin(), taken.end(),
                     [&](index_t a, index_t b) { return cost[a] > cost[b]; });
    std::vector<index_t> times = times_covered(m, taken);
    std::vector<std::uint8_t> kept(m.n_cols, 0);
    for (index_t j : taken) kept[j] = 1;
    index_t n_kept = static_cast<index_t>(taken.size());
    for (index_t j : taken) {
        bool needed = false;
        for (index_t r : m.col_rows[j]) needed = needed || times[r] < 2;
        if (needed || n_kept < 2) continue;
        kept[j] = 0;
        --n_kept;
        for (index_t r : m.col_rows[j]) --times[r];
    }
    return flagged(kept);
}

std::vector<index_t> ratio_greedy_cover(const CoverMatrix& m, const double* cost,
                                        const std::vector<index_t>& taken) {
    std::vector<std::uint8_t> chosen(m.n_cols, 0), covered(m.n_rows, 0);
    for (index_t c : taken) {
        chosen[c] = 1;
        for (index_t r : m.col_rows[c]) covered[r] = 1;
    }
    std::vector<index_t> gain(m.n_cols, 0);
    index_t left = 0;
    for (index_t r = 0; r < m.n_rows; ++r) {
        if (covered[r]) continue;
        ++left;
        for (index_t c : m.row_cols[r]) ++gain[c];
    }
    const double inf = std::numeric_limits<double>::infinity();
    while (left > 0) {
        index_t best = 0;
        double best_ratio = inf;
        for (index_t c = 0; c < m.n_cols; ++c) {
            const double ratio = gain[c] > 0 ? cost[c] / static_cast<double>(gain[c]) : inf;
            if (ratio < best_ratio) {
                best_ratio = ratio;
                best = c;
            }
        }
        if (best_ratio == inf) break;  // a row no column covers (not in a reduced cover)
        chosen[best] = 1;
        for (index_t r : m.col_rows[best]) {
            if (covered[r]) continue;
            covered[r] = 1;
            --left;
            for (index_t c : m.row_cols[r]) --gain[c];
        }
    }
    return flagged(chosen);
}

std::vector<index_t> improve_cover(const CoverMatrix& m, const double* cost,
                                   std::vector<index_t> cover) {
    std::vector<std::uint8_t> taken(m.n_cols, 0);
    for (index_t c : cover) taken[c] = 1;
    std::vector<index_t> times = times_covered(m, cover);
    std::vector<index_t> alone, fits;
    bool moved = true;
    while (moved) {
        moved = false;
        std::vector<index_t> pass;
        for (index_t j = 0; j < m.n_cols; ++j) {
            if (taken[j]) pass.push_back(j);
        }
        std::stable_sort(pass.begin(), pass.end(),
                         [&](index_t a, index_t b) { return cost[a] > cost[b]; });
        for (index_t j : pass) {
            alone.clear();
            for (index_t r : m.col_rows[j]) {
                if (times[r] == 1) alone.push_back(r);
            }
            if (alone.empty()) {
                taken[j] = 0;
                for (index_t r : m.col_rows[j]) --times[r];
                moved = true;
                continue;
            }
            // The columns that cover every row only j covers: the first lone row's
            // columns, kept where each other lone row has them too.
            fits.clear();
            for (index_t c : m.row_cols[alone[0]]) {
                if (c != j) fits.push_back(c);
            }
            for (std::size_t i = 1; i < alone.size() && !fits.empty(); ++i) {
                const auto& cols = m.row_cols[alone[i]];
                fits.erase(std::remove_if(fits.begin(), fits.end(),
                                          [&](index_t c) {
                                              return !std::binary_search(cols.begin(),
                                                                         cols.end(), c);
                                          }),
                           fits.end());
            }
            if (fits.empty()) continue;
            index_t k = fits[0];
            for (index_t c : fits) {
                if (cost[c] < cost[k]) k = c;
            }
            if (cost[k] < cost[j] * (1 - 1e-12) && !taken[k]) {
                taken[j] = 0;
                taken[k] = 1;
                for (index_t r : m.col_rows[j]) --times[r];
                for (index_t r : m.col_rows[k]) ++times[r];
                moved = true;
            }
        }
    }
    return flagged(taken);
}

index_t cover_blocks(const CoverMatrix& m) {
    std::vector<index_t> parent(m.n_rows);
    std::iota(parent.begin(), parent.end(), 0);
    auto root = [&](index_t r) {
        while (parent[r] != r) r = parent[r] = parent[parent[r]];
        return r;
    };
    for (const auto& rows : m.col_rows) {
        for (std::size_t i = 1; i < rows.size(); ++i) {
            const index_t a = root(rows[0]), b = root(rows[i]);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        }
    }
    index_t blocks = 0;
    for (index_t r = 0; r < m.n_rows; ++r) {
        blocks += !m.row_cols[r].empty() && root(r) == r;
    }
    return blocks;
}

}  // namespace cd
