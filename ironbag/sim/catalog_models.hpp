#pragma once
// The catalog's models on disk: where Debian's sweethome3d-furniture puts its archives, how a
// catalog entry's model is read from its archive and placed as Sweet Home 3D places it
// (sweethome3d-classes.md "Geometry"), and the per-instance hash data sets derive seeds from.
#include <cstdint>
#include <string>

#include "ironbag/sim/catalog.hpp"
#include "ironbag/sim/mesh.hpp"

namespace ironbag::sim {

/// Where Debian's sweethome3d-furniture installs its archives.
inline constexpr const char* kDefaultFurnitureDir = "/usr/share/sweethome3d/furniture";
/// What to tell a user whose furniture folder is missing.
inline constexpr const char* kFurnitureInstallHint =
    "install it with: apt-get install sweethome3d-furniture (or run scripts/setup.sh)";

/// Throws IoError naming `dir` and kFurnitureInstallHint unless it holds a .sh3f archive.
void require_furniture(const std::string& dir);

/// The entry's model read from `furniture_dir`/archive and placed: model_rotation, then each
/// axis fitted to the catalog size (Sweet Home 3D's own per-axis fit; proportions are not kept),
/// bounding box centred on the z axis, bottom on z = 0. Throws what load_sh3f_model throws.
Mesh load_catalog_model(const CatalogEntry& entry, const std::string& furniture_dir);

/// FNV-1a of a name: a seed per object that does not depend on the standard library's std::hash.
std::uint64_t name_hash(const std::string& name);

}  // namespace ironbag::sim
