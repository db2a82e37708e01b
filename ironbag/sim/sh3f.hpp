#pragma once
// Sweet Home 3D furniture libraries (.sh3f): zip archives holding one folder per model with
// its OBJ, MTL and textures (sweethome3d-classes.md "The .sh3f format"). Models are read
// straight out of the archive, without unpacking it.
#include <string>
#include <vector>

#include "ironbag/sim/mesh.hpp"

namespace ironbag::sim {

/// Reads the model at `model_path` (e.g. "scopia/chair/chair.obj") from the archive; assimp
/// finds the MTL and other companions inside the archive too. Throws IoError when the archive
/// cannot be opened or lacks the entry, FormatError when the model cannot be read.
Mesh load_sh3f_model(const std::string& archive_path, const std::string& model_path);

/// Names of all entries of the archive (throws IoError when it cannot be opened).
std::vector<std::string> list_sh3f_entries(const std::string& archive_path);

}  // namespace ironbag::sim
