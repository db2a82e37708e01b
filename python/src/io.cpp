// ironbag.read_cloud, ironbag.list_dataset (ironbag/io).
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "arrays.hpp"
#include "bindings.hpp"
#include "ironbag/io/cloud_io.hpp"
#include "ironbag/io/dataset.hpp"

namespace ironbag::python {

namespace {

// The PNG intrinsics: the library's defaults, with the fields of `given` (a dict, the keys of
// a sidecar) overridden; checked as the reader checks a sidecar.
CameraIntrinsics intrinsics_from(const std::optional<py::dict>& given) {
  if (!given) return {};
  const std::string text = py::module_::import("json").attr("dumps")(*given).cast<std::string>();
  return io::parse_intrinsics(text, {}, "intrinsics");
}

}  // namespace

void define_io(py::module_& m) {
  m.def(
      "read_cloud",
      [](const std::filesystem::path& path, const std::optional<py::dict>& intrinsics) {
        const CameraIntrinsics k = intrinsics_from(intrinsics);
        Cloud cloud;
        {
          py::gil_scoped_release release;
          cloud = io::read_cloud(path.string(), k);
        }
        return cloud_array(std::move(cloud));
      },
      py::arg("path"), py::arg("intrinsics") = py::none(),
      R"doc(Reads a point cloud file, as the ``ironbag`` command does.

The format follows the extension: ``.pcd`` (ascii, binary, binary_compressed; x y z among any
fields, float or double, organized or not), ``.ply`` (ascii, binary little and big endian),
``.xyz``/``.txt`` (one "x y z" a line) and ``.png`` (16-bit depth in millimetres, back-projected
with the intrinsics of the JSON sidecar ``<image>.json`` when there is one). Points with a NaN
or infinite coordinate are skipped.

Parameters
----------
path : str or os.PathLike
    The file.
intrinsics : dict, optional
    Depth PNG only: the intrinsics to use when the image has no sidecar, any of ``fx``, ``fy``,
    ``cx``, ``cy`` (pixels) and ``depth_scale_m`` (metres per depth unit). Default: the
    PrimeSense values fx = fy = 525, cx = 319.5, cy = 239.5, depth_scale_m = 0.001.

Returns
-------
numpy.ndarray
    (N, 3) float32, metres. The array owns the reader's buffer (no copy).

Raises
------
IoError
    The file cannot be opened or read (an ``OSError``).
FormatError
    The content breaks its format, or the extension is unknown (a ``ValueError``).
)doc");

  py::class_<io::Dataset> dataset_class(m, "Dataset", R"doc(A data set on disk: ``DIR/<class>/<object>/<scan>.<ext>``
(or ``DIR/<class>/<scan>.<ext>``). Made by :func:`list_dataset`.)doc");
  in_package(dataset_class)
      .def_property_readonly(
          "root", [](const io::Dataset& d) { return d.root; }, "str: the folder.")
      .def_property_readonly(
          "classes", [](const io::Dataset& d) { return d.classes; }, "list of str: the class names, sorted.")
      .def_property_readonly(
          "scans",
          [](const io::Dataset& d) {
            py::list out;
            for (const io::ScanEntry& s : d.scans)
              out.append(py::make_tuple(s.path, d.classes[static_cast<std::size_t>(s.class_index)], s.object));
            return out;
          },
          R"doc(list of (str, str, str): every scan as (path, class name, object), sorted by path;
the object is ``"<class>/<object>"``.)doc")
      .def_property_readonly(
          "ups",
          [](const io::Dataset& d) {
            py::list out;
            for (const io::ScanEntry& s : d.scans) {
              if (s.up)
                out.append(py::make_tuple(s.up->x(), s.up->y(), s.up->z()));
              else
                out.append(py::none());
            }
            return out;
          },
          R"doc(list of (float, float, float) or None: each scan's up (unit length, in its camera's
frame) from its folder's ``manifest.json``, in the order of ``scans``; None where the manifest
gives none. ``train(clouds, labels, objects=..., ups=...)`` takes them.)doc")
      .def("__len__", [](const io::Dataset& d) { return d.scans.size(); })
      .def("__repr__", [](const io::Dataset& d) {
        return "<ironbag.Dataset " + d.root + ": " + std::to_string(d.scans.size()) + " scans in " +
               std::to_string(d.classes.size()) + " classes>";
      });

  m.def(
      "list_dataset",
      [](const std::filesystem::path& root) {
        py::gil_scoped_release release;
        return io::list_dataset(root.string());
      },
      py::arg("path"),
      R"doc(Lists a data set folder: ``DIR/<class>/<object>/<scan>.<ext>``.

Files of unknown extensions are ignored. The order never depends on the file system.

Parameters
----------
path : str or os.PathLike
    The folder.

Returns
-------
Dataset
    The classes (sorted) and the scans (sorted by path).

Raises
------
IoError
    The folder is not a readable directory or holds no scan at all.
)doc");
}

}  // namespace ironbag::python
