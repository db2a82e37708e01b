#pragma once
// The footprint of a placed object on the floor: its bounding box's base, turned by its yaw and
// moved to its position (an oriented rectangle), and the distances room layouts need: between two
// footprints (the gap; 0 when they overlap) and from a floor point (docs/sim.md "Scenes").
#include <array>

#include <Eigen/Core>

#include "ironbag/sim/mesh.hpp"

namespace ironbag::sim {

/// Corners of a footprint, counter-clockwise seen from above (z up), world x, y [m].
using Footprint = std::array<Eigen::Vector2d, 4>;

/// The base of `box` (in the object's frame) turned by `yaw_rad` about z and moved by `position`.
Footprint footprint(const Box& box, double yaw_rad, const Eigen::Vector2d& position);

/// True when the two footprints share interior points (touching edges do not overlap).
bool overlap(const Footprint& a, const Footprint& b);

/// The shortest distance between the two footprints [m]; 0 when they overlap.
double gap(const Footprint& a, const Footprint& b);

/// Nearest and farthest distance of the footprint's points from `p` [m] (nearest 0 when p is inside).
double nearest_distance(const Footprint& f, const Eigen::Vector2d& p);
double farthest_distance(const Footprint& f, const Eigen::Vector2d& p);

/// The footprint's extent along the unit direction `axis`: [min, max] of its corners' projections.
Eigen::Vector2d extent_along(const Footprint& f, const Eigen::Vector2d& axis);

}  // namespace ironbag::sim
