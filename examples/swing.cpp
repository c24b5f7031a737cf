// Uses the library directly: load the five-bar, start it at the reference
// start state with no torque, let it swing for two seconds and print the
// energy balance.
#include <kinoatlas/dynamics.hpp>
#include <kinoatlas/model_io.hpp>
#include <kinoatlas/projection.hpp>
#include <kinoatlas/simulation.hpp>

#include <fmt/format.h>

int main(int argc, char** argv) {
  using namespace kinoatlas;
  const Model model = load_model(argc > 1 ? argv[1] : "models/five_bar.yaml");
  SimulationRequest request;
  request.q0 = VecX(model.nq());
  request.q0 << 1.4883902277104415, 0.4671745577216398, 2.3653051746204135, 0.3390449936962651,
      1.6232703534308268;
  request.v0 = VecX::Zero(model.nq());
  request.u = VecX::Zero(model.na());
  request.duration = 2.0;
  accept_state(model, request.q0, request.v0, {"example", 0, "q0", "v0"});

  const Trajectory trajectory = simulate_projected_rk4(model, request);
  DynamicsData data(model);
  for (std::size_t i = 0; i < trajectory.samples.size(); i += 50) {
    const Sample& s = trajectory.samples[i];
    const double energy =
        kinetic_energy(model, s.q, s.v, data) + potential_energy(model, s.q, data);
    fmt::print("t = {:4.2f} s  q1 = {:+.4f}  q5 = {:+.4f}  E = {:.6f} J  det(Phi_r) = {:+.4f}\n",
               s.t, s.q[0], s.q[4], energy, singularity_function(model, s.q, data));
  }
  return 0;
}
