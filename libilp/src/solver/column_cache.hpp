// The refinement's memory of the columns it has asked the estimator for, by light position. A
// Nelder-Mead simplex that starts again from a light's position (every trial of the continuous
// search, every sweep) asks for the same few points again: on the demo flat's brief 37 % of the
// refinement's columns were repeats, 90 % of them within the last 4,000 asked for. An estimator
// gives the same numbers for the same inputs (the plugin contract's determinism; the
// conformance suite checks it), so a kept column is the one a new call would return, bit for bit.
//
// Two generations bound the memory: columns go into the current one; when it is full it becomes
// the previous one (the older is dropped), and a column found in the previous one moves back.
// Each generation stores its columns one after another in one buffer that keeps its capacity
// when the generation is dropped, so that a long refinement does not allocate and free a column
// per estimator call (on the demo brief that churn was ~3 % of the solve, page faults included).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "ilp/math.hpp"

namespace ilp::solver {

class ColumnCache {
public:
    static constexpr size_t kDefaultBudgetBytes = size_t(64) << 20;

    // `column_size` floats per column (3 N_s); at most about `budget_bytes` of columns kept.
    explicit ColumnCache(size_t column_size, size_t budget_bytes = kDefaultBudgetBytes);

    // Copies the column kept for exactly this position (bit pattern) into `out`; false if none.
    bool find(Vec3 position, float* out);
    void insert(Vec3 position, const float* column);

    size_t hits() const { return hits_; }
    size_t misses() const { return misses_; }

private:
    using Key = std::array<uint32_t, 3>;
    struct KeyHash {
        size_t operator()(const Key& k) const;
    };
    struct Generation {
        std::unordered_map<Key, size_t, KeyHash> slot;  // position -> index of its column in data
        std::vector<float> data;                        // the columns, column_size_ floats each
        void clear() {
            slot.clear();
            data.clear();  // the capacity stays
        }
    };
    static Key key_of(Vec3 p);
    void keep(const Key& key, const float* column);

    size_t column_size_;
    size_t per_generation_;
    Generation current_, previous_;
    size_t hits_ = 0, misses_ = 0;
};

}  // namespace ilp::solver
