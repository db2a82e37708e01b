// Depth images as 16-bit greyscale PNG holding millimetres (../shared/docs/sensor.md, the
// TUM RGB-D convention) and their JSON intrinsics sidecar (back-projection: core/camera.hpp).
//
// libpng reports errors by longjmp. Every function that calls setjmp below keeps only trivial
// locals and is reached from C++ code that owns all buffers, so a jump skips no destructor.
#include <png.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "ironbag/core/error.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/detail/bytes.hpp"
#include "ironbag/io/detail/png.hpp"

namespace ironbag::io {

namespace {

constexpr int kDepthBitDepth = 16;
constexpr std::size_t kBytesPerSample = 2;  // PNG stores 16-bit samples big-endian
constexpr std::size_t kSignatureBytes = 8;
/// Largest accepted side and area: far beyond any depth camera (640 x 480), small enough that
/// a hostile header cannot make us allocate gigabytes.
constexpr png_uint_32 kMaxSide = 1u << 14;
constexpr std::uint64_t kMaxPixels = 1u << 24;
/// Deflate encodes at most 1032 decoded bytes per compressed byte (zlib's technical notes): an
/// image whose samples (2 bytes each) would need more than that many times the file's size
/// cannot be in the file, and is refused before its buffer is allocated.
constexpr std::uint64_t kMaxDeflateRatio = 1032;
/// Largest ancillary chunk (text, ICC profile, ...) libpng may allocate; none is used.
constexpr png_alloc_size_t kMaxChunkBytes = 1u << 20;
/// The IHDR chunk right after the signature: length (4), "IHDR" (4), width (4), height (4).
constexpr std::size_t kIhdrTypeOffset = kSignatureBytes + 4, kIhdrWidthOffset = kSignatureBytes + 8;
constexpr std::size_t kMessageBytes = 256;

/// State shared with the libpng callbacks (plain data only).
struct PngState {
  const unsigned char* data = nullptr;  ///< whole file (reading)
  std::size_t size = 0, pos = 0;
  std::string* out = nullptr;           ///< the file's bytes (writing to memory)
  char message[kMessageBytes] = "";
};

void on_error(png_structp png, png_const_charp message) {
  auto* state = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(state->message, sizeof state->message, "%s", message);
  png_longjmp(png, 1);
}

void on_warning(png_structp, png_const_charp) {}  // the library never prints

void on_read(png_structp png, png_bytep out, png_size_t length) {
  auto* state = static_cast<PngState*>(png_get_io_ptr(png));
  if (length > state->size - state->pos) png_error(png, "unexpected end of file (truncated PNG)");
  std::memcpy(out, state->data + state->pos, length);
  state->pos += length;
}

struct ReadStructs {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~ReadStructs() { png_destroy_read_struct(&png, info ? &info : nullptr, nullptr); }
};

struct WriteStructs {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~WriteStructs() { png_destroy_write_struct(&png, info ? &info : nullptr); }
};

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

bool read_info(png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_user_limits(png, kMaxSide, kMaxSide);
  png_set_chunk_malloc_max(png, kMaxChunkBytes);
  png_read_info(png, info);
  return true;
}

bool read_rows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != png_get_image_width(png, info) * kBytesPerSample)
    png_error(png, "unexpected row size");
  png_read_image(png, rows);
  png_read_end(png, nullptr);
  return true;
}

void on_write(png_structp png, png_bytep data, png_size_t length) {
  static_cast<PngState*>(png_get_io_ptr(png))->out->append(reinterpret_cast<const char*>(data), length);
}
void on_flush(png_structp) {}

// Writes to `file`, or to state.out when `file` is null.
bool write_rows(png_structp png, png_infop info, std::FILE* file, PngState& state, png_uint_32 width,
                png_uint_32 height, int bit_depth, int colour_type, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  if (file != nullptr) png_init_io(png, file);
  else png_set_write_fn(png, &state, on_write, on_flush);
  // Measured on 300 rendered VGA object scans: no row filter at zlib level 1 writes in 1.9 ms
  // and 27 KB what libpng's defaults (adaptive row filters, level 6) write in 9.2 ms and 28 KB.
  // Row filters pay off on smooth images; a scan is mostly zeros around the object, which
  // compress as well without them.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_set_compression_level(png, 1);
  png_set_IHDR(png, info, width, height, bit_depth, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, nullptr);
  return true;
}

