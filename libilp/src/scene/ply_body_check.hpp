// A walk over a PLY file's body against its header, before OpenMesh reads it. OpenMesh trusts
// every list count: a negative or oversized one ("3-3" in an ASCII face, 0xFFFFFFFF in a binary
// int count) makes it push vertex handles until memory runs out (found by fuzz/fuzz_ply). The
// walk checks that each element instance is there in full, that list counts are non-negative and
// fit in what is left of the file, and that ASCII values are numbers; it allocates nothing.
#pragma once
#include <string>
#include <string_view>

namespace ilp::scene {

// `header` is the text up to end_header, `body` what follows its line. Throws ilp::Error naming
// `path` (and the line, for ASCII) on the first problem.
void check_ply_body(const std::string& path, std::string_view header, std::string_view body);

}  // namespace ilp::scene
