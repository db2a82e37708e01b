#include "ironbag/sim/scene.hpp"

#include <span>
#include <utility>

#include "ironbag/sim/detail/render_core.hpp"

namespace ironbag::sim {

DepthFrame render(const Scene& scene, const Pose& pose, const SensorConfig& s, std::uint64_t seed) {
  // The object's mesh is in the world frame already: its rays are cast untransformed.
  const detail::RenderObject object{scene.object, scene.object_box, Pose::Identity(), true};
  detail::RenderInput input;
  if (scene.object != nullptr) input.objects = std::span<const detail::RenderObject>(&object, 1);
  input.floor = scene.floor;
  input.floor_z_m = scene.floor_z_m;
  detail::RenderedFrame frame = detail::render_frame(input, pose, s, seed);
  return {frame.width, frame.height, std::move(frame.depth), std::move(frame.source)};
}

}  // namespace ironbag::sim