std::string colour_name(int colour_type) {
  switch (colour_type) {
    case PNG_COLOR_TYPE_GRAY: return "grey";
    case PNG_COLOR_TYPE_GRAY_ALPHA: return "grey+alpha";
    case PNG_COLOR_TYPE_RGB: return "RGB";
    case PNG_COLOR_TYPE_RGB_ALPHA: return "RGBA";
    case PNG_COLOR_TYPE_PALETTE: return "palette";
    default: return "colour type " + std::to_string(colour_type);
  }
}

/// Pointers to each row of a row-major buffer.
std::vector<png_bytep> row_pointers(std::vector<unsigned char>& bytes, std::size_t height) {
  std::vector<png_bytep> rows(height);
  const std::size_t row_bytes = height == 0 ? 0 : bytes.size() / height;
  for (std::size_t v = 0; v < height; ++v) rows[v] = bytes.data() + v * row_bytes;
  return rows;
}

/// The image size the IHDR chunk declares, checked against the limits before libpng reads it (so
/// that the message names the field and the limit).
void check_declared_size(std::string_view file, const std::string& path) {
  if (file.size() < kIhdrWidthOffset + 8 || file.substr(kIhdrTypeOffset, 4) != "IHDR") return;  // libpng says why
  const auto width = detail::load<std::uint32_t>(file.data() + kIhdrWidthOffset, std::endian::big);
  const auto height = detail::load<std::uint32_t>(file.data() + kIhdrWidthOffset + 4, std::endian::big);
  const auto side = [&](const char* field, std::uint32_t value) {
    if (value > kMaxSide)
      throw FormatError(path, std::string("IHDR ") + field + " " + std::to_string(value) + " is larger than the limit of " +
                                  std::to_string(kMaxSide) + " pixels");
  };
  side("width", width);
  side("height", height);
  const std::uint64_t pixels = std::uint64_t{width} * height;
  if (pixels > kMaxPixels)
    throw FormatError(path, "IHDR size " + std::to_string(width) + " x " + std::to_string(height) +
                                " is larger than the limit of " + std::to_string(kMaxPixels) + " pixels");
  const std::uint64_t decoded = pixels * kBytesPerSample;
  if (decoded > kMaxDeflateRatio * file.size())
    throw FormatError(path, "IHDR size " + std::to_string(width) + " x " + std::to_string(height) + " needs " +
                                std::to_string(decoded) + " bytes of image data, more than a PNG of " +
                                std::to_string(file.size()) + " bytes holds (at most " +
                                std::to_string(kMaxDeflateRatio) + " per byte)");
}

void check_image(const DepthImage& image) {
  if (image.width < 0 || image.height < 0 ||
      image.depth.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    throw InputError("depth image of " + std::to_string(image.width) + " x " + std::to_string(image.height) +
                     " pixels holds " + std::to_string(image.depth.size()) + " values");
}

// ---- intrinsics sidecar --------------------------------------------------------------------------

struct IntrinsicsKey {
  const char* name;
  double CameraIntrinsics::*field;
  bool positive;  ///< must be > 0 (focal lengths, scale); centres may be anything finite
};
constexpr IntrinsicsKey kIntrinsicsKeys[] = {
    {"fx", &CameraIntrinsics::fx, true},
    {"fy", &CameraIntrinsics::fy, true},
    {"cx", &CameraIntrinsics::cx, false},
    {"cy", &CameraIntrinsics::cy, false},
    {"depth_scale_m", &CameraIntrinsics::depth_scale_m, true},
};

const IntrinsicsKey* find_key(const std::string& name) {
  for (const IntrinsicsKey& key : kIntrinsicsKeys)
    if (name == key.name) return &key;
  return nullptr;
}

}  // namespace

