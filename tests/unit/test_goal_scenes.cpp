// Small in-memory scenes for the goal, sensor and candidate tests (the builder is in
// test_goal_builder.inc, included by each test file that makes its own scenes).
#include "unit/test_goal_builder.inc"

namespace ilp_test_goal {

// A 4 x 3 x 2.5 room (x 0..4, y 0..2.5, z 0..3), optionally with a solid 1 m cube at (1..2, 0..1, 1..2).
ilp::Scene box_room(bool flip_floor, bool with_cube) {
    Builder b;
    b.box({0, 0, 0}, {4, 2.5f, 3}, true, "room", flip_floor);
    if (with_cube) b.box({1, 0, 1}, {2, 1, 2}, false, "cube", false, "furniture", "furniture", "furniture");
    return b.scene();
}

}  // namespace ilp_test_goal
