// Cover rows from tree sides, candidate activation, and dominance reduction.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "cover.hpp"

namespace cd {

void fill_separation(const Sides& s, const index_t* nodes_a, const index_t* nodes_b,
                     const index_t* rows, index_t n_rows, const index_t* chords,
                     index_t n_chords, index_t col_offset, const BitRows& out) {
    for (index_t r = 0; r < n_rows; ++r) {
        const index_t a = nodes_a[rows[r]], b = nodes_b[rows[r]];
        if (a < 0 || b < 0) continue;
        for (index_t j = 0; j < n_chords; ++j) {
            if (separates(s, a, b, chords[j])) out.set(r, col_offset + j);
        }
    }
}

std::vector<std::uint8_t> activate_pairs(const Sides& s, const double* chord_h,
                                         const double* chord_length, const double* cost,
                                         index_t n_chords, const index_t* nodes_a,
                                         const index_t* nodes_b, const double* windows,
                                         index_t n_pairs, double tolerance,
                                         std::uint8_t* active) {
    std::vector<std::uint8_t> separable(n_pairs, 0);
    const double inf = std::numeric_limits<double>::infinity();
    for (index_t p = 0; p < n_pairs; ++p) {
        const index_t a = nodes_a[p], b = nodes_b[p];
        const double w0 = windows[2 * p] - tolerance, w1 = windows[2 * p + 1] + tolerance;
        // best[in window?][branch: beyond a or not]
        double best_cost[2][2] = {{inf, inf}, {inf, inf}};
        index_t best[2][2] = {{-1, -1}, {-1, -1}};
        for (index_t c = 0; c < n_chords; ++c) {
            if (!(chord_length[c] > 0) || !separates(s, a, b, c)) continue;
            separable[p] = 1;
            const int usable = chord_h[c] >= w0 && chord_h[c] <= w1;
            const int branch = far_side(s, a, c) ? 0 : 1;
            if (cost[c] < best_cost[usable][branch]) {
                best_cost[usable][branch] = cost[c];
                best[usable][branch] = c;
            }
        }
        // Chords in the pair's window when it has any, else any chord of the direction.
        const int pick = best[1][0] >= 0 || best[1][1] >= 0 ? 1 : 0;
        for (int branch = 0; branch < 2; ++branch) {
            if (best[pick][branch] >= 0) active[best[pick][branch]] = 1;
        }
    }
    return separable;
}

Reduced reduce_cover(const BitRows& m, const double* cost) {
    const index_t R = m.rows, C = m.cols;
    // Both orientations as index lists: the columns of each row, the rows of each column.
    std::vector<std::vector<index_t>> row_cols(R), col_rows(C);
    for (index_t r = 0; r < R; ++r) {
        const std::uint64_t* row = m.data + r * m.words;
        for (index_t k = 0; k < m.words; ++k) {
            std::uint64_t word = row[k];
            while (word) {
                const index_t c = k * 64 + __builtin_ctzll(word);
                word &= word - 1;
                if (c >= C) break;
                row_cols[r].push_back(c);
                col_rows[c].push_back(r);
            }
        }
    }
    std::vector<std::uint8_t> row_alive(R, 1), col_alive(C, 0);
    for (index_t c = 0; c < C; ++c) col_alive[c] = !col_rows[c].empty();
    {
        // Duplicate rows first (pairs found at neighbouring levels often give the same
        // row): sort by content, keep the first of each.
        std::vector<index_t> order(R);
        std::iota(order.begin(), order.end(), 0);
        std::sort(order.begin(), order.end(), [&](index_t a, index_t b) {
            return row_cols[a] < row_cols[b] || (row_cols[a] == row_cols[b] && a < b);
        });
        for (index_t k = 1; k < R; ++k) {
            if (row_cols[order[k]] == row_cols[order[k - 1]]) row_alive[order[k]] = 0;
        }
    }
    std::vector<index_t> row_size(R), col_size(C), candidates;
    auto row_has = [&](index_t r, index_t c) { return m.get(r, c); };
    for (int round = 0; round < 100; ++round) {
        bool changed = false;
        for (index_t r = 0; r < R; ++r) {
            row_size[r] = 0;
            if (row_alive[r]) {
                for (index_t c : row_cols[r]) row_size[r] += col_alive[c];
            }
        }
        for (index_t c = 0; c < C; ++c) {
            col_size[c] = 0;
            if (col_alive[c]) {
                for (index_t r : col_rows[c]) col_size[c] += row_alive[r];
            }
        }
        // Rows: a row containing every column of another row j is implied by it. The
        // candidates start as the rows of j's rarest column and are filtered by j's
        // other columns, so most rows are dismissed after a few look-ups.
        for (index_t j = 0; j < R; ++j) {
            if (!row_alive[j] || row_size[j] == 0) continue;
            index_t rarest = -1;
            for (index_t c : row_cols[j]) {
                if (col_alive[c] && (rarest < 0 || col_size[c] < col_size[rarest])) rarest = c;
            }
            candidates.clear();
            for (index_t i : col_rows[rarest]) {
                if (i != j && row_alive[i] && row_size[i] >= row_size[j]) candidates.push_back(i);
            }
            for (index_t c : row_cols[j]) {
                if (candidates.empty()) break;
                if (!col_alive[c] || c == rarest) continue;
                candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                                [&](index_t i) { return !row_has(i, c); }),
                                 candidates.end());
            }
            for (index_t i : candidates) {
                // Strictly larger rows go; of equal rows the first stays.
                if (row_size[i] > row_size[j] || i > j) {
                    row_alive[i] = 0;
                    changed = true;
                }
            }
        }
        if (changed) continue;  // sizes first, then the columns
        // Columns: a column whose alive rows are all rows of a no-more-expensive column
        // is never needed (of equal ones the cheapest, then the first, stays).
        for (index_t j = 0; j < C; ++j) {
            if (!col_alive[j]) continue;
            if (col_size[j] == 0) {
                col_alive[j] = 0;
                changed = true;
                continue;
            }
            index_t shortest = -1;
            for (index_t r : col_rows[j]) {
                if (row_alive[r] && (shortest < 0 || row_size[r] < row_size[shortest])) shortest = r;
            }
            candidates.clear();
            for (index_t i : row_cols[shortest]) {
                if (i != j && col_alive[i] && col_size[i] >= col_size[j] && cost[i] <= cost[j]) {
                    candidates.push_back(i);
                }
            }
            for (index_t r : col_rows[j]) {
                if (candidates.empty()) break;
                if (!row_alive[r] || r == shortest) continue;
                candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                                [&](index_t i) { return !row_has(r, i); }),
                                 candidates.end());
            }
            for (index_t i : candidates) {
                if (cost[i] < cost[j] || col_size[i] > col_size[j] || i < j) {
                    col_alive[j] = 0;
                    changed = true;
                    break;
                }
            }
        }
        if (!changed) break;
    }
    Reduced out;
    for (index_t r = 0; r < R; ++r) {
        if (row_alive[r]) out.rows.push_back(r);
    }
    for (index_t c = 0; c < C; ++c) {
        if (col_alive[c]) out.cols.push_back(c);
    }
    return out;
}

}  // namespace cd
