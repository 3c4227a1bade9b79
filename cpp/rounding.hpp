// Covers of a small (reduced) set cover read off its LP solution, and the local search
// that improves them (rounding.cpp). Every choice breaks ties to the lowest column, so a
// cover is a function of its input alone.
#pragma once

#include <cstdint>
#include <vector>

#include "core.hpp"

namespace cd {

// A 0/1 matrix held both ways: the columns of each row and the rows of each column, in
// increasing order.
struct CoverMatrix {
    index_t n_rows = 0, n_cols = 0;
    std::vector<std::vector<index_t>> row_cols, col_rows;
};

// From sorted column lists: row r is indices[indptr[r]:indptr[r + 1]] (CSR, no values).
CoverMatrix cover_matrix(const index_t* indptr, const std::int32_t* indices, index_t n_rows,
                         index_t n_cols);

// The paper's rounding: columns by decreasing LP value x (then cost, then index) while
// they cover a new row, then each taken column, most expensive first, dropped if the
// others still cover every row. Sorted columns.
std::vector<index_t> lp_order_cover(const CoverMatrix& m, const double* cost, const double* x);

// Chvatal's greedy after the columns `taken`: the column of least cost per newly covered
// row (the first of equal ratios) until every row is covered. Sorted, unique columns.
std::vector<index_t> ratio_greedy_cover(const CoverMatrix& m, const double* cost,
                                        const std::vector<index_t>& taken);

// A cover no single drop or swap makes cheaper (most expensive column first, until
// nothing moves): a column no row needs alone goes; one whose lone rows a cheaper
// column covers too is swapped for the cheapest such. Sorted columns.
std::vector<index_t> improve_cover(const CoverMatrix& m, const double* cost,
                                   std::vector<index_t> cover);

// Connected components of the row-column graph over the rows with an entry.
index_t cover_blocks(const CoverMatrix& m);

}  // namespace cd
