// The OFF counterpart of ply_body_check: OpenMesh's OFF reader trusts each face's vertex count,
// and a negative one ("-3 0 2 3") makes it allocate until memory runs out. The ASCII body is
// walked line by line (comments stripped) before OpenMesh reads it: V vertex lines of numbers,
// then F face lines whose count is a non-negative integer followed by that many indices.
// Binary OFF is left to OpenMesh (not walked).
#pragma once
#include <string>
#include <string_view>

namespace ilp::scene {

void check_off_body(const std::string& path, std::string_view data);

}  // namespace ilp::scene
