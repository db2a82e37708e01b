#pragma once
// The readers' decoders, from a file's whole content held in memory: `name` stands for the file
// in messages; `all` keeps every point in the file's order (non-finite ones too) instead of the
// finite ones only.
#include <string>
#include <string_view>

#include "ironbag/io/cloud_io.hpp"

namespace ironbag::io::detail {

Frame decode_pcd(std::string_view file, const std::string& name, bool all);
Frame decode_ply(std::string_view file, const std::string& name, bool all);
Frame decode_xyz(std::string_view file, const std::string& name, bool all);

}  // namespace ironbag::io::detail
