// simulate, track and replay a plan on a simulated robot, render a page.
#include "bindings.hpp"

#include <kinoatlas/core/error.hpp>
#include <kinoatlas/core/output_file.hpp>
#include <kinoatlas/execution/simulated_robot.hpp>
#include <kinoatlas/execution/tracking.hpp>
#include <kinoatlas/io/trajectory_file.hpp>
#include <kinoatlas/model/state_input.hpp>
#include <kinoatlas/manifold/manifold.hpp>
#include <kinoatlas/trajectory/simulate.hpp>
#include <kinoatlas/view/figures.hpp>

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <filesystem>
#include <optional>

namespace py = pybind11;

namespace kinoatlas::python {

namespace {

SimulationResult simulate_from_python(const Model& model, const VecX& q0, const VecX& v0, const VecX& u,
                                      double duration, double step, const std::string& method,
                                      bool singularity_avoidance, double margin, bool force_projection) {
  SimulationRequest request;
  request.q0 = q0;
  request.v0 = v0;
  request.u = u;
  // As `kinoatlas simulate` does: a state off the manifold is refused (or projected).
  const StateOrigin origin{"", 0, "q0", "v0"};
  accept_state(model, request.q0, request.v0, origin, force_projection);
  request.duration = duration;
  request.step = step;
  if (!parse_integration_method(method, request.method))
    throw InputError("", 0, "method", "'" + method + "': rk4, trapezoid, projected-rk4 or ambient-rk4");
  request.avoidance = {singularity_avoidance, margin};
  require_outside_margin(model, request.q0, request.avoidance, origin);
  py::gil_scoped_release release;
  return simulate(model, request);
}

TrackingResult execute(const Problem& problem, const Trajectory& plan, bool feedback, const std::string& engine,
                       double mass_error, TrackingSettings settings) {
  settings.feedback = feedback;
  if (!(mass_error >= kMinMassError && mass_error <= kMaxMassError))
    throw InputError("", 0, "mass_error", fmt::format("must be in [{}, {}]", kMinMassError, kMaxMassError));
  py::gil_scoped_release release;
  std::unique_ptr<SimulatedRobot> robot = make_simulated_robot(
      engine, with_scaled_masses(problem.model, 1.0 + mass_error), problem.obstacles, problem.collisions);
  return track(problem.model, plan, *robot, settings);
}

void bind_results(py::module_& m) {
  py::class_<SimulationResult>(m, "SimulationResult")
      .def_readonly("trajectory", &SimulationResult::trajectory)
      .def_readonly("completed", &SimulationResult::completed)
      .def_readonly("message", &SimulationResult::message)
      .def_readonly("charts", &SimulationResult::charts)
      .def(
          "save", [](const SimulationResult& r, const std::string& path) { write_simulation(r, path); },
          py::arg("path"));
  py::class_<TrackingReport>(m, "TrackingReport", "Errors of the executed motion against the plan.")
      .def_readonly("steps", &TrackingReport::steps)
      .def_readonly("saturated_steps", &TrackingReport::saturated_steps)
      .def_readonly("max_error", &TrackingReport::max_error)
      .def_readonly("rms_error", &TrackingReport::rms_error)
      .def_readonly("final_error", &TrackingReport::final_error)
      .def_readonly("max_full_error", &TrackingReport::max_full_error)
      .def_readonly("max_end_effector_error", &TrackingReport::max_end_effector_error)
      .def_readonly("max_velocity_error", &TrackingReport::max_velocity_error)
      .def_readonly("max_effort_ratio", &TrackingReport::max_effort_ratio)
      .def_readonly("max_loop_residual", &TrackingReport::max_loop_residual)
      .def_readonly("min_abs_det", &TrackingReport::min_abs_det)
      .def_readonly("contact", &TrackingReport::contact)
      .def_readonly("message", &TrackingReport::message);
  py::class_<TrackingResult>(m, "TrackingResult")
      .def_readonly("executed", &TrackingResult::executed)
      .def_readonly("report", &TrackingResult::report)
      .def_readonly("engine", &TrackingResult::engine)
      .def_property_readonly("completed", &TrackingResult::completed)
      .def(
          "save", [](const TrackingResult& r, const std::string& path) { write_tracking(r, path); }, py::arg("path"));
}

}  // namespace

void bind_execution(py::module_& m) {
  bind_results(m);
  const SingularityAvoidance avoidance;
  m.def("simulate", &simulate_from_python, py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("u"), py::kw_only(),
        py::arg("duration") = 1.0, py::arg("step") = 0.01, py::arg("method") = "rk4",
        py::arg("singularity_avoidance") = avoidance.enabled, py::arg("margin") = avoidance.margin,
        py::arg("force_projection") = false,
        "(q0, v0) must lie on the manifold (InputError otherwise, unless force_projection). "
        "Forward dynamics under a constant action on the state manifold, one sample per step.");
  const TrackingSettings tracking;
  for (const bool feedback : {true, false}) {
    m.def(
        feedback ? "track" : "replay",
        [feedback](const Problem& problem, const Trajectory& plan, const std::string& engine, double mass_error,
                   double kp, double kd, double step, double initial_error, double sensor_noise, std::uint64_t seed) {
          return execute(problem, plan, feedback, engine, mass_error,
                         {feedback, kp, kd, step, initial_error, sensor_noise, seed});
        },
        py::arg("problem"), py::arg("plan"), py::kw_only(), py::arg("engine") = "kinoatlas",
        py::arg("mass_error") = 0.0, py::arg("kp") = tracking.kp, py::arg("kd") = tracking.kd,
        py::arg("step") = tracking.step, py::arg("initial_error") = tracking.initial_error,
        py::arg("sensor_noise") = tracking.sensor_noise, py::arg("seed") = tracking.seed,
        feedback ? "Executes the plan with computed-torque feedback on a simulated robot (kinoatlas or mujoco)."
                 : "Replays the plan's actions open loop on a simulated robot (kinoatlas or mujoco).");
  }
  m.def("engine_available", &engine_available, py::arg("engine"), "Whether this build has the simulated robot.");
  m.def(
      "render",
      [](const Problem& problem, const Trajectory& trajectory, const std::string& path, int frames, int samples,
         const std::optional<Trajectory>& beside) {
        py::gil_scoped_release release;
        const std::string extension = std::filesystem::path(path).extension().string();
        write_file_atomically(path, render_figure(problem, trajectory, nullptr, extension,
                                                  {frames, samples, beside ? &*beside : nullptr}));
      },
      py::arg("problem"), py::arg("trajectory"), py::arg("path"), py::kw_only(), py::arg("frames") = 8,
      py::arg("samples") = RenderSettings{}.samples, py::arg("beside") = std::nullopt,
      "Writes the page (.html) or the strip of snapshots (.svg) of a trajectory, as `kinoatlas render`; "
      "`beside`: another motion of the problem drawn dashed beside it (--beside).");
}

}  // namespace kinoatlas::python
