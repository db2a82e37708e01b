// The extension module ironbag._ironbag; the package ironbag (python/ironbag/__init__.py)
// re-exports it. Bindings one file per layer (bindings.hpp).
#include "bindings.hpp"
#include "ironbag/core/version.hpp"

PYBIND11_MODULE(_ironbag, m) {
  namespace ib = ironbag::python;
  m.doc() = "IRON-BAG: classify humans and objects in depth data (the C++ library ironbag).";
  m.attr("__version__") = ironbag::version();
  ib::define_errors(m);
  ib::define_config(m);
  ib::define_io(m);
  ib::define_ndt(m);
  ib::define_iron(m);
  ib::define_classify(m);
  ib::define_bag(m);    // adds to Model: after define_classify
  ib::define_train(m);
  ib::define_segment(m);  // uses Model and Classification: after define_classify
}
