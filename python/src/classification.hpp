#pragma once
// A Classification with the names of its model's classes: the C++ side of ironbag.Classification
// (classify.cpp), shared with the objects of a scene (segment.cpp).
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "ironbag/classify/classifier.hpp"

namespace ironbag::python {

namespace py = pybind11;

struct NamedClassification {
  Classification c;
  std::shared_ptr<const std::vector<std::string>> names;
  bool background_class = false;  ///< the model has a background class (Model::background)
  /// The class of `index`, None for -1 (unknown).
  py::object name(int index) const {
    return index < 0 ? py::object(py::none()) : py::object(py::str((*names)[static_cast<std::size_t>(index)]));
  }
  /// The kNN weight of every class, by name.
  py::dict weights() const {
    py::dict w;
    for (std::size_t k = 0; k < c.weights.size(); ++k) w[py::str((*names)[k])] = c.weights[k];
    return w;
  }
};

}  // namespace ironbag::python
