#include "ironbag/io/detail/lzf.hpp"

// LZF through Debian's liblzf (liblzf-dev, installed by scripts/setup.sh; CMake target
// liblzf::liblzf).
#include <lzf.h>

#include <algorithm>
#include <cstdint>
#include <limits>

namespace ironbag::io::detail {

namespace {

// LZF stream format (liblzf lzf_d.c): a control byte c; c < 32 starts a literal run of c+1
// bytes; otherwise the top 3 bits are a length (7 = one more length byte follows) and the low
// 5 bits plus the next byte are the back-reference distance minus one.
constexpr unsigned kMaxLiteralRun = 32;

/// Literal runs only: valid LZF that any decoder reads, 1/32 larger than the input.
std::string encode_literal_runs(std::string_view data) {
  std::string out;
  out.reserve(data.size() + data.size() / kMaxLiteralRun + 1);
  for (std::size_t pos = 0; pos < data.size(); pos += kMaxLiteralRun) {
    const std::size_t run = std::min<std::size_t>(kMaxLiteralRun, data.size() - pos);
    out.push_back(static_cast<char>(run - 1));
    out.append(data.substr(pos, run));
  }
  return out;
}

constexpr std::size_t kLzfSizeLimit = std::numeric_limits<unsigned int>::max();

bool decode_into(std::string_view in, std::string& out) {
  if (in.size() > kLzfSizeLimit || out.size() > kLzfSizeLimit) return false;
  const unsigned got = lzf_decompress(in.data(), static_cast<unsigned>(in.size()), out.data(),
                                      static_cast<unsigned>(out.size()));
  return got == out.size();
}

std::string encode(std::string_view data) {
  // lzf.h: the output never exceeds 104% of the input; 1/16 more leaves room to spare.
  constexpr std::size_t kSlackDivisor = 16, kSlackBytes = 64;
  if (data.empty() || data.size() > kLzfSizeLimit / 2) return encode_literal_runs(data);
  std::string out(data.size() + data.size() / kSlackDivisor + kSlackBytes, '\0');
  const unsigned got = lzf_compress(data.data(), static_cast<unsigned>(data.size()), out.data(),
                                    static_cast<unsigned>(out.size()));
  if (got == 0) return encode_literal_runs(data);
  out.resize(got);
  return out;
}

}  // namespace

std::optional<std::string> lzf_decode(std::string_view compressed, std::size_t uncompressed_size) {
  if (uncompressed_size == 0) {
    if (!compressed.empty()) return std::nullopt;
    return std::string();
  }
  if (uncompressed_size / kLzfMaxExpansion > compressed.size()) return std::nullopt;
  std::string out(uncompressed_size, '\0');
  if (!decode_into(compressed, out)) return std::nullopt;
  return out;
}

std::string lzf_encode(std::string_view data) { return encode(data); }

}  // namespace ironbag::io::detail
