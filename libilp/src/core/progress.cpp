#include "ilp/progress.hpp"

#include "ilp/error.hpp"

namespace ilp {

void Progress::check() const {
    if (cancel && cancel->cancelled()) throw Cancelled();
}

void Progress::report(const std::string& stage, double fraction) const {
    check();
    if (callback && !callback(stage, fraction)) throw Cancelled();
}

}  // namespace ilp
