// ironbag.iron_descriptors (ironbag/iron, docs/method.md §2; §3 when standardised).
#include <cstdint>

#include "arrays.hpp"
#include "bindings.hpp"
#include "config.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/iron/descriptor.hpp"
#include "ironbag/ndt/ndt_map.hpp"

namespace ironbag::python {

void define_iron(py::module_& m) {
  m.def(
      "iron_descriptors",
      [](const py::object& source, const ConfigArg& config, bool standardise) {
        const Config c = config_from_py(config);
        Descriptors out;
        if (py::isinstance<NdtMap>(source)) {
          const NdtMap& map = source.cast<const NdtMap&>();
          py::gil_scoped_release release;
          IronExtractor(c.iron).compute(map, out);
        } else {
          const PointsView view = points_view(source, "points");
          py::gil_scoped_release release;
          Cloud scratch;
          const NdtMap map = NdtBuilder(c.ndt).build(point_span(view, scratch));
          IronExtractor(c.iron).compute(map, out);
        }
        if (standardise) standardise_rows(out.values);
        static_assert(sizeof(int) == sizeof(std::int32_t));
        auto* cells = new std::vector<int>(std::move(out.cell));
        py::array_t<std::int32_t> cell_array({static_cast<py::ssize_t>(cells->size())},
                                             {py::ssize_t{sizeof(int)}}, cells->data(), owner_capsule(cells));
        return py::make_tuple(matrix_array(std::move(out.values)), cell_array);
      },
      py::arg("source"), py::arg("config") = py::none(), py::arg("standardise") = false,
      R"doc(IRON descriptors of a cloud or an NDT map (docs/method.md §2).

One descriptor per NDT cell with a well-defined normal and enough neighbours within
``iron.radius_m``: two D x A histograms side by side (angles between normals, and between a
normal and the line to the neighbour), each row normalised to sum 1.

Parameters
----------
source : numpy.ndarray or NdtMap
    A cloud ((N, 3) or (H, W, 3) float32/float64 [m], NaNs skipped), whose NDT map is built
    with the ``ndt`` section of ``config``; or a map from :func:`ndt_map`.
config : dict, optional
    Parameters as in :func:`train` (``iron``: ``radius_m``, ``distance_bins``, ``angle_bins``,
    ``min_neighbours``, ...). Pass ``model.config`` to describe clouds as a model does.
standardise : bool, optional
    Standardise every row (docs/method.md §3: minus its mean, over its standard deviation), as
    classification does before the signature. Default False: the histograms.

Returns
-------
descriptors : numpy.ndarray
    (D, 2 * distance_bins * angle_bins) float32: (D, 48) with the paper's parameters.
cells : numpy.ndarray
    (D,) int32: the NDT cell of each descriptor (an index into the map's cells, in the order
    of :func:`ndt_map` with the same config).

Raises
------
ValueError
    ``source`` is neither an NdtMap nor an (N, 3) or (H, W, 3) float32/float64 array.
ConfigError
    A parameter is out of range (a ``ValueError``).
)doc");
}

}  // namespace ironbag::python
