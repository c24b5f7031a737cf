#pragma once
// Trajectories as NumPy arrays (shared by the binders).
#include <kinoatlas/planning/plan_result.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace kinoatlas::python {

// One row per sample: `field` of every sample (t as an N vector, b as an N
// vector with NaN where a sample has none).
enum class SampleField { t, q, v, u, b };
pybind11::array_t<double> sample_array(const Trajectory& trajectory, SampleField field);

}  // namespace kinoatlas::python
