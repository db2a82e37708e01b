#pragma once
// LZF (de)compression of PCD's DATA binary_compressed (the format PCL writes with liblzf).
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace ironbag::io::detail {

/// Upper bound of LZF's expansion: the longest back reference (3 bytes) yields 264 bytes, so
/// no valid stream decodes to more than this many bytes per input byte. Used to refuse a
/// header that announces an absurd uncompressed size before allocating it.
inline constexpr std::size_t kLzfMaxExpansion = 88;

/// Decodes `compressed` into exactly `uncompressed_size` bytes; nullopt when the stream is
/// corrupt or does not decode to that size. Never reads or writes out of bounds.
std::optional<std::string> lzf_decode(std::string_view compressed, std::size_t uncompressed_size);

/// Encodes `data` as an LZF stream.
std::string lzf_encode(std::string_view data);

}  // namespace ironbag::io::detail
