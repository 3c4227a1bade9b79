// Iso-lines of a binary image by marching squares (contours.cpp): the contours that
// skimage.measure.find_contours(image, 0.5, positive_orientation="high") gives for a 0/1
// image, point for point and in the same order, traced and joined in one pass here
// (its joining runs in Python and was half the time of reading a silhouette).
#pragma once

#include <cstdint>
#include <vector>

#include "core.hpp"

namespace cd {

struct Contours {
    std::vector<double> points;  // (n, 2) (row, column), contour after contour
    std::vector<index_t> start;  // (k + 1,) where each contour starts in points
};

// The 0.5 level lines of a (rows, cols) 0/1 image (row-major), pixels face-connected.
Contours binary_contours(const std::uint8_t* image, index_t rows, index_t cols);

}  // namespace cd
