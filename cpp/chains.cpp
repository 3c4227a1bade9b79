// The chain walk (chains.hpp), step for step as planar/merging.py's _Shifter had it.
#include "chains.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "geometry.hpp"
#include "slide.hpp"

namespace cd {

namespace {

// numpy's sum of a float64 array (pairwise: blocks of eight lanes), so that a sum and a
// mean compare as they did.
double pairwise_sum(const double* a, std::size_t n) {
    if (n < 8) {
        double s = 0.0;
        for (std::size_t i = 0; i < n; ++i) s += a[i];
        return s;
    }
    if (n <= 128) {
        double r[8];
        for (int j = 0; j < 8; ++j) r[j] = a[j];
        std::size_t i = 8;
        for (; i < n - (n % 8); i += 8) {
            for (int j = 0; j < 8; ++j) r[j] += a[i + j];
        }
        double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) s += a[i];
        return s;
    }
    std::size_t half = n / 2;
    half -= half % 8;
    return pairwise_sum(a, half) + pairwise_sum(a + half, n - half);
}

struct Chain {
    std::vector<index_t> parts;  // in order
    std::vector<index_t> cuts;   // cuts[i] between parts[i] and parts[i + 1]
    index_t closing = -1;        // a closed chain's last cut, back to its first part
};

class Shifter {
  public:
    Shifter(const std::vector<double>& boundary, std::vector<PartRingList> parts,
            std::vector<double> depths, std::vector<double> segments, std::vector<double> lengths,
            std::vector<double> directions, const ChainSettings& settings)
        : boundary_(boundary), parts_(std::move(parts)), live_(parts_.size(), 1),
          depths_(std::move(depths)), segments_(std::move(segments)), lengths_(std::move(lengths)),
          directions_(std::move(directions)), alive_(lengths_.size(), 1), set_(settings) {}

    void run() {
        if (lengths_.size() < 2) return;
        while (one_pass()) {
        }
    }

    ShiftedChains result() {
        ShiftedChains out;
        for (std::size_t i = 0; i < parts_.size(); ++i) {
            if (!live_[i]) continue;
            out.parts.push_back(std::move(parts_[i]));
            out.depths.push_back(depths_[i]);
        }
        for (std::size_t k = 0; k < lengths_.size(); ++k) {
            if (!alive_[k]) continue;
            out.segments.insert(out.segments.end(), segments_.begin() + 4 * k,
                                segments_.begin() + 4 * k + 4);
            out.lengths.push_back(lengths_[k]);
            out.directions.push_back(directions_[2 * k]);
            out.directions.push_back(directions_[2 * k + 1]);
        }
        out.joined = joined_;
        out.moved = moved_;
        return out;
    }

  private:
    const std::vector<double>& boundary_;
    std::vector<PartRingList> parts_;  // a removed part has no rings
    std::vector<std::uint8_t> live_;
    std::vector<double> depths_, segments_, lengths_, directions_;
    std::vector<std::uint8_t> alive_;
    const ChainSettings& set_;
    index_t joined_ = 0, moved_ = 0;

    index_t n_cuts() const { return static_cast<index_t>(lengths_.size()); }

    // The parts on either side of each live cut (owner), which cuts are valid (alive,
    // between two parts), and each part's valid cuts in increasing order.
    void graph(std::vector<index_t>& owner, std::vector<std::uint8_t>& valid,
               std::map<index_t, std::vector<index_t>>& cuts_of) const {
        owner = cut_owners(parts_, segments_, set_.tol);
        valid.assign(n_cuts(), 0);
        cuts_of.clear();
        for (index_t k = 0; k < n_cuts(); ++k) {
            const index_t a = owner[2 * k], b = owner[2 * k + 1];
            valid[k] = alive_[k] && a >= 0 && b >= 0 && a != b;
            if (!valid[k]) continue;
            cuts_of[a].push_back(k);
            cuts_of[b].push_back(k);
        }
    }

    // Cuts whose two ends lie on the polygon's boundary and on which no other valid cut
    // ends (a cut another one ends on holds it up); ends shared with its own (a corner both
    // leave from) do not hold it.
    std::vector<std::uint8_t> slidable(const std::vector<std::uint8_t>& valid) const {
        const index_t k_cuts = n_cuts();
        const std::vector<double> to_boundary = segment_distances(
            segments_.data(), 2 * k_cuts, boundary_.data(),
            static_cast<index_t>(boundary_.size() / 4));
        std::vector<std::uint8_t> ok(k_cuts, 0);
        for (index_t k = 0; k < k_cuts; ++k) {
            ok[k] = to_boundary[2 * k] < set_.tol && to_boundary[2 * k + 1] < set_.tol && valid[k];
        }
        for (index_t k = 0; k < k_cuts; ++k) {
            if (ok[k] && cut_is_held(segments_, k, set_.tol, &valid)) ok[k] = 0;
        }
        return ok;
    }

