// A loaded estimator plugin module: the dlopen handle and the entry table it returned. Shared
// between the registry and every estimator created from it, so that the code stays mapped while
// any instance lives, whichever is destroyed first.
#pragma once
#include <memory>
#include <string>

#include "ilp/estimator.hpp"
#include "ilp/plugin_abi.h"

namespace ilp::estimator {

struct PluginModule {
    void* handle = nullptr;
    const ilp_plugin_table* table = nullptr;
    EstimatorInfo info;

    PluginModule() = default;
    PluginModule(const PluginModule&) = delete;
    PluginModule& operator=(const PluginModule&) = delete;
    ~PluginModule();
};

// The C-table adapter: turns a module's table plus options into a RadianceEstimator.
// Throws ilp::Error with the plugin's message when create() fails.
std::unique_ptr<RadianceEstimator> make_plugin_estimator(std::shared_ptr<const PluginModule> module,
                                                         const EstimatorOptions& options);

}  // namespace ilp::estimator
