// The library's errors as Python exceptions (docs in ironbag/__init__.pyi):
//   ironbag.Error(Exception)                 every library error (ironbag::Error)
//     IoError(Error, OSError)                a file cannot be opened, read or written
//     FormatError(Error, ValueError)         a file's content breaks its format
//       ModelFileError(FormatError)          a model file that is corrupt, truncated, of a future version
//     InputError(Error, ValueError)          input that cannot be processed (no descriptor, ...)
//     ConfigError(Error, ValueError)         a config value out of range, an unknown key (names the field)
// The message is the library's (str(e) == what()); the errors that name a file carry it as
// `filename`. The classes are written in Python (multiple bases, __str__) and run at import.
#include <cstring>
#include <exception>

#include <pybind11/eval.h>

#include "bindings.hpp"
#include "ironbag/core/error.hpp"

namespace ironbag::python {

namespace {

constexpr const char* kErrorClasses = R"PY(
class Error(Exception):
    """Base of every error of the ironbag library (C++ ``ironbag::Error``).

    ``str(e)`` is the library's message, which names the file or the field at fault.
    """

    def __str__(self):
        # OSError formats (errno, strerror, filename) on its own; a single message stays as is.
        return str(self.args[0]) if len(self.args) == 1 else super().__str__()


class IoError(Error, OSError):
    """A file cannot be opened, read or written (C++ ``ironbag::IoError``).

    An ``OSError``: ``except OSError`` catches it. ``filename`` is the file.
    """


class FormatError(Error, ValueError):
    """A file's content breaks its format: bad header, truncated data, unknown extension
    (C++ ``ironbag::FormatError``). A ``ValueError``; ``filename`` is the file."""

    filename = None


class ModelFileError(FormatError):
    """A model file that is corrupt, truncated, of a future format version or not a model at all
    (C++ ``ironbag::ModelFileError``). ``filename`` is the file."""


class InputError(Error, ValueError):
    """Input that is valid but cannot be processed: a cloud that gives no IRON descriptor (too
    few points, all of them NaN), a class with fewer than two usable clouds
    (C++ ``ironbag::InputError``)."""


class ConfigError(Error, ValueError):
    """A configuration value out of its range, of the wrong type, or an unknown key; the
    message names the field (C++ ``ironbag::ConfigError``)."""
)PY";

// The classes, created once per process and never freed (the translator may run until exit).
struct ErrorTypes {
  PyObject *error, *io, *format, *model_file, *input, *config;
};
ErrorTypes types{};

py::str decode_message(const char* text) {
  PyObject* s = PyUnicode_DecodeUTF8(text, static_cast<Py_ssize_t>(std::strlen(text)), "replace");
  if (!s) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(s);
}

// Raises `type(message)`, with `filename` set when the error names a file (decoded as os.fsdecode
// does, so a path that is not UTF-8 round-trips).
void raise(PyObject* type, const char* message, const std::string* path = nullptr) {
  py::object instance = py::handle(type)(decode_message(message));
  if (path) {
    PyObject* name = PyUnicode_DecodeFSDefaultAndSize(path->data(), static_cast<Py_ssize_t>(path->size()));
    if (!name) throw py::error_already_set();
    instance.attr("filename") = py::reinterpret_steal<py::object>(name);
  }
  PyErr_SetObject(type, instance.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const ModelFileError& e) {
    raise(types.model_file, e.what(), &e.path());
  } catch (const FormatError& e) {
    raise(types.format, e.what(), &e.path());
  } catch (const IoError& e) {
    raise(types.io, e.what(), &e.path());
  } catch (const InputError& e) {
    raise(types.input, e.what());
  } catch (const ConfigError& e) {
    raise(types.config, e.what());
  } catch (const Error& e) {
    raise(types.error, e.what());
  }
}

}  // namespace

void define_errors(py::module_& m) {
  py::dict scope;
  scope["__name__"] = "ironbag";
  scope["__builtins__"] = py::module_::import("builtins");
  py::exec(kErrorClasses, scope);
  const auto keep = [&](const char* name) {
    py::object type = scope[name];
    m.attr(name) = type;
    return type.release().ptr();  // one reference kept for the process's lifetime
  };
  types = {keep("Error"), keep("IoError"), keep("FormatError"), keep("ModelFileError"), keep("InputError"),
           keep("ConfigError")};
  py::register_exception_translator(&translate);
}

}  // namespace ironbag::python