    std::vector<Chain> chains(const std::vector<index_t>& owner,
                              const std::map<index_t, std::vector<index_t>>& cuts_of) const {
        auto other = [&](index_t k, index_t i) {
            return owner[2 * k] == i ? owner[2 * k + 1] : owner[2 * k];
        };
        std::set<index_t> link;  // parts with two cuts, to two different parts
        for (const auto& [i, ks] : cuts_of) {
            if (ks.size() == 2 && other(ks[0], i) != other(ks[1], i)) link.insert(i);
        }
        std::set<index_t> seen;
        std::vector<Chain> out;
        for (const index_t start : link) {
            if (seen.count(start)) continue;
            // walk both ways from `start` to the chain's ends
            std::vector<std::pair<std::vector<index_t>, std::vector<index_t>>> sides;
            bool closed = false;
            for (const index_t k0 : cuts_of.at(start)) {
                std::vector<index_t> walk_parts, walk_cuts;
                index_t i = start, k = k0;
                while (true) {
                    const index_t j = other(k, i);
                    walk_cuts.push_back(k);
                    walk_parts.push_back(j);
                    if (j == start) {
                        closed = true;
                        break;
                    }
                    if (!link.count(j)) break;
                    const std::vector<index_t>& next = cuts_of.at(j);
                    k = next[0] != k ? next[0] : next[1];
                    i = j;
                }
                sides.emplace_back(std::move(walk_parts), std::move(walk_cuts));
                if (closed) break;
            }
            Chain chain;
            if (closed) {
                const auto& [walk_parts, walk_cuts] = sides[0];
                chain.parts.push_back(start);
                chain.parts.insert(chain.parts.end(), walk_parts.begin(), walk_parts.end() - 1);
                chain.cuts.assign(walk_cuts.begin(), walk_cuts.end() - 1);
                chain.closing = walk_cuts.back();
                seen.insert(chain.parts.begin(), chain.parts.end());
            } else {
                const auto& [left_parts, left_cuts] = sides[0];
                const auto& [right_parts, right_cuts] = sides[1];
                chain.parts.assign(left_parts.rbegin(), left_parts.rend());
                chain.parts.push_back(start);
                chain.parts.insert(chain.parts.end(), right_parts.begin(), right_parts.end());
                chain.cuts.assign(left_cuts.rbegin(), left_cuts.rend());
                chain.cuts.insert(chain.cuts.end(), right_cuts.begin(), right_cuts.end());
                for (const index_t p : chain.parts) {
                    if (link.count(p)) seen.insert(p);
                }
            }
            out.push_back(std::move(chain));
        }
        return out;
    }

    // Whether a closed chain may hold with one part fewer, by a rough measure (merging.py's
    // _room): each part could span extent * sqrt(limit / depth), and the room to grow must
    // add up to `room` of the mean span.
    bool has_room(const std::vector<index_t>& order, const std::vector<index_t>& ring_cuts) const {
        const std::size_t n = order.size();
        std::vector<XY> mids(n);
        for (std::size_t i = 0; i < n; ++i) {
            const double* s = segments_.data() + 4 * ring_cuts[i];
            mids[i] = {(s[0] + s[2]) / 2.0, (s[1] + s[3]) / 2.0};
        }
        std::vector<double> span(n), gain(n);
        for (std::size_t i = 0; i < n; ++i) {
            const XY& before = mids[(i + n - 1) % n];
            const double extent = norm(mids[i].x - before.x, mids[i].y - before.y);
            const double depth = std::max(depths_[order[i]], 1e-6 * set_.limit);
            span[i] = extent * std::sqrt(set_.limit / depth);
            gain[i] = span[i] - extent;
        }
        const double mean = pairwise_sum(span.data(), n) / static_cast<double>(n);
        return pairwise_sum(gain.data(), n) >= set_.room * mean;
    }

