// Trajectories (samples as N x n NumPy arrays) and kinoatlas.trajectory.v1 files.
#include "arrays.hpp"
#include "bindings.hpp"

#include <kinoatlas/io/trajectory_file.hpp>

#include <pybind11/stl.h>

#include <cmath>
#include <limits>

namespace py = pybind11;

namespace kinoatlas::python {

py::array_t<double> sample_array(const Trajectory& trajectory, SampleField field) {
  const auto n = static_cast<py::ssize_t>(trajectory.samples.size());
  auto width = [&]() -> py::ssize_t {
    if (field == SampleField::q || field == SampleField::v)
      return static_cast<py::ssize_t>(trajectory.coordinates.size());
    if (field == SampleField::u) return static_cast<py::ssize_t>(trajectory.actuated.size());
    return 0;  // a vector
  }();
  py::array_t<double> array = width ? py::array_t<double>({n, width}) : py::array_t<double>({n});
  double* out = array.mutable_data();
  for (const Sample& s : trajectory.samples) {
    switch (field) {
      case SampleField::t:
        *out++ = s.t;
        break;
      case SampleField::b:
        *out++ = s.b ? *s.b : std::numeric_limits<double>::quiet_NaN();
        break;
      case SampleField::q:
        out = std::copy(s.q.data(), s.q.data() + width, out);
        break;
      case SampleField::v:
        out = std::copy(s.v.data(), s.v.data() + width, out);
        break;
      case SampleField::u:
        out = std::copy(s.u.data(), s.u.data() + width, out);
        break;
    }
  }
  return array;
}

py::dict stats_dict(const PlannerStats& s) {
  py::dict d;
  d["planning_time_s"] = s.planning_time_s;
  d["cpu_time_s"] = s.cpu_time_s;
  d["nodes"] = s.nodes;
  d["start_tree_nodes"] = s.start_tree_nodes;
  d["goal_tree_nodes"] = s.goal_tree_nodes;
  d["charts"] = s.charts;
  d["iterations"] = s.iterations;
  d["seed"] = s.seed;
  d["threads"] = s.threads;
  d["search_seed"] = s.search_seed;
  d["best_gap"] = s.best_gap;
  d["repeated_motions"] = s.repeated_motions;
  d["nearest_time_s"] = s.nearest_time_s;
  d["heap_bytes"] = s.heap_bytes;
  py::list growth;
  for (const GrowthPoint& g : s.growth) {
    py::dict p;
    p["nodes"] = g.nodes;
    p["iterations"] = g.iterations;
    p["time_s"] = g.time_s;
    p["nearest_time_s"] = g.nearest_time_s;
    p["heap_bytes"] = g.heap_bytes;
    growth.append(p);
  }
  d["growth"] = growth;
  return d;
}

namespace {

py::object junction_dict(const Trajectory& t) {
  if (!t.junction) return py::none();
  py::dict d;
  d["index"] = t.junction->index;
  d["gap"] = t.junction->gap;
  d["gap_before"] = t.junction->gap_before ? py::cast(*t.junction->gap_before) : py::none();
  return d;
}

}  // namespace

void bind_trajectory(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "Samples of a motion; t, q, v, u, b are NumPy arrays (N, N x nq, N x nq, N x na, N).")
      .def_readonly("model", &Trajectory::model)
      .def_readonly("source", &Trajectory::source)
      .def_readonly("coordinates", &Trajectory::coordinates)
      .def_readonly("actuated", &Trajectory::actuated)
      .def_property_readonly("duration", &Trajectory::duration)
      .def_property_readonly("t", [](const Trajectory& t) { return sample_array(t, SampleField::t); })
      .def_property_readonly("q", [](const Trajectory& t) { return sample_array(t, SampleField::q); })
      .def_property_readonly("v", [](const Trajectory& t) { return sample_array(t, SampleField::v); })
      .def_property_readonly(
          "u", [](const Trajectory& t) { return sample_array(t, SampleField::u); },
          "u[i] is applied from t[i] to t[i + 1]")
      .def_property_readonly(
          "b", [](const Trajectory& t) { return sample_array(t, SampleField::b); },
          "b = 1/det(Phi_r) where recorded, NaN elsewhere")
      .def_property_readonly("junction", &junction_dict, "Where the two trees met: index, gap, gap_before")
      .def("__len__", [](const Trajectory& t) { return t.samples.size(); })
      .def("__repr__", [](const Trajectory& t) {
        return "<kinoatlas.Trajectory of '" + t.model + "': " + std::to_string(t.samples.size()) + " samples, " +
               std::to_string(t.duration()) + " s>";
      });

  py::class_<TrajectoryFile>(m, "TrajectoryFile", "A kinoatlas.trajectory.v1 file as read.")
      .def_readonly("trajectory", &TrajectoryFile::trajectory)
      .def_readonly("success", &TrajectoryFile::success)
      .def_readonly("message", &TrajectoryFile::message)
      .def_property_readonly("stats", [](const TrajectoryFile& f) -> py::object {
        return f.stats ? py::object(stats_dict(*f.stats)) : py::none();
      });
  m.def(
      "read_trajectory",
      [](const std::string& path) {
        py::gil_scoped_release release;
        // Ctrl-C ends a long read with KeyboardInterrupt.
        return read_trajectory_file(path, [] {
          py::gil_scoped_acquire gil;
          if (PyErr_CheckSignals() != 0) throw py::error_already_set();
        });
      },
      py::arg("path"), "Reads a plan, simulation or tracking file (kinoatlas.trajectory.v1).");
}

}  // namespace kinoatlas::python
