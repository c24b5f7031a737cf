"""kinoatlas.optimize (docs/OPTIMIZE.md): a plan of the lift made optimal in
time and in effort, passed by the independent check, ending at the goal."""
import numpy as np
import pytest

import kinoatlas as ka

LIFT = "problems/four_bar_lift.yaml"

pytestmark = pytest.mark.skipif(not ka.optimizer_available(), reason="built without Ipopt")


@pytest.fixture(scope="module")
def lift():
    problem = ka.load_problem(LIFT)
    result = ka.plan(problem, seed=1, time_limit=60)
    assert result.solved, result.message
    return problem, result.trajectory


@pytest.mark.parametrize("objective", ["time", "effort"])
def test_optimize_improves_and_passes_check(lift, objective, tmp_path):
    problem, seed = lift
    result = ka.optimize(problem, seed, objective=objective, time_limit=60)
    assert result.succeeded, result.message
    assert result.objective == objective
    assert result.objective_after < result.objective_before
    report = ka.check(problem, result.trajectory)
    assert report.passed, report.failures
    assert np.allclose(result.trajectory.v[-1], problem.goal_v, atol=1e-8)
    path = tmp_path / "optimized.json"
    result.save(str(path))
    assert ka.read_trajectory(str(path)).trajectory.duration == pytest.approx(result.duration_after)


def test_bad_objective_and_duration(lift):
    problem, seed = lift
    with pytest.raises(ka.InputError, match="objective"):
        ka.optimize(problem, seed, objective="speed")
    with pytest.raises(ka.InputError, match="duration"):
        ka.optimize(problem, seed, objective="effort", duration=-1.0)


def test_plan_and_optimize_runs_both_stages_in_one_call(tmp_path):
    problem = ka.load_problem(LIFT)
    both = ka.plan_and_optimize(problem, objective="time", seed=1, time_limit=120)
    assert both.plan.solved, both.plan.message
    assert both.optimized, both.optimization.message
    assert both.optimization.duration_before == pytest.approx(both.plan.trajectory.duration)
    assert both.trajectory.duration == pytest.approx(both.optimization.duration_after)
    assert both.trajectory.duration < both.plan.trajectory.duration
    report = ka.check(problem, both.trajectory)
    assert report.passed, report.failures
    path = tmp_path / "both.json"
    both.save(str(path))
    assert ka.read_trajectory(str(path)).trajectory.duration == pytest.approx(both.optimization.duration_after)
    with pytest.raises(ka.InputError, match="objective"):
        ka.plan_and_optimize(problem, objective="speed")
