#include "optimization/nlp_solver.hpp"

#ifdef KINOATLAS_WITH_IPOPT

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <mutex>
#include <vector>

namespace kinoatlas::detail {

namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt's view of the transcription. Ipopt's arrays are wrapped, not
// copied into the transcription's vectors where it can be avoided.
class TranscriptionNlp : public Ipopt::TNLP {
 public:
  TranscriptionNlp(Transcription& nlp, const Bounds& variables, const VecX& z0, const Termination& termination,
                   const std::function<bool(int)>& progress, double progress_interval, NlpOutcome& outcome)
      : nlp_(nlp),
        variables_(variables),
        constraints_(nlp.constraint_bounds()),
        z0_(z0),
        termination_(termination),
        progress_(progress),
        progress_interval_(progress_interval),
        outcome_(outcome),
        last_progress_(Clock::now()) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = nlp_.layout().variables();
    m = nlp_.constraints();
    nnz_jac_g = nlp_.jacobian_entries();
    nnz_h_lag = 0;  // limited-memory Hessian
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    Eigen::Map<VecX>(x_l, n) = variables_.lower;
    Eigen::Map<VecX>(x_u, n) = variables_.upper;
    Eigen::Map<VecX>(g_l, m) = constraints_.lower;
    Eigen::Map<VecX>(g_u, m) = constraints_.upper;
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    Eigen::Map<VecX>(x, n) = z0_;
    return true;
  }
  bool eval_f(Index n, const Number* x, bool, Number& value) override {
    value = nlp_.objective_value(view(x, n));
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
    nlp_.objective_gradient(view(x, n), gradient_);
    Eigen::Map<VecX>(grad, n) = gradient_;
    return true;
  }
  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    if (!nlp_.constraint_values(view(x, n), g_)) return false;
    Eigen::Map<VecX>(g, m) = g_;
    return true;
  }
  bool eval_jac_g(Index n, const Number* x, bool, Index, Index entries, Index* rows, Index* columns,
                  Number* values) override {
    if (!x) {
      std::vector<int> r, c;
      nlp_.jacobian_structure(r, c);
      std::copy(r.begin(), r.end(), rows);
      std::copy(c.begin(), c.end(), columns);
      return true;
    }
    const auto begin = Clock::now();
    const bool ok = nlp_.jacobian_values(view(x, n), jacobian_);
    outcome_.jacobian_time_s += std::chrono::duration<double>(Clock::now() - begin).count();
    if (ok) Eigen::Map<VecX>(values, entries) = jacobian_;
    return ok;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Index iteration, Number, Number, Number, Number, Number, Number,
                             Number, Number, Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    outcome_.iterations = iteration;
    if (termination_()) return false;
    if (progress_ && Clock::now() - last_progress_ >= std::chrono::duration<double>(progress_interval_)) {
      last_progress_ = Clock::now();
      if (!progress_(iteration)) return false;
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    outcome_.z = Eigen::Map<const VecX>(x, n);
    using S = Ipopt::SolverReturn;
    switch (status) {
      case S::SUCCESS:
        outcome_.end = NlpOutcome::End::converged;
        break;
      case S::MAXITER_EXCEEDED:
      case S::CPUTIME_EXCEEDED:
      case S::USER_REQUESTED_STOP:
      case S::STOP_AT_ACCEPTABLE_POINT:
      case S::STOP_AT_TINY_STEP:
        outcome_.end = NlpOutcome::End::stopped;
        break;
      case S::LOCAL_INFEASIBILITY:
      case S::RESTORATION_FAILURE:
        outcome_.end = NlpOutcome::End::infeasible;
        break;
      default:
        outcome_.end = NlpOutcome::End::failed;
    }
    outcome_.reason = reason(status);
  }

 private:
  using Clock = std::chrono::steady_clock;
  const VecX& view(const Number* x, Index n) {
    z_ = Eigen::Map<const VecX>(x, n);
    return z_;
  }
  static const char* reason(Ipopt::SolverReturn status) {
    using S = Ipopt::SolverReturn;
    switch (status) {
      case S::SUCCESS:
        return "converged";
      case S::MAXITER_EXCEEDED:
        return "iteration limit reached";
      case S::CPUTIME_EXCEEDED:
        return "time limit reached";
      case S::USER_REQUESTED_STOP:
        return "stopped (time limit or request)";
      case S::STOP_AT_ACCEPTABLE_POINT:
        return "stopped at an acceptable point";
      case S::STOP_AT_TINY_STEP:
        return "stopped at a tiny step";
      case S::LOCAL_INFEASIBILITY:
        return "the constraints are locally infeasible";
      case S::RESTORATION_FAILURE:
        return "restoration of feasibility failed";
      case S::DIVERGING_ITERATES:
        return "the iterates diverged";
      case S::INVALID_NUMBER_DETECTED:
        return "the dynamics failed at an iterate";
      default:
        return "the solver failed";
    }
  }

  Transcription& nlp_;
  const Bounds& variables_;
  Bounds constraints_;
  const VecX& z0_;
  const Termination& termination_;
  const std::function<bool(int)>& progress_;
  double progress_interval_;
  NlpOutcome& outcome_;
  Clock::time_point last_progress_;
  VecX z_, g_, gradient_, jacobian_;
};

}  // namespace

