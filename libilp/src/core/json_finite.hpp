// JSON has no spelling for inf or NaN (nlohmann writes null): an output holding one would be
// silently wrong. Walks a document about to be written and throws ilp::Error naming the first
// non-finite number by its path ("lights[0].flux[1]"). Outputs are a few levels deep.
#pragma once
#include <cmath>
#include <string>

#include "ilp/error.hpp"

namespace ilp::core {

template <class Json>
void require_finite_numbers(const Json& j, const std::string& what, const std::string& path = "") {
    if (j.is_number_float()) {
        const double v = j.template get<double>();
        if (!std::isfinite(v))
            throw Error(what + ": " + path + " is " + (std::isnan(v) ? "NaN" : v > 0 ? "+inf" : "-inf") +
                        ", not a finite number: the computation overflowed single precision (targets, "
                        "scene units or estimator values too large or too small); nothing was written");
    } else if (j.is_array()) {
        for (size_t i = 0; i < j.size(); ++i) require_finite_numbers(j[i], what, path + "[" + std::to_string(i) + "]");
    } else if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it)
            require_finite_numbers(it.value(), what, path.empty() ? it.key() : path + "." + it.key());
    }
}

}  // namespace ilp::core
