#pragma once
// Pictures of whole frames for people (`ironbag scene --out`, the eval-scenes report): every
// object's points in its class's colour with its class and id written above it, floor, walls and
// noise in grey shaded by depth, pixels without depth black.
#include <span>
#include <string>
#include <vector>

#include "ironbag/core/camera.hpp"
#include "ironbag/core/types.hpp"
#include "ironbag/io/image.hpp"
#include "ironbag/segment/scene.hpp"

namespace ironbag::eval {

/// The colour of class `label` (an index into the model's classes; a fixed palette, so a class
/// keeps its colour in every picture of one model), white for an object of no known class
/// (SceneResult::kUnknown).
io::Rgb class_colour(int label);

/// One object of a picture: its id in `point_object` and the text written above it.
struct PictureObject {
  int id = 0;
  int label = SceneResult::kUnknown;
  std::string text;
};

/// A picture of a frame: `point_label` (class index, SceneResult::kUnknown or kBackground) and
/// `point_object` (an object's id, or -1) per point. An organized frame (height > 1) is drawn
/// pixel by pixel; another is projected with `projection` (nearest point per pixel). Throws
/// InputError when the per-point arrays do not match the points.
io::RgbImage label_picture(const Cloud& points, int width, int height, std::span<const int> point_label,
                           std::span<const int> point_object, std::span<const PictureObject> objects,
                           const CameraIntrinsics& projection = {});

/// The picture of a frame pipeline's result: each object written as "<class> <id>".
io::RgbImage scene_picture(const Cloud& points, int width, int height, const SceneResult& result,
                           const std::vector<std::string>& class_names, const CameraIntrinsics& projection = {});

}  // namespace ironbag::eval
