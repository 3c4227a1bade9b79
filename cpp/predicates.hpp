// Robust orientation of three points (Shewchuk, "Adaptive Precision Floating-Point
// Arithmetic and Fast Robust Geometric Predicates", 1997): a floating-point filter, and
// exact expansion arithmetic only when the filter cannot decide the sign.
#pragma once

#include <cmath>
#include <limits>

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

// A nonoverlapping expansion (increasing magnitude) on the stack: the exact orientation
// needs at most 16 components, and it runs often on collinear input (traced pixel
// outlines), where a heap allocation a call would cost more than the arithmetic.
struct Expansion {
    double component[17];
    int size = 0;

    // Adds b, keeping the expansion nonoverlapping.
    void grow(double b) {
        double q = b;
        for (int i = 0; i < size; ++i) {
            double hi, lo;
            two_sum(q, component[i], hi, lo);
            component[i] = lo;
            q = hi;
        }
        component[size++] = q;
    }

    // Its sign: that of its largest nonzero component.
    int sign() const {
        for (int i = size - 1; i >= 0; --i) {
            if (component[i] > 0) return 1;
            if (component[i] < 0) return -1;
        }
        return 0;
    }
};

// Exact sign of det [[ax - cx, ay - cy], [bx - cx, by - cy]].
inline int orient2d_exact(double ax, double ay, double bx, double by, double cx, double cy) {
    double acx[2], acy[2], bcx[2], bcy[2];
    two_sum(ax, -cx, acx[1], acx[0]);
    two_sum(ay, -cy, acy[1], acy[0]);
    two_sum(bx, -cx, bcx[1], bcx[0]);
    two_sum(by, -cy, bcy[1], bcy[0]);
    if (acx[0] == 0 && acy[0] == 0 && bcx[0] == 0 && bcy[0] == 0) {
        // The differences are exact (the common case: points on a grid, or close
        // together), so the determinant is the four-term expansion of two products.
        double p_hi, p_lo, q_hi, q_lo;
        two_product(acx[1], bcy[1], p_hi, p_lo);
        two_product(-acy[1], bcx[1], q_hi, q_lo);
        Expansion e;
        e.grow(p_lo);
        e.grow(p_hi);
        e.grow(q_lo);
        e.grow(q_hi);
        return e.sign();
    }
    Expansion e;
    for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 2; ++j) {
            double hi, lo;
            two_product(acx[i], bcy[j], hi, lo);
            e.grow(lo);
            e.grow(hi);
            two_product(-acy[i], bcx[j], hi, lo);
            e.grow(lo);
            e.grow(hi);
        }
    }
    return e.sign();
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
