"""The Python API under hostile arguments: every function and every
settable attribute of a Problem given values a hostile caller would pass.

The contract (docs/PYTHON.md): a call either succeeds or raises one of the
module's errors or Python's own argument errors; never a crash, a hang or a
non-finite number in what it returns. The same seed gives the same calls.
"""
import math
import os
import random

import numpy as np
import pytest

import kinoatlas as ka

ALLOWED = (ka.InputError, ka.NumericalError, TypeError, ValueError, OverflowError)
HOSTILE_FLOATS = [0.0, -0.0, -1.0, 1e-300, 1e-9, 1e308, -1e308, math.nan, math.inf, -math.inf, 2.0 ** 63, 1e6]
HOSTILE_INTS = [0, -1, 1, 2 ** 31, 2 ** 63, 2 ** 64, -2 ** 63, 10 ** 9]
HOSTILE_OTHER = [None, "", "x", "x\0y", [], [1.0], [math.nan], {}, object()]
CALLS = 600


def hostile(rng, like):
    """A value for an argument whose well-formed value is `like`."""
    r = rng.random()
    if r < 0.15:
        return rng.choice(HOSTILE_OTHER)
    if isinstance(like, bool):
        return rng.choice([True, False, 2, "yes"])
    if isinstance(like, int):
        return rng.choice(HOSTILE_INTS + [rng.choice(HOSTILE_FLOATS)])
    if isinstance(like, float):
        return rng.choice(HOSTILE_FLOATS)
    if isinstance(like, str):
        return rng.choice(["", "x", "rk4", "kinoatlas", "mujoco", "ompl-kpiece", "\n", "x\0y", "a" * 5000])
    if isinstance(like, np.ndarray):
        x = np.array(like, dtype=float)
        kind = rng.choice(["value", "size", "empty", "huge"])
        if kind == "value" and x.size:
            x[rng.randrange(x.size)] = rng.choice(HOSTILE_FLOATS)
        elif kind == "size":
            x = np.append(x, 0.0)
        elif kind == "empty":
            x = np.zeros(0)
        else:
            x = np.full(10 ** 5, 1.0)
        return x
    return like


def all_finite(value):
    if isinstance(value, float):
        return math.isfinite(value)
    if isinstance(value, np.ndarray):
        return bool(np.isfinite(value).all())
    return True


@pytest.fixture(scope="module")
def inputs():
    lift = ka.load_problem("problems/four_bar_lift.yaml")
    plan = ka.plan(lift, seed=2)
    assert plan.solved
    return lift, plan.trajectory


def calls(lift, trajectory, tmp_path):
    """(name, function, well-formed positional arguments, keyword arguments)."""
    m = lift.model
    q, v, u = np.array(lift.start_q), np.array(lift.start_v), np.zeros(m.na)
    return [
        ("forward_dynamics", ka.forward_dynamics, [m, q, v, u], {}),
        ("inverse_dynamics", ka.inverse_dynamics, [m, q, v, np.zeros(m.nq)], {}),
        ("kinetic_energy", ka.kinetic_energy, [m, q, v], {}),
        ("potential_energy", ka.potential_energy, [m, q], {}),
        ("closure", ka.closure, [m, q], {}),
        ("singularity_function", ka.singularity_function, [m, q], {}),
        ("simulate", ka.simulate, [m, q, v, u], {"duration": 0.2, "step": 0.01, "method": "rk4", "margin": 0.05}),
        ("check", ka.check, [lift, trajectory], {}),
        ("track", ka.track, [lift, trajectory], {"mass_error": 0.0, "kp": 400.0, "step": 0.001,
                                                 "sensor_noise": 0.0, "seed": 1}),
        ("render", ka.render, [lift, trajectory, str(tmp_path / "page.html")], {"frames": 2, "samples": 2000}),
        ("plan", ka.plan, [lift], {"seed": 1, "time_limit": 0.2, "threads": 1, "planner": "atlas-rrt"}),
        ("load_problem", ka.load_problem, ["problems/four_bar_lift.yaml"], {}),
        ("read_trajectory", ka.read_trajectory, [str(tmp_path / "missing.json")], {}),
        ("parse_model", ka.parse_model, ["name: x"], {}),
    ]


SETTINGS = ["action_time", "always_extend", "bidirectional", "clearance", "close_gap", "connect_bias",
            "effort_reserve", "goal_bias", "goal_tolerance", "margin", "max_nodes", "seed", "simulated_actions",
            "singularity_avoidance", "step", "threads", "time_limit", "start_q", "start_v", "goal_q", "goal_v"]


def run(call):
    try:
        result = call()
    except ALLOWED:
        return "raised"
    return result


def test_hostile_arguments_raise_the_modules_errors(inputs, tmp_path):
    lift, trajectory = inputs
    rng = random.Random(int(os.environ.get("KINOATLAS_FUZZ_SEED", "1")))
    outcomes = {"raised": 0, "returned": 0}
    table = calls(lift, trajectory, tmp_path)
    for _ in range(CALLS):
        name, function, args, kwargs = rng.choice(table)
        args, kwargs = list(args), dict(kwargs)
        positions = list(range(len(args))) + list(kwargs)
        for where in rng.sample(positions, rng.randint(1, min(2, len(positions)))):
            if isinstance(where, int):
                args[where] = hostile(rng, args[where])
            else:
                kwargs[where] = hostile(rng, kwargs[where])
        result = run(lambda: function(*args, **kwargs))
        if isinstance(result, str) and result == "raised":
            outcomes["raised"] += 1
            continue
        outcomes["returned"] += 1
        assert all_finite(result), f"{name}({args!r:.200}, {kwargs!r:.200}) returned {result!r:.200}"
    # The settings: a hostile value is refused when set or by validate(), and
    # a problem that validates still plans within its budget.
    settable = [s for s in SETTINGS if getattr(ka.Problem, s).fset is not None]
    assert len(settable) > 10, settable
    for _ in range(CALLS // 3):
        problem = ka.load_problem("problems/four_bar_lift.yaml")
        setting = rng.choice(settable)
        value = hostile(rng, getattr(problem, setting))
        if run(lambda: setattr(problem, setting, value)) == "raised" or run(problem.validate) == "raised":
            outcomes["raised"] += 1
            continue
        outcomes["returned"] += 1
        result = run(lambda: ka.plan(problem, time_limit=0.2))
        if not isinstance(result, str):
            assert result.status in ("solved", "limit reached", "no solution exists"), (setting, value, result.status)
            assert all(np.isfinite(a).all() for a in (result.trajectory.t, result.trajectory.q)), (setting, value)
    assert outcomes["raised"] > CALLS // 3 and outcomes["returned"] > CALLS // 10, outcomes
