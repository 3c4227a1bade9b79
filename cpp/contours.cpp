// Marching squares over a 0/1 image and the joining of its segments into contours, in
// the order and orientation skimage.measure.find_contours gives (see contours.hpp).
#include <deque>
#include <map>
#include <unordered_map>
#include <utility>

#include "contours.hpp"

namespace cd {

namespace {

using Point = std::pair<double, double>;

struct PointHash {
    std::size_t operator()(const Point& p) const {
        const std::size_t a = std::hash<double>()(p.first), b = std::hash<double>()(p.second);
        return a ^ (b + 0x9e3779b97f4a7c15ull + (a << 6) + (a >> 2));
    }
};

double fraction(double from, double to, double level) {
    return to == from ? 0.0 : (level - from) / (to - from);
}

// The segments of each square, row by row, lower values on the left of each segment
// (low-valued pixels face-connected: squares 6 and 9 split as skimage splits them).
std::vector<std::pair<Point, Point>> segments_of(const std::uint8_t* image, index_t rows,
                                                 index_t cols) {
    const double level = 0.5;
    std::vector<std::pair<Point, Point>> out;
    for (index_t r0 = 0; r0 + 1 < rows; ++r0) {
        for (index_t c0 = 0; c0 + 1 < cols; ++c0) {
            const index_t r1 = r0 + 1, c1 = c0 + 1;
            const double ul = image[r0 * cols + c0], ur = image[r0 * cols + c1];
            const double ll = image[r1 * cols + c0], lr = image[r1 * cols + c1];
            const int square = (ul > level) + 2 * (ur > level) + 4 * (ll > level) +
                               8 * (lr > level);
            if (square == 0 || square == 15) continue;
            const double r0d = static_cast<double>(r0), c0d = static_cast<double>(c0);
            const Point top{r0d, c0d + fraction(ul, ur, level)};
            const Point bottom{static_cast<double>(r1), c0d + fraction(ll, lr, level)};
            const Point left{r0d + fraction(ul, ll, level), c0d};
            const Point right{r0d + fraction(ur, lr, level), static_cast<double>(c1)};
            switch (square) {
                case 1: out.push_back({top, left}); break;
                case 2: out.push_back({right, top}); break;
                case 3: out.push_back({right, left}); break;
                case 4: out.push_back({left, bottom}); break;
                case 5: out.push_back({top, bottom}); break;
                case 6:
                    out.push_back({right, top});
                    out.push_back({left, bottom});
                    break;
                case 7: out.push_back({right, bottom}); break;
                case 8: out.push_back({bottom, right}); break;
                case 9:
                    out.push_back({top, left});
                    out.push_back({bottom, right});
                    break;
                case 10: out.push_back({bottom, top}); break;
                case 11: out.push_back({bottom, left}); break;
                case 12: out.push_back({left, right}); break;
                case 13: out.push_back({top, right}); break;
                case 14: out.push_back({left, top}); break;
                default: break;
            }
        }
    }
    return out;
}

}  // namespace

Contours binary_contours(const std::uint8_t* image, index_t rows, index_t cols) {
    // Segments join head to tail; a contour is known by its creation number, and of two
    // joined contours the first created stays (so contours come top to bottom).
    struct Held {
        std::deque<Point>* contour;
        index_t number;
    };
    std::map<index_t, std::deque<Point>> contours;
    std::unordered_map<Point, Held, PointHash> starts, ends;
    auto take = [](std::unordered_map<Point, Held, PointHash>& map, const Point& p) {
        const auto it = map.find(p);
        if (it == map.end()) return Held{nullptr, -1};
        const Held held = it->second;
        map.erase(it);
        return held;
    };
    index_t next = 0;
    for (const auto& [from, to] : segments_of(image, rows, cols)) {
        if (from == to) continue;
        const Held tail = take(starts, to), head = take(ends, from);
        if (tail.contour && head.contour) {
            if (tail.contour == head.contour) {
                head.contour->push_back(to);  // the contour closes
            } else if (tail.number > head.number) {
                head.contour->insert(head.contour->end(), tail.contour->begin(),
                                     tail.contour->end());
                contours.erase(tail.number);
                starts[head.contour->front()] = head;
                ends[head.contour->back()] = head;
            } else {
                tail.contour->insert(tail.contour->begin(), head.contour->begin(),
                                     head.contour->end());
                starts.erase(head.contour->front());
                contours.erase(head.number);
                starts[tail.contour->front()] = tail;
                ends[tail.contour->back()] = tail;
            }
        } else if (!tail.contour && !head.contour) {
            std::deque<Point>& added = contours[next];
            added = {from, to};
            starts[from] = {&added, next};
            ends[to] = {&added, next};
            ++next;
        } else if (!head.contour) {
            tail.contour->push_front(from);
            starts[from] = tail;
        } else {
            head.contour->push_back(to);
            ends[to] = head;
        }
    }
    Contours out;
    out.start.push_back(0);
    for (const auto& [number, contour] : contours) {
        for (auto it = contour.rbegin(); it != contour.rend(); ++it) {  // "high" orientation
            out.points.push_back(it->first);
            out.points.push_back(it->second);
        }
        out.start.push_back(static_cast<index_t>(out.points.size() / 2));
    }
    return out;
}

}  // namespace cd
