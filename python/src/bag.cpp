// ironbag.standardise, Model.signature, Model.encode (ironbag/bag, docs/method.md §3-6).
#include "arrays.hpp"
#include "bindings.hpp"
#include "ironbag/bag/signature.hpp"
#include "ironbag/bag/standardise.hpp"
#include "ironbag/core/error.hpp"
#include "model_handle.hpp"

namespace ironbag::python {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// Descriptors as a C-contiguous float32 array of `cols` columns (any when cols < 0), converted
// when need be; ValueError for another shape.
FloatArray descriptor_array(const py::handle& descriptors, Eigen::Index cols) {
  const py::array a = py::array::ensure(descriptors);
  const std::string expected = cols >= 0 ? std::to_string(cols) : std::string("dim");
  if (!a || a.ndim() != 2 || (cols >= 0 && a.shape(1) != cols))
    throw py::value_error("descriptors must be a (D, " + expected + ") float32 array, got " +
                          (a ? describe(a) : type_name(descriptors)));
  return FloatArray::ensure(a);
}

Eigen::Map<const RowMatrixf> rows_of(const FloatArray& a) { return {a.data(), a.shape(0), a.shape(1)}; }

}  // namespace

void define_bag(py::module_& m) {
  m.def(
      "standardise",
      [](const py::object& descriptors) {
        RowMatrixf rows = rows_of(descriptor_array(descriptors, -1));
        standardise_rows(rows);
        return matrix_array(std::move(rows));
      },
      py::arg("descriptors"),
      R"doc(Standardises every descriptor (docs/method.md §3): minus the mean of its own values, over their
standard deviation (a row with none becomes zeros).

Parameters
----------
descriptors : numpy.ndarray
    (D, dim) array (converted to float32), e.g. from :func:`iron_descriptors`.

Returns
-------
numpy.ndarray
    (D, dim) float32, a new array.
)doc");

  // The Model's bag-of-words methods: added to the class defined in classify.cpp.
  auto model = py::reinterpret_borrow<py::class_<ModelHandle, ModelPtr>>(m.attr("Model"));
  model.def(
      "signature",
      [](ModelHandle& h, const PointsArg& points) {
        const PointsView view = points_view(points);
        VectorXf s;
        {
          py::gil_scoped_release release;
          ModelHandle::Worker& w = h.worker();
          s = w.classifier.signature(point_span(view, w.cloud));
        }
        return vector_array(std::move(s));
      },
      py::arg("points"),
      R"doc(The structural signature of a cloud (docs/method.md §6): NDT map, IRON descriptors, standardised,
whitened, soft-assigned to the code book and averaged. Releases the GIL.

Parameters
----------
points : numpy.ndarray
    (N, 3) or (H, W, 3) float32/float64 [m], as for :meth:`classify`.

Returns
-------
numpy.ndarray
    (K,) float32, summing to 1; :meth:`classify_signature` classifies it.

Raises
------
ValueError
    ``points`` is not an (N, 3) or (H, W, 3) float32/float64 array.
InputError
    The cloud gives no IRON descriptor (a ``ValueError``).
)doc");
  model.def(
      "encode",
      [](ModelHandle& h, const py::object& descriptors) {
        const Model& mo = h.model();
        const FloatArray a = descriptor_array(descriptors, mo.whitening.input_dim());
        if (a.shape(0) == 0) throw InputError("no descriptor to encode: a signature needs at least one");
        VectorXf s;
        {
          py::gil_scoped_release release;
          // The whitening is folded into the encoder's code book, as classification does.
          SignatureEncoder encoder(mo.whitening, mo.codebook, mo.config.signature);
          s = encoder.encode(rows_of(a));
        }
        return vector_array(std::move(s));
      },
      py::arg("descriptors"),
      R"doc(The signature of standardised IRON descriptors (docs/method.md §4-6): whitened with the model's
whitening and soft-assigned to its code book.

``model.encode(standardise(iron_descriptors(points, model.config)[0]))`` equals
``model.signature(points)``.

Parameters
----------
descriptors : numpy.ndarray
    (D, descriptor_dim) array, D >= 1, standardised (:func:`standardise`); converted to float32.

Returns
-------
numpy.ndarray
    (K,) float32, summing to 1.

Raises
------
ValueError
    The array is not (D, descriptor_dim).
InputError
    D is 0 (a ``ValueError``).
)doc");
}

}  // namespace ironbag::python
