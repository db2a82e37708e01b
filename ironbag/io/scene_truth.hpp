#pragma once
// Ground truth of a rendered scene frame (docs/sim.md "Scenes"): which object, floor or wall every
// pixel shows, and what the objects are. A frame DIR/scene-NNNN/frame-KK.png has its truth in
// DIR/scene-NNNN/truth/frame-KK.json (objects, camera pose, floor and wall planes, pixel counts)
// and truth/frame-KK.ids.png (16-bit labels, one a pixel). Writer and reader live here, beside
// the depth PNG, so that an evaluation reads them with the core and io alone (no renderer).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ironbag/core/camera.hpp"
#include "ironbag/segment/floor.hpp"

namespace ironbag::io {

/// Values of the label image: no depth, floor, wall, or object i as kLabelFirstObject + i.
inline constexpr std::uint16_t kLabelNone = 0;
inline constexpr std::uint16_t kLabelFloor = 1;
inline constexpr std::uint16_t kLabelWall = 2;
inline constexpr std::uint16_t kLabelFirstObject = 100;
/// The largest object count a label image can hold.
inline constexpr std::size_t kMaxLabelledObjects = 65535 - kLabelFirstObject;
/// The "format" and "version" of truth/frame-KK.json.
inline constexpr const char* kSceneTruthFormat = "ironbag-scene-truth";
inline constexpr int kSceneTruthVersion = 1;

/// One object of a scene. World frame: z up, floor z = 0 [m].
struct TruthObject {
  int index = 0;                   ///< its label is kLabelFirstObject + index
  std::string class_name;
  bool known = true;               ///< a class the classifier is trained on (false: an outlier class)
  std::string instance;            ///< catalog instance (e.g. chair-07)
  std::string archive, model;      ///< where the model came from (.sh3f archive, path inside)
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();      ///< placed bounding box: width, depth, height
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< centre of its footprint on the floor
  double yaw_rad = 0.0;            ///< rotation about z of its width axis from the world x axis
  std::string placement;           ///< how it was placed: "free", "beside" or "behind" another
  int placed_relative_to = -1;     ///< the object it was placed beside or behind; -1: none
  double gap_m = 0.0;              ///< the footprint gap asked for (beside, behind) [m]
  std::size_t visible_pixels = 0;  ///< pixels of the frame with depth labelled with it
  /// Pixels it has with depth with no other object in the scene (same pose, same noise draws,
  /// floor and walls kept), counting also the few pixels of its silhouette that only the scene
  /// frame keeps (a neighbour at a similar depth hides a depth jump): never below visible_pixels.
  std::size_t unoccluded_pixels = 0;
  std::uint16_t label() const { return static_cast<std::uint16_t>(kLabelFirstObject + index); }
  /// visible / unoccluded pixels (0 for an object out of view): "at least half visible" is >= 0.5.
  double visible_fraction() const;
};

/// A wall: a vertical rectangle standing on the floor from start to end (world x, y), height_m high.
struct TruthWall {
  int index = 0;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero(), end_m = Eigen::Vector2d::Zero();
  double height_m = 0.0;
  Plane plane_camera;              ///< its plane in the camera frame, normal towards the camera
  std::size_t pixels = 0;          ///< pixels of the frame with depth labelled wall on it
};

struct SceneTruth {
  std::string scene;               ///< the scene folder's name (scene-NNNN)
  std::string frame;               ///< the frame's file name (frame-KK.png)
  int frame_index = 0;
  std::uint64_t seed = 0;          ///< the frame's render seed
  CameraIntrinsics intrinsics;     ///< of the frame, with its width and height
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  ///< camera: x right, y down, z forward
  Plane floor_camera;              ///< the floor in the camera frame, normal up (towards the camera)
  std::size_t floor_pixels = 0, wall_pixels = 0;
  std::vector<TruthWall> walls;
  std::vector<TruthObject> objects;  ///< every object of the scene, in view or not, by index
  std::vector<std::uint16_t> labels;  ///< width x height, row-major (kLabel*)
  /// The object a label stands for; nullptr for none, floor, wall or a label of no object.
  const TruthObject* object_of(std::uint16_t label) const;
};

/// Where the truth of `frame_png` (DIR/frame-KK.png) lives: DIR/truth/frame-KK.json and
/// DIR/truth/frame-KK.ids.png.
std::string scene_truth_json_path(const std::string& frame_png);
std::string scene_truth_labels_path(const std::string& frame_png);

/// Reads the truth of the frame `frame_png` (the frame itself is not read: io::read_frame does).
/// Throws IoError when a file cannot be read, FormatError naming the file for a wrong format or
/// version, a missing or mistyped field, a label image whose size differs from the camera's, a
/// label of no object, or pixel counts that disagree with the label image.
SceneTruth read_scene_truth(const std::string& frame_png);

/// Writes both truth files of `frame_png`, creating DIR/truth. `truth.labels` must hold width x
/// height labels of listed objects (InputError otherwise). Throws IoError when a file cannot be
/// written.
void write_scene_truth(const std::string& frame_png, const SceneTruth& truth);

}  // namespace ironbag::io
