#pragma once
// The extension module _ironbag, one binding file per layer of the library (io, ndt, iron, bag,
// classify, train, segment) plus the shared pieces (errors, config, arrays). Each file defines the Python
// names of its layer in define_<layer>(module); module.cpp calls them in dependency order.
#include <pybind11/pybind11.h>

namespace ironbag::python {

namespace py = pybind11;

/// Names a class as the package's in help() and in signatures (ironbag.Model, not
/// ironbag._ironbag.Model): before its methods are defined.
template <typename Class>
Class& in_package(Class& cls) {
  cls.attr("__module__") = "ironbag";
  return cls;
}

void define_errors(py::module_& m);    // errors.cpp: ironbag.Error and its subclasses, the translator
void define_config(py::module_& m);    // config.cpp: default_config()
void define_io(py::module_& m);        // io.cpp: read_cloud, list_dataset
void define_ndt(py::module_& m);       // ndt.cpp: NdtMap, ndt_map
void define_iron(py::module_& m);      // iron.cpp: iron_descriptors
void define_classify(py::module_& m);  // classify.cpp: Model, Classification
void define_bag(py::module_& m);       // bag.cpp: standardise, Model.signature, Model.encode
void define_train(py::module_& m);     // train.cpp: train, train_folder
void define_segment(py::module_& m);  // segment.cpp: ScenePipeline, segment, Scene, SceneObject

}  // namespace ironbag::python
