// Models and their kinematics and dynamics on NumPy vectors.
#include "bindings.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/model/closure.hpp>
#include <kinoatlas/model/dynamics.hpp>
#include <kinoatlas/model/model_io.hpp>

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <string>

namespace py = pybind11;

namespace kinoatlas::python {

namespace {

void require_size(const VecX& x, int n, const char* field) {
  if (x.size() != n)
    throw InputError("", 0, field, "has " + std::to_string(x.size()) + " values, the model needs " + std::to_string(n));
  // As a file's values (docs/TRAJECTORY_FORMAT.md): every figure of them finite.
  if (!(x.array().abs() <= kMaxTrajectoryValue).all())
    throw InputError("", 0, field, fmt::format("must be finite, within +-{:g}", kMaxTrajectoryValue));
}

// The model's physics at a state: dynamics, closure, singularity, energies.
void bind_dynamics(py::module_& m) {
  m.def(
      "forward_dynamics",
      [](const Model& model, const VecX& q, const VecX& v, const VecX& u) {
        require_size(q, model.nq(), "q");
        require_size(v, model.nq(), "v");
        require_size(u, model.na(), "u");
        DynamicsData data(model);
        return VecX(forward_dynamics(model, q, v, u, data));
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("u"),
      "ddq = f(q, v, u) of the constrained system (NumericalError where it is singular).");
  m.def(
      "inverse_dynamics",
      [](const Model& model, const VecX& q, const VecX& v, const VecX& ddq) {
        require_size(q, model.nq(), "q");
        require_size(v, model.nq(), "v");
        require_size(ddq, model.nq(), "ddq");
        DynamicsData data(model);
        return VecX(inverse_dynamics(model, q, v, ddq, data));
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("ddq"),
      "The actions u that give (q, v) the (consistent) acceleration ddq.");
  m.def(
      "closure",
      [](const Model& model, const VecX& q) {
        require_size(q, model.nq(), "q");
        ClosureData data(model);
        compute_closure(model, q, nullptr, ClosureOrder::residual, data);
        return VecX(data.phi);
      },
      py::arg("model"), py::arg("q"), "The loop-closure residual Phi(q) (3 rows per loop).");
  m.def(
      "singularity_function",
      [](const Model& model, const VecX& q) {
        require_size(q, model.nq(), "q");
        DynamicsData data(model);
        return singularity_function(model, q, data);
      },
      py::arg("model"), py::arg("q"), "det(Phi_r(q)); zero at a forward singularity.");
  m.def(
      "kinetic_energy",
      [](const Model& model, const VecX& q, const VecX& v) {
        require_size(q, model.nq(), "q");
        require_size(v, model.nq(), "v");
        DynamicsData data(model);
        return kinetic_energy(model, q, v, data);
      },
      py::arg("model"), py::arg("q"), py::arg("v"));
  m.def(
      "potential_energy",
      [](const Model& model, const VecX& q) {
        require_size(q, model.nq(), "q");
        DynamicsData data(model);
        return potential_energy(model, q, data);
      },
      py::arg("model"), py::arg("q"));
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<Model>(m, "Model", "A mechanism: links, joints, loops, actuators (immutable here).")
      .def_readonly("name", &Model::name)
      .def_readonly("source", &Model::source)
      .def_property_readonly("nq", &Model::nq, "Joint coordinates")
      .def_property_readonly("na", &Model::na, "Actuated coordinates (the size of u)")
      .def_property_readonly("ne", &Model::ne, "Loop-closure equations")
      .def_property_readonly("coordinates", &Model::coordinate_names)
      .def_property_readonly("actuated", &Model::actuated_names)
      .def("__repr__", [](const Model& model) {
        return "<kinoatlas.Model '" + model.name + "': " + std::to_string(model.nq()) + " coordinates, " +
               std::to_string(model.na()) + " actuated>";
      });
  m.def("load_model", &load_model, py::arg("path"), py::call_guard<py::gil_scoped_release>(),
        "Reads a model file (YAML, docs/MODEL_FORMAT.md).");
  m.def("parse_model", &parse_model, py::arg("text"), py::arg("name") = "<string>",
        "A model from YAML text; `name` is the file name errors give.");
  bind_dynamics(m);
}

}  // namespace kinoatlas::python
