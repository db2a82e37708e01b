#pragma once
// Writing one rendered scene frame (docs/sim.md "Scenes"): the depth image as a 16-bit PNG in
// millimetres with its intrinsics sidecar (the keys io::read_frame accepts: fx fy cx cy
// depth_scale_m), and its ground truth (io/scene_truth.hpp) in the truth/ folder beside it.
#include <cstdint>
#include <string>
#include <vector>

#include "ironbag/io/scene_truth.hpp"
#include "ironbag/sim/multi_scene.hpp"
#include "ironbag/sim/scene_layout.hpp"

namespace ironbag::sim {

/// What an object of a scene is, for its truth (the renderer knows only its mesh).
struct SceneObjectInfo {
  std::string class_name;
  bool known = true;
  std::string instance, archive, model;
  PlacementKind placement = PlacementKind::Free;
  int relative_to = -1;
  double gap_m = 0.0;
};

/// Where a frame was taken, for its truth.
struct FrameInfo {
  std::string scene;     ///< the scene folder's name
  int index = 0;         ///< frame number within the scene
  std::uint64_t seed = 0;
  Pose pose = Pose::Identity();
  CameraIntrinsics intrinsics;  ///< of the render (width, height, focal lengths, centre, depth unit)
};

/// The truth of `frame`: `info[i]` describes scene.objects[i]. Throws InputError when the
/// counts disagree.
io::SceneTruth scene_truth(const SceneFrame& frame, const MultiScene& scene, const std::vector<SceneObjectInfo>& info,
                           const FrameInfo& where, const std::string& frame_file);

/// Writes `frame_png` (DIR/frame-KK.png), its sidecar DIR/frame-KK.json and its truth in
/// DIR/truth/; returns the bytes written. Throws IoError when a file cannot be written.
std::uintmax_t write_scene_frame(const std::string& frame_png, const SceneFrame& frame, const MultiScene& scene,
                                 const std::vector<SceneObjectInfo>& info, const FrameInfo& where);

}  // namespace ironbag::sim
