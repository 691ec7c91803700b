// The plugin SDK's one exception type: what a plugin (or the SDK on its behalf) throws to make
// the current call return a given ilp_status with a message (plugin_abi.h). Anything else that
// escapes a call becomes ILP_STATUS_INTERNAL (std::bad_alloc: ILP_STATUS_OUT_OF_MEMORY).
// Header-only, like the rest of the SDK.
#pragma once
#include <stdexcept>
#include <string>

#include "ilp/plugin_abi.h"

namespace ilp::plugin {

class Failure : public std::runtime_error {
public:
    Failure(ilp_status status, const std::string& message)
        : std::runtime_error(message), status_(status) {}
    ilp_status status() const noexcept { return status_; }

private:
    ilp_status status_;
};

}  // namespace ilp::plugin
