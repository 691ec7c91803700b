#include "solver/column_cache.hpp"

#include <algorithm>
#include <cstring>

namespace ilp::solver {

ColumnCache::ColumnCache(size_t column_size, size_t budget_bytes)
    : column_size_(column_size),
      per_generation_(std::max<size_t>(1, budget_bytes / 2 / std::max<size_t>(1, column_size * sizeof(float)))) {}

size_t ColumnCache::KeyHash::operator()(const Key& k) const {
    uint64_t h = 0x9E3779B97F4A7C15ull;
    for (uint32_t v : k) h = (h ^ v) * 0xBF58476D1CE4E5B9ull;
    return size_t(h ^ (h >> 31));
}

ColumnCache::Key ColumnCache::key_of(Vec3 p) {
    Key k;
    static_assert(sizeof(float) == sizeof(uint32_t), "float is 32 bits");
    std::memcpy(&k[0], &p.x, sizeof(float));
    std::memcpy(&k[1], &p.y, sizeof(float));
    std::memcpy(&k[2], &p.z, sizeof(float));
    return k;
}

void ColumnCache::keep(const Key& key, std::vector<float> column) {
    current_[key] = std::move(column);
    if (current_.size() >= per_generation_) {
        previous_ = std::move(current_);
        current_ = Generation{};
    }
}

bool ColumnCache::find(Vec3 position, float* out) {
    const Key key = key_of(position);
    auto it = current_.find(key);
    if (it != current_.end()) {
        std::copy(it->second.begin(), it->second.end(), out);
        ++hits_;
        return true;
    }
    auto old = previous_.find(key);
    if (old == previous_.end()) {
        ++misses_;
        return false;
    }
    std::copy(old->second.begin(), old->second.end(), out);
    std::vector<float> column = std::move(old->second);
    previous_.erase(old);
    keep(key, std::move(column));
    ++hits_;
    return true;
}

void ColumnCache::insert(Vec3 position, const float* column) {
    keep(key_of(position), std::vector<float>(column, column + column_size_));
}

}  // namespace ilp::solver
