#pragma once
// The kinoatlas Python module (pybind11): one binder per pipeline stage.
#include <pybind11/pybind11.h>

namespace kinoatlas::python {

void bind_errors(pybind11::module_& m);
void bind_model(pybind11::module_& m);       // models, dynamics, closure
void bind_trajectory(pybind11::module_& m);  // trajectories, their files
void bind_planning(pybind11::module_& m);    // problems, plan, optimize, check
void bind_execution(pybind11::module_& m);   // simulate, track, replay, render

}  // namespace kinoatlas::python
