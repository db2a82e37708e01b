#include "ironbag/eval/scene_picture.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ironbag/core/error.hpp"

namespace ironbag::eval {
namespace {

constexpr io::Rgb kPalette[] = {{66, 146, 230}, {240, 176, 36}, {170, 90, 220}, {232, 64, 56}, {62, 190, 96},
                                {40, 200, 200}, {230, 120, 180}, {150, 110, 60}, {120, 160, 40}, {90, 90, 230}};
constexpr io::Rgb kUnknown{255, 255, 255};
constexpr io::Rgb kNoDepth{0, 0, 0};
constexpr double kNear = 0.5, kFar = 5.0;  // depths shaded from light to dark [m]
constexpr int kTextScale = 2;

// 1 near, 0.35 far: nearer surfaces are lighter.
double shade(float z) {
  const double t = std::clamp((static_cast<double>(z) - kNear) / (kFar - kNear), 0.0, 1.0);
  return 1.0 - 0.65 * t;
}

io::Rgb scaled(io::Rgb c, double f) {
  auto s = [f](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v * f, 0.0, 255.0))); };
  return {s(c.r), s(c.g), s(c.b)};
}

// Where each point lands: its index in an organized frame, else its projection (-1: outside).
int pixel_of(const Point& p, std::size_t index, int width, int height, bool organized, const CameraIntrinsics& k) {
  if (organized) return static_cast<int>(index);
  if (!p.allFinite() || p.z() <= 0.0f) return -1;
  const double u = std::round(k.fx * p.x() / p.z() + k.cx), v = std::round(k.fy * p.y() / p.z() + k.cy);
  if (u < 0 || v < 0 || u >= width || v >= height) return -1;
  return static_cast<int>(v) * width + static_cast<int>(u);
}

}  // namespace

io::Rgb class_colour(int label) {
  if (label < 0) return kUnknown;
  return kPalette[static_cast<std::size_t>(label) % std::size(kPalette)];
}

io::RgbImage label_picture(const Cloud& points, int width, int height, std::span<const int> point_label,
                           std::span<const int> point_object, std::span<const PictureObject> objects,
                           const CameraIntrinsics& projection) {
  if (point_label.size() != points.size() || point_object.size() != points.size())
    throw InputError("a picture of " + std::to_string(points.size()) + " points needs a label and an object each");
  const bool organized = height > 1 && static_cast<std::size_t>(width) * static_cast<std::size_t>(height) == points.size();
  if (!organized) width = projection.width, height = projection.height;
  io::RgbImage image(width, height, kNoDepth);
  std::vector<float> depth(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                           std::numeric_limits<float>::infinity());
  // Each object's topmost pixel row and the mean column of its pixels there, for its text.
  struct Anchor {
    int top = std::numeric_limits<int>::max();
    double column_sum = 0;
    int columns = 0;
  };
  std::vector<Anchor> anchor(objects.size());
  auto slot_of = [&](int id) -> int {
    for (std::size_t k = 0; k < objects.size(); ++k)
      if (objects[k].id == id) return static_cast<int>(k);
    return -1;
  };
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point& p = points[i];
    if (!p.allFinite()) continue;
    const int pixel = pixel_of(p, i, width, height, organized, projection);
    if (pixel < 0 || p.z() >= depth[static_cast<std::size_t>(pixel)]) continue;
    depth[static_cast<std::size_t>(pixel)] = p.z();
    const int u = pixel % width, v = pixel / width;
    const int label = point_label[i];
    const io::Rgb base = label == SceneResult::kBackground ? io::Rgb{200, 200, 200} : class_colour(label);
    image.set(u, v, scaled(base, label == SceneResult::kBackground ? 0.55 * shade(p.z()) : 0.5 + 0.5 * shade(p.z())));
    const int slot = point_object[i] >= 0 ? slot_of(point_object[i]) : -1;
    if (slot < 0) continue;
    Anchor& a = anchor[static_cast<std::size_t>(slot)];
    if (v < a.top) a = Anchor{v, 0.0, 0};
    if (v == a.top) a.column_sum += u, ++a.columns;
  }
  // Each text above its object's top, centred on it; where it would cover a text already placed,
  // the nearest free row above or below (then the nominal place, if none is free).
  struct Rect {
    int x, y, w, h;
    bool overlaps(const Rect& o) const { return x < o.x + o.w && o.x < x + w && y < o.y + o.h && o.y < y + h; }
  };
  std::vector<Rect> placed;
  const int h = io::RgbImage::text_height(kTextScale);
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const Anchor& a = anchor[k];
    if (a.columns == 0) continue;
    const std::string& text = objects[k].text;
    const int w = io::RgbImage::text_width(text, kTextScale);
    const int x = std::clamp(static_cast<int>(a.column_sum / a.columns) - w / 2, 0, std::max(0, width - w - 2));
    const int nominal = a.top - h - 6;
    const auto at = [&](int y) { return Rect{x - 2, std::clamp(y, 0, std::max(0, height - h - 2)) - 2, w + 4, h + 4}; };
    Rect chosen = at(nominal);
    for (int step = 0; step <= 16; ++step) {
      const Rect r = at(nominal + (step % 2 == 0 ? -1 : 1) * ((step + 1) / 2) * (h + 4));
      if (std::none_of(placed.begin(), placed.end(), [&](const Rect& o) { return r.overlaps(o); })) {
        chosen = r;
        break;
      }
    }
    placed.push_back(chosen);
    image.fill_rect(chosen.x, chosen.y, chosen.w, chosen.h, {0, 0, 0});
    image.draw_text(chosen.x + 2, chosen.y + 2, text, class_colour(objects[k].label), kTextScale);
  }
  return image;
}

io::RgbImage scene_picture(const Cloud& points, int width, int height, const SceneResult& result,
                           const std::vector<std::string>& class_names, const CameraIntrinsics& projection) {
  std::vector<PictureObject> objects;
  for (const SceneObject& o : result.objects) {
    const int label = o.classification.label;
    const std::string name = label >= 0 && static_cast<std::size_t>(label) < class_names.size()
                                 ? class_names[static_cast<std::size_t>(label)]
                                 : std::string("unknown");
    objects.push_back({o.id, label, name + " " + std::to_string(o.id)});
  }
  return label_picture(points, width, height, result.point_label, result.point_cluster, objects, projection);
}

}  // namespace ironbag::eval
