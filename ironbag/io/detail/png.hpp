#pragma once
// Writing PNG files with libpng (io/depth_png.cpp): shared by the depth images and the RGB
// pictures. Private to the library.
#include <string>
#include <vector>

namespace ironbag::io::detail {

/// Writes `samples` (row-major, big-endian samples of `bit_depth` bits, `channels` = 1 grey or
/// 3 RGB) as a PNG. Throws InputError for a size out of 1..16384 per side, IoError when the file
/// cannot be written (and leaves no partial file).
void write_png(const std::string& path, int width, int height, int bit_depth, int channels,
               std::vector<unsigned char>& samples);
/// The same PNG file's bytes, in memory.
std::string encode_png(int width, int height, int bit_depth, int channels, std::vector<unsigned char>& samples);

}  // namespace ironbag::io::detail
