#pragma once
namespace ironbag {
/// The library version, "major.minor.patch".
const char* version();
}  // namespace ironbag
