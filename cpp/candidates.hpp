// The candidate cuts of one polygon over all its sweeps (candidates.cpp): which chords
// are candidates, their order as the cover's columns, and the cover's rows of mutex
// pairs over them, each pair located once per sweep and kept for later rounds.
#pragma once

#include <functional>
#include <vector>

#include "cover.hpp"

namespace cd {

// The frozen candidates, in column order: sweep by sweep, chords by index.
struct CandidateColumns {
    std::vector<double> segment;    // (K, 2, 2)
    std::vector<double> length;     // (K,)
    std::vector<double> cost;       // (K,)
    std::vector<double> direction;  // (K, 2)
};

class Candidates {
  public:
    explicit Candidates(double tolerance) : tolerance_(tolerance) {}

    // Adds a sweep (kept by the caller) whose chords cost `chord_cost` (infinity where
    // blocked) and may not be candidates where `blocked`; returns its index.
    index_t add_sweep(const Sweep* sweep, std::vector<double> chord_cost,
                      std::vector<std::uint8_t> blocked);

    // The first sweep whose direction is within `tolerance` of (dx, dy) (|cross| below
    // it), or -1.
    index_t find_direction(double dx, double dy, double tolerance) const;

    // Pair p was found by sweep direction[p]: the cheapest chord separating it within
    // its window on each branch becomes a candidate (activate_pairs in cover.hpp), sweep
    // by sweep in increasing order, `check` called before each. Which pairs some chord
    // of positive length separates.
    std::vector<std::uint8_t> activate_pairs(const index_t* direction, const double* a,
                                             const double* b, const double* windows,
                                             index_t n_pairs,
                                             const std::function<void()>& check);

    // The chords of positive length out of any of `corners` (within the tolerance), in
    // every sweep, become candidates.
    void activate_from(const double* corners, index_t n_corners);

    // Freezes the candidates as the columns of the next rows.
    CandidateColumns refresh();

    // The rows of pairs `pairs` (all n_points pairs when null) over the frozen columns,
    // built a block of `block` pairs at a time with `check` called before each; pairs in
    // the same nodes everywhere share a row within a block. Points only ever grow by
    // appending: each is located once per sweep. A pair's row over all columns is kept:
    // after a refresh only the entries of the new columns are walked, the kept ones
    // renumbered (the columns only ever grow, and keep their order), so a round costs
    // the rows' new entries, not all of them again.
    SparseRows rows(const double* a, const double* b, index_t n_points, const index_t* pairs,
                    index_t n_pairs, index_t max_entries, index_t block,
                    const std::function<void()>& check);

    // Which of the n_points pairs some of `columns` (frozen column numbers) alone
    // separates: a cover's test of the pairs outside its rows, a few look-ups a pair.
    std::vector<std::uint8_t> separated(const double* a, const double* b, index_t n_points,
                                        const index_t* columns, index_t n_columns,
                                        const std::function<void()>& check);

    index_t n_sweeps() const { return static_cast<index_t>(sweeps_.size()); }
    index_t n_columns() const { return n_columns_; }

  private:
    // Each of the n_points pairs' points located in every sweep (those not yet located),
    // `check` called before each sweep.
    void locate_points(const double* a, const double* b, index_t n_points,
                       const std::function<void()>& check);
    // The nodes of `pairs` in every sweep, with a pointer to each sweep's list.
    struct PairNodes {
        std::vector<std::vector<index_t>> a, b;
        std::vector<const index_t*> pa, pb;
    };
    PairNodes nodes_of(const std::vector<index_t>& pairs) const;
    // Each sweep's chords by column (-1 where none, or where `keep` is given and not set).
    std::vector<std::vector<index_t>> column_numbers(const std::vector<std::uint8_t>* keep) const;
    // Brings every kept row to the current columns.
    void update_kept_rows();
    // Computes and keeps the rows of `pairs` (over columns with column_of[k][chord] >= 0).
    SparseRows walk_rows(const std::vector<index_t>& pairs,
                         const std::vector<const index_t*>& column_of,
                         const std::vector<Climb>& climbs) const;

    double tolerance_;
    std::vector<const Sweep*> sweeps_;
    std::vector<std::vector<double>> cost_;
    std::vector<std::vector<std::uint8_t>> blocked_, active_;
    std::vector<std::vector<index_t>> columns_;  // per sweep, its frozen candidate chords
    std::vector<std::vector<index_t>> located_a_, located_b_;
    index_t n_columns_ = 0;
    // Each pair's row over all the columns as of kept_columns_ (sweep by sweep), if kept.
    std::vector<std::vector<std::int32_t>> kept_row_;
    std::vector<std::uint8_t> is_kept_;
    std::vector<std::vector<index_t>> kept_columns_;
};

}  // namespace cd
