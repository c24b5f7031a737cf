// Trajectories (samples as N x n NumPy arrays) and kinoatlas.trajectory.v1 files.
#include "arrays.hpp"
#include "bindings.hpp"

#include <kinoatlas/io/set_points_file.hpp>
#include <kinoatlas/io/trajectory_file.hpp>

#include <pybind11/eigen.h>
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

namespace {

// The planner's statistics as typed, read-only objects (a plan's, a file's).
void bind_stats(py::module_& m) {
  py::class_<GrowthPoint>(m, "GrowthPoint", "The search as the trees passed `nodes` nodes (bench --growth).")
      .def_readonly("nodes", &GrowthPoint::nodes)
      .def_readonly("iterations", &GrowthPoint::iterations)
      .def_readonly("time_s", &GrowthPoint::time_s, "Wall time from the start of the search")
      .def_readonly("nearest_time_s", &GrowthPoint::nearest_time_s, "Of it, in nearest-neighbour queries")
      .def_readonly("heap_bytes", &GrowthPoint::heap_bytes, "Heap in use beyond the start's");
  py::class_<PlannerStats>(m, "PlannerStats", "What a search counted and measured.")
      .def_readonly("planning_time_s", &PlannerStats::planning_time_s, "Wall time, search and gap closing")
      .def_readonly("cpu_time_s", &PlannerStats::cpu_time_s)
      .def_readonly("nodes", &PlannerStats::nodes, "Both trees together")
      .def_readonly("start_tree_nodes", &PlannerStats::start_tree_nodes)
      .def_readonly("goal_tree_nodes", &PlannerStats::goal_tree_nodes)
      .def_readonly("charts", &PlannerStats::charts)
      .def_readonly("iterations", &PlannerStats::iterations)
      .def_readonly("seed", &PlannerStats::seed)
      .def_readonly("threads", &PlannerStats::threads)
      .def_readonly("search_seed", &PlannerStats::search_seed, "The seed of the search whose result this is")
      .def_readonly("best_gap", &PlannerStats::best_gap, "Closest the trees (or tree and goal) came, metric")
      .def_readonly("repeated_motions", &PlannerStats::repeated_motions)
      .def_readonly("goal_tree_extensions", &PlannerStats::goal_tree_extensions)
      .def_readonly("nearest_time_s", &PlannerStats::nearest_time_s)
      .def_readonly("heap_bytes", &PlannerStats::heap_bytes)
      .def_readonly("growth", &PlannerStats::growth, "As the trees passed 1000, 2000, 5000, ... nodes")
      .def("__repr__", [](const PlannerStats& s) {
        return "<kinoatlas.PlannerStats: " + std::to_string(s.nodes) + " nodes, " + std::to_string(s.charts) +
               " charts, " + std::to_string(s.planning_time_s) + " s>";
      });
  py::class_<Junction>(m, "Junction", "Where the two trees met: the sample index and the gap (metric).")
      .def_readonly("index", &Junction::index)
      .def_readonly("gap", &Junction::gap)
      .def_readonly("gap_before", &Junction::gap_before, "The raw plan's gap, when the gap was closed");
}

// Set-points for a drive (execution/set_points.hpp) and their files.
void bind_set_points(py::module_& m) {
  py::class_<SetPoints>(
      m, "SetPoints", "The actuated joints at a fixed rate: t (N), position, velocity, acceleration, effort (N x na).")
      .def_readonly("model", &SetPoints::model)
      .def_readonly("joints", &SetPoints::joints, "The actuated joints, one column each")
      .def_readonly("rate", &SetPoints::rate, "Hz")
      .def_readonly("t", &SetPoints::t, "k / rate, s")
      .def_readonly("position", &SetPoints::position)
      .def_readonly("velocity", &SetPoints::velocity)
      .def_readonly("acceleration", &SetPoints::acceleration)
      .def_readonly("effort", &SetPoints::effort, "Feed-forward: inverse dynamics along the motion")
      .def("__len__", &SetPoints::size);
  m.def(
      "write_set_points",
      [](const SetPoints& points, const std::string& path, const std::string& format) {
        write_set_points(points, path, set_points_format(path, format));
      },
      py::arg("points"), py::arg("path"), py::arg("format") = "",
      "Writes CSV or a JointTrajectory document (yaml, json); the format from the path's extension unless named.");
}

}  // namespace

void bind_trajectory(py::module_& m) {
  bind_stats(m);
  bind_set_points(m);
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
      .def_readonly("junction", &Trajectory::junction, "Where the two trees met (a Junction), or None")
      .def(
          "resample",
          [](const Trajectory& t, double rate, const Model& model) {
            py::gil_scoped_release release;
            return resample(model, t, rate);
          },
          py::arg("rate"), py::arg("model"),
          "Set-points at `rate` Hz on the motion re-simulated with `model` (kinoatlas export).")
      .def("__len__", [](const Trajectory& t) { return t.samples.size(); })
      .def("__repr__", [](const Trajectory& t) {
        return "<kinoatlas.Trajectory of '" + t.model + "': " + std::to_string(t.samples.size()) + " samples, " +
               std::to_string(t.duration()) + " s>";
      });

  py::class_<TrajectoryFile>(m, "TrajectoryFile", "A kinoatlas.trajectory.v1 file as read.")
      .def_readonly("trajectory", &TrajectoryFile::trajectory)
      .def_readonly("success", &TrajectoryFile::success)
      .def_readonly("message", &TrajectoryFile::message)
      .def_readonly("stats", &TrajectoryFile::stats, "The planner's PlannerStats, or None");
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
