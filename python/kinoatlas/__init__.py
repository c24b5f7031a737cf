"""kinoatlas: dynamic motion planning for closed-chain robots that never
crosses a forward singularity.

The C++ library's API on NumPy arrays (docs/PYTHON.md): load a model or a
problem, plan with a time limit (Ctrl-C stops it), check, simulate, track,
replay, render, optimize a plan (time or effort) and resample it into set-points for a drive. Results are typed objects; the extension is
kinoatlas._core, and every public name is here.
"""

from ._core import (
    CheckReport,
    CheckTolerances,
    GapClosing,
    GrowthPoint,
    InputError,
    Junction,
    Model,
    NumericalError,
    OptimizedPlan,
    OptimizeResult,
    PlannerStats,
    PlanResult,
    Problem,
    SetPoints,
    SimulationResult,
    TrackingReport,
    TrackingResult,
    Trajectory,
    TrajectoryFile,
    __version__,
    check,
    closure,
    engine_available,
    forward_dynamics,
    inverse_dynamics,
    kinetic_energy,
    load_model,
    load_problem,
    optimize,
    optimizer_available,
    parse_model,
    parse_problem,
    plan,
    plan_and_optimize,
    potential_energy,
    read_trajectory,
    render,
    replay,
    search_count,
    simulate,
    singularity_function,
    track,
    write_set_points,
)

__all__ = [
    "CheckReport", "CheckTolerances", "GapClosing", "GrowthPoint", "InputError", "Junction", "Model",
    "NumericalError", "OptimizedPlan", "OptimizeResult", "PlannerStats", "PlanResult", "Problem", "SetPoints", "SimulationResult", "TrackingReport",
    "TrackingResult", "Trajectory", "TrajectoryFile", "__version__", "check", "closure", "engine_available",
    "forward_dynamics", "inverse_dynamics", "kinetic_energy", "load_model", "load_problem", "optimize", "optimizer_available", "parse_model",
    "parse_problem", "plan", "plan_and_optimize", "potential_energy", "read_trajectory", "render", "replay", "search_count",
    "simulate", "singularity_function", "track", "write_set_points",
]

# What the user meets names the package, not its private extension.
for _name in __all__:
    _obj = globals()[_name]
    if hasattr(_obj, "__module__"):
        try:
            _obj.__module__ = __name__
        except (AttributeError, TypeError):
            pass
del _name, _obj