    // Walk one chain; true (and the changes kept) if it joined parts.
    bool walk(const std::vector<index_t>& seq, const std::vector<index_t>& cuts,
              const std::vector<std::uint8_t>& can_slide) {
        std::map<index_t, std::optional<PartRingList>> parts;
        std::map<index_t, double> depths;
        for (const index_t i : seq) {
            parts[i] = parts_[i];
            depths[i] = depths_[i];
        }
        std::map<index_t, std::vector<double>> moved;
        std::vector<index_t> removed;
        index_t here = seq[0];
        const double inf = std::numeric_limits<double>::infinity();
        for (std::size_t step = 0; step < cuts.size(); ++step) {
            const index_t k = cuts[step], ahead = seq[step + 1];
            if (!parts[ahead]) break;  // (a chain's two ends are one part: it was joined)
            const PartRingList& a = *parts[here];
            const PartRingList& b = *parts[ahead];
            std::optional<std::vector<double>> joined = join_parts(a, b);
            double depth = inf;
            if (joined) {
                depth = clockwise_depth(*joined, set_.spacing, set_.exact_hull_vertices);
                if (depth <= set_.limit) {
                    parts[here] = PartRingList{std::move(*joined)};
                    depths[here] = depth;
                    parts[ahead] = std::nullopt;
                    removed.push_back(k);
                    continue;
                }
            }
            if (step + 1 >= cuts.size() || !can_slide[k] || !std::isfinite(depth)) break;
            const SlideSettings slide{set_.limit, set_.tol, set_.spacing, set_.exact_hull_vertices,
                                      set_.slide_tolerance, set_.slide_evals};
            std::optional<Slid> slid = slide_cut(a[0], b[0], segments_.data() + 4 * k,
                                                 segments_.data() + 4 * cuts[step + 1], depth,
                                                 slide);
            if (!slid) {
                here = ahead;
                continue;
            }
            parts[here] = PartRingList{std::move(slid->grown)};
            depths[here] = slid->grown_depth;
            parts[ahead] = PartRingList{std::move(slid->rest)};
            depths[ahead] = slid->rest_depth;
            moved[k] = std::vector<double>(slid->chord, slid->chord + 4);
            here = ahead;
        }
        if (removed.empty()) return false;
        for (const index_t i : seq) {
            if (parts[i]) {
                parts_[i] = *parts[i];
                depths_[i] = depths[i];
            } else {
                parts_[i].clear();
                live_[i] = 0;
            }
        }
        for (const auto& [k, chord] : moved) {
            place_cut(segments_, lengths_, directions_, k, chord[0], chord[1], chord[2], chord[3]);
        }
        for (const index_t k : removed) alive_[k] = 0;
        joined_ += static_cast<index_t>(removed.size());
        moved_ += static_cast<index_t>(moved.size());
        return true;
    }

    bool one_pass() {
        std::vector<index_t> owner;
        std::vector<std::uint8_t> valid;
        std::map<index_t, std::vector<index_t>> cuts_of;
        graph(owner, valid, cuts_of);
        const std::vector<std::uint8_t> can_slide = slidable(valid);
        for (const Chain& chain : chains(owner, cuts_of)) {
            const std::vector<index_t>& order = chain.parts;
            const std::size_t n = order.size();
            if (n < 3 || (set_.closed_only && chain.closing < 0)) continue;
            std::vector<std::pair<std::vector<index_t>, std::vector<index_t>>> tries;
            if (chain.closing >= 0) {
                std::vector<index_t> ring_cuts = chain.cuts;
                ring_cuts.push_back(chain.closing);  // ring_cuts[i] joins order[i], order[i + 1]
                if (!has_room(order, ring_cuts)) continue;
                // around a ring: from its shallowest part, towards its shallower side
                std::size_t s = 0;
                for (std::size_t i = 1; i < n; ++i) {
                    if (depths_[order[i]] < depths_[order[s]]) s = i;
                }
                const bool forward = depths_[order[(s + 1) % n]] <= depths_[order[(s + n - 1) % n]];
                std::vector<index_t> seq, seq_cuts;
                for (std::size_t t = 0; t < n; ++t) {
                    seq.push_back(order[forward ? (s + t) % n : (s + n - t) % n]);
                }
                for (std::size_t t = 0; t + 1 < n; ++t) {
                    seq_cuts.push_back(ring_cuts[forward ? (s + t) % n : (s + 2 * n - t - 1) % n]);
                }
                tries.emplace_back(std::move(seq), std::move(seq_cuts));
            } else {
                tries.emplace_back(order, chain.cuts);
                tries.emplace_back(std::vector<index_t>(order.rbegin(), order.rend()),
                                   std::vector<index_t>(chain.cuts.rbegin(), chain.cuts.rend()));
            }
            for (const auto& [seq, seq_cuts] : tries) {
                if (walk(seq, seq_cuts, can_slide)) return true;
            }
        }
        return false;
    }
};

}  // namespace

ShiftedChains shift_joins(const std::vector<double>& boundary, std::vector<PartRingList> parts,
                          std::vector<double> depths, std::vector<double> segments,
                          std::vector<double> lengths, std::vector<double> directions,
                          const ChainSettings& settings) {
    Shifter shifter(boundary, std::move(parts), std::move(depths), std::move(segments),
                    std::move(lengths), std::move(directions), settings);
    shifter.run();
    return shifter.result();
}

}  // namespace cd
