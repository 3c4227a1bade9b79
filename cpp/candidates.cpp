// Candidate cuts over a polygon's sweeps and the cover's rows over them (candidates.hpp).
#include <cmath>
#include <algorithm>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>

#include "candidates.hpp"

namespace cd {

index_t Candidates::add_sweep(const Sweep* sweep, std::vector<double> chord_cost,
                              std::vector<std::uint8_t> blocked) {
    const std::size_t m = sweep->chord_length.size();
    if (chord_cost.size() != m || blocked.size() != m) {
        throw std::invalid_argument("one cost and one blocked flag per chord");
    }
    sweeps_.push_back(sweep);
    cost_.push_back(std::move(chord_cost));
    blocked_.push_back(std::move(blocked));
    active_.emplace_back(m, 0);
    columns_.emplace_back();
    located_a_.emplace_back();
    located_b_.emplace_back();
    return n_sweeps() - 1;
}

index_t Candidates::find_direction(double dx, double dy, double tolerance) const {
    for (index_t k = 0; k < n_sweeps(); ++k) {
        const double* d = sweeps_[k]->direction;
        if (std::fabs(d[0] * dy - d[1] * dx) < tolerance) return k;
    }
    return -1;
}

std::vector<std::uint8_t> Candidates::activate_pairs(const index_t* direction, const double* a,
                                                     const double* b, const double* windows,
                                                     index_t n_pairs,
                                                     const std::function<void()>& check) {
    std::vector<std::uint8_t> separable(n_pairs, 0);
    std::vector<std::vector<index_t>> by_sweep(sweeps_.size());
    for (index_t p = 0; p < n_pairs; ++p) {
        if (direction[p] < 0 || direction[p] >= n_sweeps()) {
            throw std::invalid_argument("a pair's direction is not a sweep");
        }
        by_sweep[direction[p]].push_back(p);
    }
    std::vector<double> pa, pb, w;
    for (index_t k = 0; k < n_sweeps(); ++k) {
        const auto& mine = by_sweep[k];
        if (mine.empty()) continue;
        check();
        pa.clear();
        pb.clear();
        w.clear();
        for (index_t p : mine) {
            pa.insert(pa.end(), {a[2 * p], a[2 * p + 1]});
            pb.insert(pb.end(), {b[2 * p], b[2 * p + 1]});
            w.insert(w.end(), {windows[2 * p], windows[2 * p + 1]});
        }
        const index_t n = static_cast<index_t>(mine.size());
        const Sweep& s = *sweeps_[k];
        const std::vector<index_t> nodes_a = locate(s, pa.data(), n), nodes_b = locate(s, pb.data(), n);
        const std::vector<std::uint8_t> ok =
            cd::activate_pairs(s, cost_[k].data(), nodes_a.data(), nodes_b.data(), w.data(), n,
                               tolerance_, active_[k].data());
        for (index_t i = 0; i < n; ++i) separable[mine[i]] = ok[i];
    }
    return separable;
}

void Candidates::activate_from(const double* corners, index_t n_corners) {
    for (index_t k = 0; k < n_sweeps(); ++k) {
        mark_chords_at(*sweeps_[k], corners, n_corners, tolerance_, active_[k].data());
    }
}

CandidateColumns Candidates::refresh() {
    CandidateColumns out;
    n_columns_ = 0;
    for (index_t k = 0; k < n_sweeps(); ++k) {
        const Sweep& s = *sweeps_[k];
        auto& cols = columns_[k];
        cols.clear();
        for (std::size_t c = 0; c < s.chord_length.size(); ++c) {
            if (!active_[k][c] || blocked_[k][c]) continue;
            cols.push_back(static_cast<index_t>(c));
            out.segment.insert(out.segment.end(), s.chord_segment.begin() + 4 * c,
                               s.chord_segment.begin() + 4 * c + 4);
            out.length.push_back(s.chord_length[c]);
            out.cost.push_back(cost_[k][c]);
            out.direction.insert(out.direction.end(), {s.direction[0], s.direction[1]});
        }
        n_columns_ += static_cast<index_t>(cols.size());
    }
    return out;
}

void Candidates::locate_points(const double* a, const double* b, index_t n_points,
                               const std::function<void()>& check) {
    for (index_t k = 0; k < n_sweeps(); ++k) {
        auto& known_a = located_a_[k];
        auto& known_b = located_b_[k];
        const index_t have = static_cast<index_t>(known_a.size());
        if (have >= n_points) continue;
        // Between sweeps, the deadline: a jagged star's first rows locate 100,000 points
        // in 60 sweeps (a second and more); each sweep keeps what it has located.
        check();
        const std::vector<index_t> tail_a = locate(*sweeps_[k], a + 2 * have, n_points - have);
        const std::vector<index_t> tail_b = locate(*sweeps_[k], b + 2 * have, n_points - have);
        known_a.insert(known_a.end(), tail_a.begin(), tail_a.end());
        known_b.insert(known_b.end(), tail_b.begin(), tail_b.end());
    }
}

Candidates::PairNodes Candidates::nodes_of(const std::vector<index_t>& pairs) const {
    PairNodes nodes;
    nodes.a.resize(sweeps_.size());
    nodes.b.resize(sweeps_.size());
    for (std::size_t k = 0; k < sweeps_.size(); ++k) {
        for (index_t p : pairs) {
            nodes.a[k].push_back(located_a_[k][p]);
            nodes.b[k].push_back(located_b_[k][p]);
        }
        nodes.pa.push_back(nodes.a[k].data());
        nodes.pb.push_back(nodes.b[k].data());
    }
    return nodes;
}

SparseRows Candidates::walk_rows(const std::vector<index_t>& pairs,
                                 const std::vector<const index_t*>& column_of,
                                 const std::vector<Climb>& climbs) const {
    const PairNodes nodes = nodes_of(pairs);
    return cover_rows(sweeps_, climbs, nodes.pa, nodes.pb, column_of,
                      static_cast<index_t>(pairs.size()), n_columns_,
                      std::numeric_limits<index_t>::max());
}

namespace {

std::vector<const index_t*> pointers(const std::vector<std::vector<index_t>>& arrays) {
    std::vector<const index_t*> out;
    for (const auto& a : arrays) out.push_back(a.data());
    return out;
}

}  // namespace

void Candidates::update_kept_rows() {
    if (kept_columns_ == columns_) return;
    if (std::find(is_kept_.begin(), is_kept_.end(), 1) == is_kept_.end()) {
        kept_columns_ = columns_;
        return;
    }
    // The old columns' new numbers, and the columns that are new (the only ones walked).
    std::vector<std::int32_t> renumber;
    std::vector<std::vector<index_t>> new_column_of(sweeps_.size());
    index_t offset = 0;
    for (std::size_t k = 0; k < sweeps_.size(); ++k) {
        const std::vector<index_t>& now = columns_[k];
        const std::vector<index_t> none;
        const std::vector<index_t>& before = k < kept_columns_.size() ? kept_columns_[k] : none;
        new_column_of[k].assign(sweeps_[k]->chord_length.size(), -1);
        std::size_t i = 0;
        for (std::size_t j = 0; j < now.size(); ++j) {
            for (; i < before.size() && before[i] < now[j]; ++i) renumber.push_back(-1);
            if (i < before.size() && before[i] == now[j]) {
                renumber.push_back(static_cast<std::int32_t>(offset + j));
                ++i;
            } else {
                new_column_of[k][now[j]] = offset + static_cast<index_t>(j);
            }
        }
        for (; i < before.size(); ++i) renumber.push_back(-1);
        offset += static_cast<index_t>(now.size());
    }
    std::vector<index_t> kept;
    for (std::size_t p = 0; p < is_kept_.size(); ++p) {
        if (is_kept_[p]) kept.push_back(static_cast<index_t>(p));
    }
    const std::vector<const index_t*> pc = pointers(new_column_of);
    const SparseRows added = walk_rows(kept, pc, climbs(sweeps_, pc));
    for (std::size_t i = 0; i < kept.size(); ++i) {
        std::vector<std::int32_t>& row = kept_row_[kept[i]];
        std::vector<std::int32_t> old;
        old.swap(row);
        for (std::int32_t& c : old) c = renumber[c];
        old.erase(std::remove(old.begin(), old.end(), -1), old.end());
        const index_t r = added.row_of[i];
        row.reserve(old.size() + (added.indptr[r + 1] - added.indptr[r]));
        std::merge(old.begin(), old.end(), added.indices.begin() + added.indptr[r],
                   added.indices.begin() + added.indptr[r + 1], std::back_inserter(row));
    }
    kept_columns_ = columns_;
}

std::vector<std::vector<index_t>> Candidates::column_numbers(
    const std::vector<std::uint8_t>* keep) const {
    std::vector<std::vector<index_t>> column_of(sweeps_.size());
    index_t offset = 0;
    for (index_t k = 0; k < n_sweeps(); ++k) {
        column_of[k].assign(sweeps_[k]->chord_length.size(), -1);
        for (index_t c : columns_[k]) {
            if (!keep || (*keep)[offset]) column_of[k][c] = offset;
            ++offset;
        }
    }
    return column_of;
}

std::vector<std::uint8_t> Candidates::separated(const double* a, const double* b,
                                                index_t n_points, const index_t* columns,
                                                index_t n_columns,
                                                const std::function<void()>& check) {
    locate_points(a, b, n_points, check);
    std::vector<std::uint8_t> keep(n_columns_, 0);
    for (index_t i = 0; i < n_columns; ++i) {
        if (columns[i] >= 0 && columns[i] < n_columns_) keep[columns[i]] = 1;
    }
    const std::vector<std::vector<index_t>> column_of = column_numbers(&keep);
    const std::vector<const index_t*> pc = pointers(column_of);
    check();
    const std::vector<Climb> climb = climbs(sweeps_, pc);
    // A pair is separated where the nearest kept bridge above one of its nodes does not
    // have the other node below it too (the rest above it then do not either).
    std::vector<std::uint8_t> out(n_points, 0);
    for (index_t p = 0; p < n_points; ++p) {
        if (p % 4096 == 0) check();
        for (std::size_t k = 0; k < sweeps_.size() && !out[p]; ++k) {
            const index_t na = located_a_[k][p], nb = located_b_[k][p];
            if (na < 0 || nb < 0) continue;
            const Sweep& s = *sweeps_[k];
            const Climb& c = climb[k];
            const index_t pa = s.preorder_pos[na], pb = s.preorder_pos[nb];
            const auto apart = [&](index_t from, index_t other) {
                const index_t x = c.up[from];
                return x >= 0 && !(other >= x && other < x + s.pre_size[x]);
            };
            out[p] = apart(pa, pb) || apart(pb, pa);
        }
    }
    return out;
}

SparseRows Candidates::rows(const double* a, const double* b, index_t n_points,
                            const index_t* pairs, index_t n_pairs, index_t max_entries,
                            index_t block, const std::function<void()>& check) {
    locate_points(a, b, n_points, check);
    if (!pairs) n_pairs = n_points;
    for (index_t i = 0; i < n_pairs; ++i) {
        const index_t p = pairs ? pairs[i] : i;
        if (p < 0 || p >= n_points) throw std::invalid_argument("a pair is out of range");
    }
    const std::vector<std::vector<index_t>> column_of = column_numbers(nullptr);
    check();
    update_kept_rows();
    kept_row_.resize(n_points);
    is_kept_.resize(n_points, 0);
    SparseRows out;
    out.n_cols = n_columns_;
    const std::vector<const index_t*> pc = pointers(column_of);
    std::vector<Climb> climb;  // built at the first pair that needs walking
    std::vector<index_t> block_pairs, row_of, missing;
    for (index_t start = 0; start < n_pairs; start += block) {
        check();
        const index_t stop = std::min(n_pairs, start + block);
        block_pairs.clear();
        for (index_t i = start; i < stop; ++i) block_pairs.push_back(pairs ? pairs[i] : i);
        const PairNodes nodes = nodes_of(block_pairs);
        const std::vector<const index_t*>& pa = nodes.pa;
        const std::vector<const index_t*>& pb = nodes.pb;
        const index_t n_rows = static_cast<index_t>(out.indptr.size()) - 1;
        // The kept rows, the missing ones walked and kept first.
        const std::vector<index_t> first = first_of_row(pa, pb, stop - start, row_of);
        missing.clear();
        for (index_t i : first) {
            if (!is_kept_[block_pairs[i]]) missing.push_back(block_pairs[i]);
        }
        if (!missing.empty()) {
            if (climb.empty()) climb = climbs(sweeps_, pc);
            const SparseRows walked = walk_rows(missing, pc, climb);
            for (std::size_t i = 0; i < missing.size(); ++i) {
                const index_t r = walked.row_of[i];
                kept_row_[missing[i]].assign(walked.indices.begin() + walked.indptr[r],
                                             walked.indices.begin() + walked.indptr[r + 1]);
                is_kept_[missing[i]] = 1;
            }
        }
        for (index_t i : first) {
            const std::vector<std::int32_t>& row = kept_row_[block_pairs[i]];
            if (static_cast<index_t>(out.indices.size() + row.size()) > max_entries) {
                throw CoverTooLarge("the cover's rows exceed " + std::to_string(max_entries) +
                                    " entries");
            }
            out.indices.insert(out.indices.end(), row.begin(), row.end());
            out.indptr.push_back(static_cast<index_t>(out.indices.size()));
        }
        for (index_t r : row_of) out.row_of.push_back(r + n_rows);
    }
    return out;
}

}  // namespace cd