void read_depth_png(const std::string& path, DepthImage& image) {
  decode_depth_png(detail::read_whole_file(path), path, image);
}

void decode_depth_png(std::string_view file, const std::string& path, DepthImage& image) {
  if (file.empty()) throw FormatError(path, "empty file");
  const auto* bytes = reinterpret_cast<const unsigned char*>(file.data());
  if (file.size() < kSignatureBytes || png_sig_cmp(bytes, 0, kSignatureBytes) != 0)
    throw FormatError(path, "not a PNG file");
  check_declared_size(file, path);
  PngState state;
  state.data = bytes;
  state.size = file.size();
  ReadStructs structs;
  structs.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  if (structs.png) structs.info = png_create_info_struct(structs.png);
  if (!structs.info) throw IoError(path, "out of memory for the PNG decoder");
  png_set_read_fn(structs.png, &state, on_read);
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
  // Fuzzing builds only (cmake/ironbagSanitize.cmake): chunk CRCs are not checked, so that the
  // fuzzer's mutations of a chunk reach the decoder instead of stopping at its CRC.
  png_set_crc_action(structs.png, PNG_CRC_QUIET_USE, PNG_CRC_QUIET_USE);
#endif
#ifdef PNG_IGNORE_ADLER32
  // zlib's Adler-32 of the image data took a tenth of reading a VGA scan; the CRC-32 of every
  // chunk, which libpng checks anyway, already covers the same bytes.
  png_set_option(structs.png, PNG_IGNORE_ADLER32, PNG_OPTION_ON);
#endif
  if (!read_info(structs.png, structs.info)) throw FormatError(path, std::string("bad PNG: ") + state.message);

  const png_uint_32 width = png_get_image_width(structs.png, structs.info);
  const png_uint_32 height = png_get_image_height(structs.png, structs.info);
  const int bit_depth = png_get_bit_depth(structs.png, structs.info);
  const int colour = png_get_color_type(structs.png, structs.info);
  if (bit_depth != kDepthBitDepth || colour != PNG_COLOR_TYPE_GRAY)
    throw FormatError(path, "expected 16-bit single-channel depth, found " + std::to_string(bit_depth) + "-bit " +
                                colour_name(colour));
  if (static_cast<std::uint64_t>(width) * height > kMaxPixels)
    throw FormatError(path, "depth image of " + std::to_string(width) + " x " + std::to_string(height) +
                                " pixels is larger than " + std::to_string(kMaxPixels) + " pixels");
  // libpng decodes straight into the image: PNG samples are big-endian, so it swaps them on a
  // little-endian machine. The image keeps its storage, so a caller reading frames of one size
  // into one image allocates nothing after the first.
  if constexpr (std::endian::native == std::endian::little) png_set_swap(structs.png);
  image.width = static_cast<int>(width);
  image.height = static_cast<int>(height);
  image.depth.resize(static_cast<std::size_t>(width) * height);
  std::vector<png_bytep> rows(height);
  for (png_uint_32 v = 0; v < height; ++v)
    rows[v] = reinterpret_cast<png_bytep>(image.depth.data() + static_cast<std::size_t>(v) * width);
  if (!read_rows(structs.png, structs.info, rows.data()))
    throw FormatError(path, std::string("bad PNG: ") + state.message);
}

DepthImage read_depth_png(const std::string& path) {
  DepthImage image;
  read_depth_png(path, image);
  return image;
}

