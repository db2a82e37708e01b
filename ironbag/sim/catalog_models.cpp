#include "ironbag/sim/catalog_models.hpp"

#include <filesystem>
#include <system_error>

#include "ironbag/core/error.hpp"
#include "ironbag/sim/sh3f.hpp"

namespace ironbag::sim {
namespace fs = std::filesystem;
namespace {
constexpr double kCmToM = 0.01;
}  // namespace

void require_furniture(const std::string& dir) {
  std::error_code ec;
  bool any = false;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec)) any = any || e.path().extension() == ".sh3f";
  if (!any) throw IoError(dir, std::string("no Sweet Home 3D furniture (.sh3f) found; ") + kFurnitureInstallHint);
}

Mesh load_catalog_model(const CatalogEntry& e, const std::string& furniture_dir) {
  Placement p;
  p.up = UpAxis::Y;
  if (e.rotation) p.rotation = *e.rotation;
  p.size_m = e.size_cm * kCmToM;
  return place(load_sh3f_model((fs::path(furniture_dir) / e.archive).string(), e.model), p);
}

std::uint64_t name_hash(const std::string& s) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001B3ULL;
  return h;
}

}  // namespace ironbag::sim
