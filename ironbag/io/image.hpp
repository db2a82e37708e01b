#pragma once
// RGB pictures for people to look at (a frame coloured by class, a report's figures): pixels,
// filled rectangles, text in a built-in 5 x 7 pixel font, and 8-bit RGB PNG files.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ironbag::io {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(Rgb, Rgb) = default;
};

class RgbImage {
 public:
  RgbImage() = default;
  /// Throws InputError for a negative size.
  RgbImage(int width, int height, Rgb fill = {});
  int width() const { return width_; }
  int height() const { return height_; }
  /// The pixel at (x, y); x right, y down. Precondition: inside the image.
  Rgb at(int x, int y) const;
  /// Sets the pixel at (x, y) when it is inside the image (drawing is clipped).
  void set(int x, int y, Rgb colour);
  /// Fills the rectangle [x, x + w) x [y, y + h), clipped to the image.
  void fill_rect(int x, int y, int w, int h, Rgb colour);
  /// Draws `text` with its top-left corner at (x, y), each font pixel a `scale` x `scale`
  /// square. Letters print as capitals; characters the font lacks print as '?'.
  void draw_text(int x, int y, std::string_view text, Rgb colour, int scale = 1);
  /// The width and height in pixels that draw_text covers.
  static int text_width(std::string_view text, int scale = 1);
  static int text_height(int scale = 1);
  /// Row-major r g b bytes.
  const std::vector<std::uint8_t>& bytes() const { return rgb_; }

 private:
  int width_ = 0, height_ = 0;
  std::vector<std::uint8_t> rgb_;
};

/// Writes `image` as an 8-bit RGB PNG. Throws InputError for an empty image or one over 16384
/// pixels a side, IoError when the file cannot be written.
void write_png(const std::string& path, const RgbImage& image);
/// The bytes of that PNG file (for a page that embeds the picture).
std::string encode_png(const RgbImage& image);

}  // namespace ironbag::io
