// Cover rows from tree sides, candidate activation, and dominance reduction.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>

#include "cover.hpp"

namespace cd {

void mark_chords_at(const Sweep& s, const double* corners, index_t n_corners,
                    double tolerance, std::uint8_t* out) {
    const double tol2 = tolerance * tolerance;
    for (std::size_t c = 0; c < s.chord_length.size(); ++c) {
        if (out[c] || !(s.chord_length[c] > 0)) continue;
        for (index_t j = 0; j < n_corners && !out[c]; ++j) {
            for (int end = 0; end < 2; ++end) {
                const double dx = s.chord_segment[4 * c + 2 * end] - corners[2 * j];
                const double dy = s.chord_segment[4 * c + 2 * end + 1] - corners[2 * j + 1];
                if (dx * dx + dy * dy <= tol2) out[c] = 1;
            }
        }
    }
}

std::vector<std::uint8_t> activate_pairs(const Sweep& s, const double* cost,
                                         const index_t* nodes_a, const index_t* nodes_b,
                                         const double* windows, index_t n_pairs,
                                         double tolerance, std::uint8_t* active) {
    std::vector<std::uint8_t> separable(n_pairs, 0);
    const double inf = std::numeric_limits<double>::infinity();
    for (index_t p = 0; p < n_pairs; ++p) {
        const double w0 = windows[2 * p] - tolerance, w1 = windows[2 * p + 1] + tolerance;
        // best[in window?][branch: beyond a or not]; ties keep the lowest chord index.
        double best_cost[2][2] = {{inf, inf}, {inf, inf}};
        index_t best[2][2] = {{-1, -1}, {-1, -1}};
        walk_separating(s, nodes_a[p], nodes_b[p], [&](index_t c, bool beyond_a) {
            if (!(s.chord_length[c] > 0)) return;
            separable[p] = 1;
            const double h = s.level[s.chord_level[c]];
            const int usable = h >= w0 && h <= w1;
            const int branch = beyond_a ? 0 : 1;
            double& held = best_cost[usable][branch];
            index_t& at = best[usable][branch];
            if (cost[c] < held || (cost[c] == held && c < at)) {
                held = cost[c];
                at = c;
            }
        });
        // Chords in the pair's window when it has any, else any chord of the direction.
        const int pick = best[1][0] >= 0 || best[1][1] >= 0 ? 1 : 0;
        for (int branch = 0; branch < 2; ++branch) {
            if (best[pick][branch] >= 0) active[best[pick][branch]] = 1;
        }
    }
    return separable;
}

std::vector<Climb> climbs(const std::vector<const Sweep*>& sweeps,
                          const std::vector<const index_t*>& column_of) {
    // Built once per set of columns (not per block of pairs): with it a row costs its own
    // entries, whatever the length of the tree path or the number of candidates.
    std::vector<Climb> out(sweeps.size());
    for (std::size_t k = 0; k < sweeps.size(); ++k) {
        const Sweep& s = *sweeps[k];
        const std::size_t n = s.pre_edge.size();
        Climb& c = out[k];
        c.up.assign(n, -1);
        c.up_parent.assign(n, -1);
        c.step.assign(n, {-1, 0, -1});
        for (std::size_t i = 0; i < n; ++i) {  // parents before children
            const index_t m = s.pre_edge[i];
            if (m < 0) continue;
            c.up_parent[i] = c.up[s.pre_parent[i]];
            const bool candidate = s.chord_is_bridge[m] && column_of[k][m] >= 0;
            c.up[i] = candidate ? static_cast<index_t>(i) : c.up_parent[i];
            if (candidate) {
                c.step[i] = {c.up_parent[i], static_cast<index_t>(i) + s.pre_size[i],
                             static_cast<std::int32_t>(column_of[k][m])};
            }
        }
    }
    return out;
}

SparseRows cover_rows(const std::vector<const Sweep*>& sweeps,
                      const std::vector<Climb>& climbs,
                      const std::vector<const index_t*>& nodes_a,
                      const std::vector<const index_t*>& nodes_b,
                      const std::vector<const index_t*>& column_of, index_t n_pairs,
                      index_t n_cols, index_t max_entries) {
    SparseRows out;
    out.n_cols = n_cols;
    out.indptr.reserve(n_pairs + 1);
    const std::vector<index_t> first = first_of_row(nodes_a, nodes_b, n_pairs, out.row_of);
    std::vector<std::int32_t> row;
    for (const index_t p : first) {
        row.clear();
        for (std::size_t k = 0; k < sweeps.size(); ++k) {
            const index_t a = nodes_a[k][p], b = nodes_b[k][p];
            if (a < 0 || b < 0) continue;
            const Sweep& s = *sweeps[k];
            const Climb& c = climbs[k];
            const index_t pa = s.preorder_pos[a], pb = s.preorder_pos[b];
            const std::size_t sweep_first = row.size();
            for (const auto& [from, other] : {std::pair{pa, pb}, std::pair{pb, pa}}) {
                // up the candidates above `from` while `other` is not in their subtree
                for (index_t x = c.up[from]; x >= 0;) {
                    const Climb::Step& at = c.step[x];
                    if (other >= x && other < at.subtree_end) break;
                    row.push_back(at.column);
                    x = at.next;
                }
            }
            // The candidates' columns are numbered sweep by sweep, so sorting each sweep's
            // few sorts the row (a fifth of a long row's time went to sorting it whole).
            std::sort(row.begin() + sweep_first, row.end());
        }
        if (!std::is_sorted(row.begin(), row.end())) std::sort(row.begin(), row.end());
        if (static_cast<index_t>(out.indices.size() + row.size()) > max_entries) {
            throw CoverTooLarge("the cover's rows exceed " + std::to_string(max_entries) +
                                " entries (after " + std::to_string(p) + " of " +
                                std::to_string(n_pairs) + " pairs)");
        }
        out.indices.insert(out.indices.end(), row.begin(), row.end());
        out.indptr.push_back(static_cast<index_t>(out.indices.size()));
    }
    return out;
}

std::vector<index_t> first_of_row(const std::vector<const index_t*>& nodes_a,
                                  const std::vector<const index_t*>& nodes_b, index_t n_pairs,
                                  std::vector<index_t>& row_of) {
    // Pairs in the same two nodes of every sweep have the same row (pairs at neighbouring
    // levels mostly do): each distinct row is built once.
    const std::size_t n_sweeps = nodes_a.size();
    std::unordered_map<std::uint64_t, index_t> seen;
    auto same_nodes = [&](index_t p, index_t q) {
        for (std::size_t k = 0; k < n_sweeps; ++k) {
            if (nodes_a[k][p] != nodes_a[k][q] || nodes_b[k][p] != nodes_b[k][q]) return false;
        }
        return true;
    };
    std::vector<index_t> first;
    row_of.clear();
    row_of.reserve(n_pairs);
    for (index_t p = 0; p < n_pairs; ++p) {
        std::uint64_t key = 1469598103934665603ull;  // FNV-1a over the pair's nodes
        for (std::size_t k = 0; k < n_sweeps; ++k) {
            key = (key ^ static_cast<std::uint64_t>(nodes_a[k][p] + 1)) * 1099511628211ull;
            key = (key ^ static_cast<std::uint64_t>(nodes_b[k][p] + 1)) * 1099511628211ull;
        }
        const auto found = seen.find(key);
        if (found != seen.end() && same_nodes(found->second, p)) {
            row_of.push_back(row_of[found->second]);
            continue;
        }
        if (found == seen.end()) seen.emplace(key, p);
        row_of.push_back(static_cast<index_t>(first.size()));
        first.push_back(p);
    }
    return first;
}

namespace {

// A row's or a column's sorted entries, in place in a CSR array.
struct Span {
    const std::int32_t* first;
    const std::int32_t* last;
    const std::int32_t* begin() const { return first; }
    const std::int32_t* end() const { return last; }
    bool empty() const { return first == last; }
    bool operator<(const Span& o) const {
        return std::lexicographical_compare(first, last, o.first, o.last);
    }
    bool operator==(const Span& o) const {
        return last - first == o.last - o.first && std::equal(first, last, o.first);
    }
};

}  // namespace

Reduced reduce_cover(const index_t* indptr, const std::int32_t* indices, index_t R,
                     index_t C, const double* cost) {
    // Both orientations: the columns of each row (in place), the rows of each column (a
    // transposed copy, 32-bit).
    std::vector<Span> row_cols(R), col_rows(C);
    std::vector<index_t> col_start(C + 1, 0);
    for (index_t i = 0; i < indptr[R]; ++i) ++col_start[indices[i] + 1];
    for (index_t c = 0; c < C; ++c) col_start[c + 1] += col_start[c];
    std::vector<std::int32_t> transposed(indptr[R]);
    {
        std::vector<index_t> fill(col_start.begin(), col_start.end() - 1);
        for (index_t r = 0; r < R; ++r) {
            row_cols[r] = {indices + indptr[r], indices + indptr[r + 1]};
            for (std::int32_t c : row_cols[r]) transposed[fill[c]++] = static_cast<std::int32_t>(r);
        }
    }
    for (index_t c = 0; c < C; ++c) {
        col_rows[c] = {transposed.data() + col_start[c], transposed.data() + col_start[c + 1]};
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
    std::vector<index_t> row_size(R), col_size(C), candidates, dead_rows, dead_cols;
    // Membership tests by bit rows where they fit in 256 MB, else by binary search.
    const index_t words = (C + 63) / 64;
    std::vector<std::uint64_t> bits;
    if (static_cast<double>(R) * words * 8 <= 256e6) {
        bits.assign(static_cast<std::size_t>(R) * words, 0);
        for (index_t r = 0; r < R; ++r) {
            for (index_t c : row_cols[r]) bits[r * words + c / 64] |= std::uint64_t(1) << (c % 64);
        }
    }
    auto row_has = [&](index_t r, index_t c) {
        if (!bits.empty()) return ((bits[r * words + c / 64] >> (c % 64)) & 1u) != 0;
        return std::binary_search(row_cols[r].begin(), row_cols[r].end(),
                                  static_cast<std::int32_t>(c));
    };
    // Word-parallel subset tests where rows or columns are long (a dense cover: a
    // gear-like silhouette's rows hold a quarter of its columns): a row's alive columns
    // against a rival row's bits 64 at a time, and a column's alive rows against a rival
    // column's bits. Each verdict is the entry-by-entry test's; only its cost differs.
    const index_t row_words = (R + 63) / 64;
    std::vector<std::uint64_t> col_bits;  // (C, row_words): each column's rows
    // Kept for a cover of one entry in 32 or more (a jagged star's, one in a hundred,
    // lost more building them than it gained).
    const bool dense_cover = static_cast<double>(indptr[R]) * 32 >= static_cast<double>(R) * C;
    if (!bits.empty() && dense_cover &&
        (static_cast<double>(R) * words + static_cast<double>(C) * row_words) * 8 <= 256e6) {
        col_bits.assign(static_cast<std::size_t>(C) * row_words, 0);
        for (index_t c = 0; c < C; ++c) {
            for (index_t r : col_rows[c]) {
                col_bits[c * row_words + r / 64] |= std::uint64_t(1) << (r % 64);
            }
        }
    }
    std::vector<std::uint64_t> col_mask(words, 0), row_mask(row_words, 0), own;
    for (index_t c = 0; c < C; ++c) {
        if (col_alive[c]) col_mask[c / 64] |= std::uint64_t(1) << (c % 64);
    }
    for (index_t r = 0; r < R; ++r) {
        if (row_alive[r]) row_mask[r / 64] |= std::uint64_t(1) << (r % 64);
    }
    auto kill_row = [&](index_t r) {
        row_alive[r] = 0;
        row_mask[r / 64] &= ~(std::uint64_t(1) << (r % 64));
        dead_rows.push_back(r);
    };
    auto kill_col = [&](index_t c) {
        col_alive[c] = 0;
        col_mask[c / 64] &= ~(std::uint64_t(1) << (c % 64));
        dead_cols.push_back(c);
    };
    // Whether every bit of `own` is set in `other` (n words).
    auto holds = [](const std::vector<std::uint64_t>& own, const std::uint64_t* other, index_t n) {
        for (index_t w = 0; w < n; ++w) {
            if (own[w] & ~other[w]) return false;
        }
        return true;
    };
    // Only what the last pass touched can change (and is looked at again): a row can
    // imply more rows only once one of its columns has gone, a column can be dominated
    // only once one of its rows has gone; every other verdict stands as it was.
    std::vector<std::uint8_t> row_dirty(R, 1), col_dirty(C, 1);
    index_t span_entries = indptr[R];
    std::vector<std::int32_t> live_by_row, live_by_col;
    std::vector<std::uint64_t> touched;
    // How many bits `bits` and `mask` share (n words).
    auto count_bits = [](const std::uint64_t* bits, const std::uint64_t* mask, index_t n) {
        index_t k = 0;
        for (index_t w = 0; w < n; ++w) k += __builtin_popcountll(bits[w] & mask[w]);
        return k;
    };
    // The rows (or columns) the last pass removed, `dead`: their sizes go to 0, and each
    // entry's column (row) is marked to be looked at again and its size lowered. By bits
    // where they are kept and cheaper (the marks an OR of the dead's bit rows, each mark's
    // size a popcount of its bits over the live), else entry by entry; the same sizes.
    auto drop = [&](const std::vector<index_t>& dead, const std::vector<Span>& spans,
                    std::vector<index_t>& size, const std::vector<std::uint64_t>& dead_bits,
                    index_t dead_words, std::vector<index_t>& other_size,
                    std::vector<std::uint8_t>& other_dirty,
                    const std::vector<std::uint8_t>& other_alive,
                    const std::vector<std::uint64_t>& other_bits, index_t other_words,
                    const std::vector<std::uint64_t>& live) {
        const index_t n_other = static_cast<index_t>(other_size.size());
        index_t removed = 0;
        for (index_t d : dead) removed += static_cast<index_t>(spans[d].last - spans[d].first);
        const bool by_bits = !col_bits.empty() &&
                             removed > static_cast<index_t>(dead.size()) * dead_words +
                                           n_other * other_words;
        for (index_t d : dead) size[d] = 0;
        if (!by_bits) {
            for (index_t d : dead) {
                for (index_t o : spans[d]) {
                    other_size[o] -= other_alive[o];
                    other_dirty[o] = 1;
                }
            }
            return;
        }
        touched.assign(dead_words, 0);
        for (index_t d : dead) {
            for (index_t w = 0; w < dead_words; ++w) touched[w] |= dead_bits[d * dead_words + w];
        }
        for (index_t o = 0; o < n_other; ++o) {
            if (!((touched[o / 64] >> (o % 64)) & 1u)) continue;
            other_dirty[o] = 1;
            if (other_alive[o]) {
                other_size[o] = count_bits(&other_bits[o * other_words], live.data(), other_words);
            }
        }
    };
    for (int round = 0; round < 100; ++round) {
        bool changed = false;
        // Each live row's live columns and each live column's live rows: counted once,
        // then kept up to date by the rows and columns the last pass removed (a pass
        // judges by the sizes as they were when it began). Where the columns' bits are
        // kept (a dense cover) and the removed entries outnumber the bits, a size is a
        // popcount and the marks an OR of bit rows, 64 entries a word: the first pass
        // removes thousands of rows of a thousand entries each.
        if (round == 0) {
            for (index_t r = 0; r < R; ++r) {
                row_size[r] = 0;
                if (!row_alive[r]) continue;
                if (!col_bits.empty()) {
                    row_size[r] = count_bits(&bits[r * words], col_mask.data(), words);
                } else {
                    for (index_t c : row_cols[r]) row_size[r] += col_alive[c];
                }
            }
            for (index_t c = 0; c < C; ++c) {
                col_size[c] = 0;
                if (!col_alive[c]) continue;
                if (!col_bits.empty()) {
                    col_size[c] = count_bits(&col_bits[c * row_words], row_mask.data(), row_words);
                } else {
                    for (index_t r : col_rows[c]) col_size[c] += row_alive[r];
                }
            }
        }
        drop(dead_rows, row_cols, row_size, bits, words, col_size, col_dirty, col_alive, col_bits,
             row_words, row_mask);
        drop(dead_cols, col_rows, col_size, col_bits, row_words, row_size, row_dirty, row_alive,
             bits, words, col_mask);
        dead_rows.clear();
        dead_cols.clear();
        // Once most entries are gone (implied rows go by the thousand in the first pass),
        // the spans are rebuilt of the live entries alone: every scan skips the dead ones
        // anyway, and then no longer reads them. The live rows' entries first; the
        // columns' are their transpose (each column's rows in order, as before).
        index_t live = 0;
        for (index_t r = 0; r < R; ++r) live += row_alive[r] ? row_size[r] : 0;
        if (2 * live < span_entries) {
            std::vector<std::int32_t> by_row(live), by_col(live);
            std::size_t at = 0;
            for (index_t r = 0; r < R; ++r) {
                const std::size_t first = at;
                if (row_alive[r]) {
                    for (std::int32_t c : row_cols[r]) {
                        if (col_alive[c]) by_row[at++] = c;
                    }
                }
                row_cols[r] = {by_row.data() + first, by_row.data() + at};
            }
            std::vector<index_t> start(C + 1, 0);
            for (std::int32_t c : by_row) ++start[c + 1];
            for (index_t c = 0; c < C; ++c) start[c + 1] += start[c];
            std::vector<index_t> fill(start.begin(), start.end() - 1);
            for (index_t r = 0; r < R; ++r) {
                for (std::int32_t c : row_cols[r]) by_col[fill[c]++] = static_cast<std::int32_t>(r);
            }
            for (index_t c = 0; c < C; ++c) {
                col_rows[c] = {by_col.data() + start[c], by_col.data() + start[c + 1]};
            }
            live_by_row.swap(by_row);  // the spans point into these buffers
            live_by_col.swap(by_col);
            span_entries = live;
        }
        // Rows: a row containing every column of another row j is implied by it. The
        // candidates start as the rows of j's rarest column and are filtered by j's
        // other columns, so most rows are dismissed after a few look-ups.
        for (index_t j = 0; j < R; ++j) {
            if (!row_alive[j] || row_size[j] == 0 || !row_dirty[j]) continue;
            row_dirty[j] = 0;
            index_t rarest = -1;
            for (index_t c : row_cols[j]) {
                if (col_alive[c] && (rarest < 0 || col_size[c] < col_size[rarest])) rarest = c;
            }
            candidates.clear();
            for (index_t i : col_rows[rarest]) {
                if (i != j && row_alive[i] && row_size[i] >= row_size[j]) candidates.push_back(i);
            }
            if (!col_bits.empty() && !candidates.empty()) {
                own.resize(words);  // j's alive columns, then in every candidate
                for (index_t w = 0; w < words; ++w) own[w] = bits[j * words + w] & col_mask[w];
                candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                                [&](index_t i) {
                                                    return !holds(own, &bits[i * words], words);
                                                }),
                                 candidates.end());
            } else {
                for (index_t c : row_cols[j]) {
                    if (candidates.empty()) break;
                    if (!col_alive[c] || c == rarest) continue;
                    candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                                    [&](index_t i) { return !row_has(i, c); }),
                                     candidates.end());
                }
            }
            for (index_t i : candidates) {
                // Strictly larger rows go; of equal rows the first stays.
                if (row_size[i] > row_size[j] || i > j) {
                    kill_row(i);
                    changed = true;
                }
            }
        }
        if (changed) continue;  // sizes first, then the columns
        // Columns: a column whose alive rows are all rows of a no-more-expensive column
        // is never needed (of equal ones the cheapest, then the first, stays).
        for (index_t j = 0; j < C; ++j) {
            if (!col_alive[j] || !col_dirty[j]) continue;
            col_dirty[j] = 0;
            if (col_size[j] == 0) {
                kill_col(j);
                changed = true;
                continue;
            }
            index_t shortest = -1;
            for (index_t r : col_rows[j]) {
                if (row_alive[r] && (shortest < 0 || row_size[r] < row_size[shortest])) shortest = r;
            }
            // Whether some column that may replace j (no dearer, as many rows, and of
            // equals the cheapest, then the first) has every alive row of j: the first
            // found decides, so each candidate is tested row by row until one fails.
            const bool dense = !col_bits.empty();
            if (dense) {  // j's alive rows
                own.resize(row_words);
                for (index_t w = 0; w < row_words; ++w) {
                    own[w] = col_bits[j * row_words + w] & row_mask[w];
                }
            }
            auto contains_j = [&](index_t i) {
                if (dense) return holds(own, &col_bits[i * row_words], row_words);
                for (index_t r : col_rows[j]) {
                    if (row_alive[r] && r != shortest && !row_has(r, i)) return false;
                }
                return true;
            };
            for (index_t i : row_cols[shortest]) {
                if (i == j || !col_alive[i] || col_size[i] < col_size[j] || cost[i] > cost[j]) {
                    continue;
                }
                if (!(cost[i] < cost[j] || col_size[i] > col_size[j] || i < j)) continue;
                if (contains_j(i)) {
                    kill_col(j);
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
