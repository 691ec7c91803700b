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

void ColumnCache::keep(const Key& key, const float* column) {
    const auto [it, added] = current_.slot.try_emplace(key, current_.data.size() / column_size_);
    if (added) {
        if (current_.data.capacity() == 0) current_.data.reserve(per_generation_ * column_size_);
        current_.data.insert(current_.data.end(), column, column + column_size_);
    } else {
        std::copy(column, column + column_size_, current_.data.begin() + std::ptrdiff_t(it->second * column_size_));
    }
    if (current_.slot.size() >= per_generation_) {
        std::swap(previous_, current_);
        current_.clear();
    }
}

bool ColumnCache::find(Vec3 position, float* out) {
    const Key key = key_of(position);
    auto it = current_.slot.find(key);
    if (it != current_.slot.end()) {
        const float* c = current_.data.data() + it->second * column_size_;
        std::copy(c, c + column_size_, out);
        ++hits_;
        return true;
    }
    auto old = previous_.slot.find(key);
    if (old == previous_.slot.end()) {
        ++misses_;
        return false;
    }
    const float* c = previous_.data.data() + old->second * column_size_;
    std::copy(c, c + column_size_, out);
    previous_.slot.erase(old);  // its floats stay in the buffer, unreferenced, until the generation goes
    keep(key, out);
    ++hits_;
    return true;
}

void ColumnCache::insert(Vec3 position, const float* column) { keep(key_of(position), column); }

}  // namespace ilp::solver
