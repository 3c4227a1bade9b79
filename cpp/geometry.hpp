// Points in the plane and the exact tests on them that the planar core's files share.
#pragma once

#include <algorithm>

#include "predicates.hpp"

namespace cd {

struct XY {
    double x, y;
};

// +1 when c lies left of the directed line a -> b, -1 right, 0 on it (exact).
inline int orient(const XY& a, const XY& b, const XY& c) {
    return orient2d(a.x, a.y, b.x, b.y, c.x, c.y);
}

// Whether p lies in the box spanned by a and b (for a p on the line ab: on the segment).
inline bool in_box(const XY& a, const XY& b, const XY& p) {
    return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
           p.y <= std::max(a.y, b.y);
}

}  // namespace cd
