// Balanced deep nesting against the JSON readers (goal files and designs). A balanced document
// of 200,000 levels crashed the goal reader (a recursive walk building a path string per level:
// quadratic memory, then a stack overflow). The input bytes choose the depth (up to 400,000),
// the bracket of each level ('[' or '{"k":'), whether the nest sits inside a goal's "regions"
// and whether the text is cut short or gets a duplicate key. Every outcome must be a goal,
// a design, or an ilp::Error; never a crash, and (libFuzzer's -timeout) never slow.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 4) return 0;
    const size_t depth = (size_t(data[0]) | size_t(data[1]) << 8 | size_t(data[2]) << 16) % 400000;
    const uint8_t flags = data[3];
    const uint8_t* kinds = data + 4;
    const size_t nkinds = size - 4;
    std::string open, close;
    open.reserve(depth * 6);
    close.reserve(depth * 2);
    for (size_t level = 0; level < depth; ++level) {
        const bool object = nkinds > 0 && (kinds[(level / 8) % nkinds] >> (level % 8)) & 1;
        if (object) {
            open += (flags & 4) && level == depth / 2 ? "{\"k\":0,\"k\":" : "{\"k\":";
            close += '}';
        } else {
            open += '[';
            close += ']';
        }
    }
    std::string text = open + std::string(close.rbegin(), close.rend());
    if (flags & 1) text = "{\"type\":\"regions\",\"regions\":" + text + "}";
    if (flags & 2) text.resize(text.size() / 2);  // cut short: malformed, still no crash
    try {
        (void)ilp::Goal::parse(text, "fuzz.json");
    } catch (const ilp::Error&) {
    }
    try {
        (void)ilp::design_from_json(text, "fuzz-design.json");
    } catch (const ilp::Error&) {
    }
    return 0;
}
