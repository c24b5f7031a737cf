// kinoatlas._core, the extension under the kinoatlas package
// (python/kinoatlas/__init__.py): the C++ API's load / plan / check /
// execute / render functions on NumPy arrays (docs/PYTHON.md).
#include "bindings.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/version.hpp>

namespace py = pybind11;

namespace kinoatlas::python {

namespace {

// Leaked on purpose: the types must outlive every translated exception, and
// destroying them after the interpreter has gone would crash.
py::exception<InputError>* input_error = nullptr;
py::exception<NumericalError>* numerical_error = nullptr;

}  // namespace

void bind_errors(py::module_& m) {
  input_error = new py::exception<InputError>(m, "InputError", PyExc_ValueError);
  numerical_error = new py::exception<NumericalError>(m, "NumericalError", PyExc_ArithmeticError);
  input_error->doc() = "Bad input: .file, .line (0 when unknown), .field and .problem say where and what.";
  numerical_error->doc() = "A computation that has no answer here (a singular system, a failed projection).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object error = py::reinterpret_borrow<py::object>(input_error->ptr())(e.what());
      error.attr("file") = e.file();
      error.attr("line") = e.line();
      error.attr("field") = e.field();
      error.attr("problem") = e.problem();
      PyErr_SetObject(input_error->ptr(), error.ptr());
    } catch (const NumericalError& e) {
      PyErr_SetString(numerical_error->ptr(), e.what());
    }
  });
}

}  // namespace kinoatlas::python

PYBIND11_MODULE(_core, m) {
  m.doc() = "Dynamic motion planning for closed-chain robots that never crosses a forward singularity.";
  m.attr("__version__") = kinoatlas::library_version();  // the project version in CMakeLists.txt
  using namespace kinoatlas::python;
  bind_errors(m);
  bind_model(m);
  bind_trajectory(m);
  bind_planning(m);
  bind_execution(m);
}
