// Robust orientation of three points (Shewchuk, "Adaptive Precision Floating-Point
// Arithmetic and Fast Robust Geometric Predicates", 1997): a floating-point filter, and
// exact expansion arithmetic only when the filter cannot decide the sign.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

namespace cd {

// a + b = hi + lo exactly (Knuth's two-sum).
inline void two_sum(double a, double b, double& hi, double& lo) {
    hi = a + b;
    double bv = hi - a;
    double av = hi - bv;
    lo = (a - av) + (b - bv);
}

// a * b = hi + lo exactly (the fused multiply-add gives the rounding error).
inline void two_product(double a, double b, double& hi, double& lo) {
    hi = a * b;
    lo = std::fma(a, b, -hi);
}

// Adds b to a nonoverlapping expansion e (increasing magnitude), keeping it one.
inline void grow_expansion(std::vector<double>& e, double b) {
    double q = b;
    for (double& component : e) {
        double hi, lo;
        two_sum(q, component, hi, lo);
        component = lo;
        q = hi;
    }
    e.push_back(q);
}

// Sign of a nonoverlapping expansion: that of its largest nonzero component.
inline int expansion_sign(const std::vector<double>& e) {
    for (auto it = e.rbegin(); it != e.rend(); ++it) {
        if (*it > 0) return 1;
        if (*it < 0) return -1;
    }
    return 0;
}

// Exact sign of det [[ax - cx, ay - cy], [bx - cx, by - cy]].
inline int orient2d_exact(double ax, double ay, double bx, double by, double cx, double cy) {
    double acx[2], acy[2], bcx[2], bcy[2];
    two_sum(ax, -cx, acx[1], acx[0]);
    two_sum(ay, -cy, acy[1], acy[0]);
    two_sum(bx, -cx, bcx[1], bcx[0]);
    two_sum(by, -cy, bcy[1], bcy[0]);
    std::vector<double> e;
    e.reserve(17);
    for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
            double hi, lo;
            two_product(acx[i], bcy[j], hi, lo);
            grow_expansion(e, lo);
            grow_expansion(e, hi);
            two_product(-acy[i], bcx[j], hi, lo);
            grow_expansion(e, lo);
            grow_expansion(e, hi);
        }
    }
    return expansion_sign(e);
}

// Sign of the orientation of (a, b, c): +1 when c lies left of the directed line a -> b,
// -1 right, 0 on it. Exact for any double inputs.
inline int orient2d(double ax, double ay, double bx, double by, double cx, double cy) {
    const double detleft = (ax - cx) * (by - cy);
    const double detright = (ay - cy) * (bx - cx);
    const double det = detleft - detright;
    const double eps = std::numeric_limits<double>::epsilon() * 0.5;
    const double bound = (3.0 + 16.0 * eps) * eps * (std::fabs(detleft) + std::fabs(detright));
    if (det > bound) return 1;
    if (-det > bound) return -1;
    return orient2d_exact(ax, ay, bx, by, cx, cy);
}

}  // namespace cd
