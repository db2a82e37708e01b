#pragma once
// The model catalog: which model of which archive is which class, and its real size
// (../shared/data/sweethome3d-classes.{tsv,md}). Any file with the same columns works.
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ironbag::sim {

struct CatalogEntry {
  std::string archive;    ///< .sh3f file name, relative to the furniture folder
  std::string id, name;   ///< catalog id and display name (informative)
  std::string class_name; ///< class folder of the data set
  std::string instance;   ///< unique slug: the object folder of the data set
  std::string model;      ///< model path inside the archive
  Eigen::Vector3d size_cm = Eigen::Vector3d::Zero();  ///< width, depth, height [cm]
  std::optional<Eigen::Matrix3d> rotation;           ///< model_rotation (row-major in the file)
  std::string license;
  int line = 0;           ///< line of the file (1 = header)
};

/// Parses a tab-separated catalog with a header line naming the columns (any order; required:
/// archive class instance model width_cm depth_cm height_cm; optional: id name model_rotation
/// license_or_creator). Throws FormatError("<source>: line N: ...") for a bad line: a missing
/// column, a size that is not a positive number, a rotation that is not 9 numbers, an
/// instance or class unfit as a folder name, a duplicate instance.
std::vector<CatalogEntry> parse_catalog(std::istream& in, const std::string& source);
/// Reads the catalog file at `path` (IoError when it cannot be opened).
std::vector<CatalogEntry> read_catalog(const std::string& path);

}  // namespace ironbag::sim
