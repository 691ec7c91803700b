// Reading a small input file (goal, design) whole, refusing what is not a plain file: a FIFO
// would block forever, /dev/zero would never end, a folder reads as nothing. The file is opened
// without blocking, then checked with fstat on that descriptor (no race with a rename), and
// never read past `max_bytes`.
#pragma once
#include <cstddef>
#include <string>

#include <sys/types.h>

namespace ilp::core {

// `what` names the file in messages ("goal file"). Throws ilp::Error naming `path`.
std::string read_input_file(const std::string& path, const std::string& what, size_t max_bytes);

// The same refusals without reading: a plain file that exists (folders, FIFOs, devices and
// sockets are refused).
void check_plain_input_file(const std::string& path, const std::string& what);

// What a file that is no plain file is, for messages: "a folder", "a FIFO (named pipe)", ...
std::string file_kind(mode_t mode);

}  // namespace ilp::core