namespace {

// Encodes `samples` to `file`, or into `out` when `file` is null; `name` stands for the file in
// messages.
void encode(std::FILE* file, std::string* out, const std::string& name, int width, int height, int bit_depth,
            int channels, std::vector<unsigned char>& samples) {
  if (width <= 0 || height <= 0 || static_cast<png_uint_32>(width) > kMaxSide ||
      static_cast<png_uint_32>(height) > kMaxSide)
    throw InputError("cannot write a PNG of " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels (1.." + std::to_string(kMaxSide) + " per side)");
  const int colour = channels == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY;
  std::vector<png_bytep> rows = row_pointers(samples, static_cast<std::size_t>(height));
  PngState state;
  state.out = out;
  WriteStructs structs;
  structs.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &state, on_error, on_warning);
  if (structs.png) structs.info = png_create_info_struct(structs.png);
  if (!structs.info) throw IoError(name, "out of memory for the PNG encoder");
  if (!write_rows(structs.png, structs.info, file, state, static_cast<png_uint_32>(width),
                  static_cast<png_uint_32>(height), bit_depth, colour, rows.data()))
    throw IoError(name, std::string("cannot write PNG: ") + state.message);
}

}  // namespace

void detail::write_png(const std::string& path, int width, int height, int bit_depth, int channels,
                       std::vector<unsigned char>& samples) {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw IoError(path, "cannot open for writing: " + std::string(std::strerror(errno)));
  try {
    encode(file.get(), nullptr, path, width, height, bit_depth, channels, samples);
  } catch (const Error&) {
    file.reset();
    std::remove(path.c_str());  // leave no half-written image behind
    throw;
  }
  if (std::fclose(file.release()) != 0) throw IoError(path, "write error: " + std::string(std::strerror(errno)));
}

std::string detail::encode_png(int width, int height, int bit_depth, int channels, std::vector<unsigned char>& samples) {
  std::string bytes;
  encode(nullptr, &bytes, "<memory>", width, height, bit_depth, channels, samples);
  return bytes;
}

void write_depth_png(const std::string& path, const DepthImage& image) {
  check_image(image);
  if (image.width == 0 || image.height == 0 || static_cast<png_uint_32>(image.width) > kMaxSide ||
      static_cast<png_uint_32>(image.height) > kMaxSide)
    throw InputError("cannot write a depth PNG of " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " pixels (1.." + std::to_string(kMaxSide) + " per side)");
  std::vector<unsigned char> samples(image.depth.size() * kBytesPerSample);
  for (std::size_t i = 0; i < image.depth.size(); ++i) {
    samples[2 * i] = static_cast<unsigned char>(image.depth[i] >> 8);
    samples[2 * i + 1] = static_cast<unsigned char>(image.depth[i] & 0xff);
  }
  detail::write_png(path, image.width, image.height, kDepthBitDepth, 1, samples);
}

CameraIntrinsics intrinsics_for(const std::string& png_path, const CameraIntrinsics& defaults) {
  const std::string sidecar = std::filesystem::path(png_path).replace_extension(".json").string();
  std::error_code ec;
  const bool found = std::filesystem::exists(sidecar, ec);
  if (ec) throw IoError(sidecar, "cannot check for the intrinsics sidecar: " + ec.message());
  if (!found) return defaults;
  return parse_intrinsics(detail::read_whole_file(sidecar), defaults, sidecar);
}

CameraIntrinsics parse_intrinsics(std::string_view text, const CameraIntrinsics& defaults, const std::string& sidecar) {
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(sidecar, std::string("invalid JSON: ") + e.what());
  }
  if (!json.is_object()) throw FormatError(sidecar, "intrinsics sidecar must be a JSON object");
  CameraIntrinsics intrinsics = defaults;
  for (const auto& [name, value] : json.items()) {
    const IntrinsicsKey* key = find_key(name);
    if (!key) throw FormatError(sidecar, "unknown key '" + name + "' (expected fx fy cx cy depth_scale_m)");
    if (!value.is_number()) throw FormatError(sidecar, "key '" + name + "' must be a number");
    const double number = value.get<double>();
    if (!std::isfinite(number)) throw FormatError(sidecar, "key '" + name + "' must be finite");
    if (key->positive && !(number > 0.0)) throw FormatError(sidecar, "key '" + name + "' must be > 0");
    intrinsics.*key->field = number;
  }
  return intrinsics;
}

}  // namespace ironbag::io
