#include <string>
#include <utility>

#include "ilp/error.hpp"
#include "ilp/estimator.hpp"

namespace ilp {

std::pair<std::string, std::string> parse_estimator_option(const std::string& text) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos)
        throw Error("estimator option '" + text + "': expected key=value (e.g. threads=4)");
    std::string key = text.substr(0, eq);
    if (key.empty()) throw Error("estimator option '" + text + "': the key before '=' is empty");
    // The value may be empty or contain '=' (e.g. a device filter); only the first '=' splits.
    return {std::move(key), text.substr(eq + 1)};
}

}  // namespace ilp