NlpOutcome solve_nlp(Transcription& nlp, const Bounds& variables, const VecX& z0, const OptimizeSettings& settings,
                     const Termination& termination, const std::function<bool(int)>& progress,
                     double progress_interval) {
  // Debian's MUMPS is its sequential build, whose Fortran state is global:
  // two solves at once (bench --jobs 2 --optimize) crashed inside it. The
  // lock outlives the application, whose destruction frees MUMPS's state.
  static std::mutex one_solve_at_a_time;
  const std::lock_guard<std::mutex> lock(one_solve_at_a_time);
  NlpOutcome outcome;
  outcome.z = z0;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  Ipopt::OptionsList& options = *app->Options();
  options.SetIntegerValue("print_level", settings.solver_output);
  if (settings.derivative_test) {
    // Ipopt's own check of the constraints' Jacobian at the starting point,
    // printed with its output.
    options.SetStringValue("derivative_test", "first-order");
    options.SetNumericValue("point_perturbation_radius", 0.0);  // at the seed, not a random point near it
    options.SetIntegerValue("print_level", std::max(settings.solver_output, 4));
  }
  options.SetStringValue("sb", "yes");
  options.SetStringValue("hessian_approximation", "limited-memory");
  // For the least time, one curvature pair, not Ipopt's 6: an iteration
  // needs the fewest solves, and fewer iterations were needed too (the
  // throw's seeds 1-20: 0.66x the time at the median; the Delta's 0.88x).
  // For the least effort six: with one, the throw's 20 optimizations took
  // longer (median 20 s against 16 s) and 4 failed against 1.
  options.SetIntegerValue("limited_memory_max_history", nlp.objective() == Objective::time ? 1 : 6);
  options.SetNumericValue("tol", settings.tolerance);
  options.SetNumericValue("constr_viol_tol", kOptimizeConstraintTolerance);
  options.SetIntegerValue("max_iter", settings.max_iterations);
  // Ipopt relaxes bounds by 1e-8 relative and then projects the result back
  // into them, which moves a rate at its limit off the velocity closure.
  options.SetNumericValue("bound_relax_factor", 0.0);
  // MUMPS's automatic choice may order with SCOTCH, whose random seed made
  // two runs of one input differ; its own AMF orders the same way every time.
  options.SetIntegerValue("mumps_pivot_order", 2);
  // MUMPS's automatic scaling, computed again at every factorisation, made
  // the Delta's optimizations take about twice the time (seeds 1-6; the
  // throw's as long either way).
  options.SetIntegerValue("mumps_scaling", 0);
  options.SetNumericValue("max_cpu_time", settings.time_limit);
  // No options file: an ipopt.opt in the working directory would otherwise
  // change the solve (and Ipopt could write where it names).
  if (app->Initialize("") != Ipopt::Solve_Succeeded) {
    outcome.reason = "Ipopt could not start";
    return outcome;
  }
  Ipopt::SmartPtr<Ipopt::TNLP> problem =
      new TranscriptionNlp(nlp, variables, z0, termination, progress, progress_interval, outcome);
  app->OptimizeTNLP(problem);
  return outcome;
}

}  // namespace kinoatlas::detail

#else  // a build without Ipopt: optimize() refuses before it gets here

namespace kinoatlas::detail {

NlpOutcome solve_nlp(Transcription&, const Bounds&, const VecX& z0, const OptimizeSettings&, const Termination&,
                     const std::function<bool(int)>&, double) {
  NlpOutcome outcome;
  outcome.z = z0;
  outcome.reason = "this kinoatlas is built without Ipopt";
  return outcome;
}

}  // namespace kinoatlas::detail

#endif
