"""The Python module against the reference tasks, the command line and itself.

Run by ctest (python_tests) with PYTHONPATH at the build's python folder,
KINOATLAS_CLI the program and the source tree as the working directory.
"""
import math
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import kinoatlas as ka

LIFT = "problems/four_bar_lift.yaml"
THROW = "problems/five_bar_throw.yaml"


@pytest.fixture(scope="module")
def lift():
    return ka.load_problem(LIFT)


@pytest.fixture(scope="module")
def lift_plan(lift):
    return ka.plan(lift, seed=2)


def test_version_is_the_command_lines():
    out = subprocess.run([os.environ["KINOATLAS_CLI"], "--version"], capture_output=True, text=True, check=True)
    assert out.stdout == f"kinoatlas {ka.__version__}\n"
    assert ka.__version__.count(".") == 2


def total_energy(model, q, v):
    return ka.kinetic_energy(model, q, v) + ka.potential_energy(model, q)


def test_five_bar_reference_derived_checks():
    # docs/REFERENCE_TASKS.md, "The five-bar throw", "Derived checks"
    throw = ka.load_problem(THROW)
    m, zero = throw.model, np.zeros(5)
    assert np.linalg.norm(ka.closure(m, throw.start_q)) < 1e-8
    assert ka.singularity_function(m, throw.start_q) == pytest.approx(-0.567515, abs=1e-6)
    assert ka.singularity_function(m, throw.goal_q) == pytest.approx(-0.556599, abs=1e-6)
    assert total_energy(m, throw.start_q, zero) == pytest.approx(-40.136398, abs=1e-5)
    assert total_energy(m, throw.goal_q, throw.goal_v) == pytest.approx(112.399515, abs=1e-5)
    u = ka.inverse_dynamics(m, throw.start_q, zero, zero)
    np.testing.assert_allclose(u, [-4.573409, -2.694671], atol=1e-5)
    # ... and the robot stays at rest under them.
    assert np.linalg.norm(ka.forward_dynamics(m, throw.start_q, zero, u)) < 1e-9


def test_gough_stewart_reference_derived_checks():
    # docs/REFERENCE_TASKS.md, "The Gough-Stewart tilt": the problem's poses
    # (task space, with orientation) solved for the joints give the
    # reference's leg lengths, rates, s and energies.
    tilt = ka.load_problem("problems/gough_stewart_tilt.yaml")
    m = tilt.model
    legs = [m.coordinates.index(name) for name in m.actuated]
    assert m.actuated == ["l0", "l1", "l2", "l3", "l4", "l5"]
    np.testing.assert_allclose(tilt.start_q[legs], 0.755110839, atol=1e-9)
    np.testing.assert_allclose(tilt.goal_q[legs], [0.775740599, 0.911643054, 0.884614295, 0.839596223,
                                                    0.789805692, 0.887291892], atol=1e-9)
    np.testing.assert_allclose(tilt.goal_v[legs], [0.036935036, 0.333740763, 0.549036077, 0.201288582,
                                                    0.125902255, 0.123080080], atol=1e-9)
    assert ka.singularity_function(m, tilt.start_q) == pytest.approx(-1.561147, abs=1e-6)
    assert ka.singularity_function(m, tilt.goal_q) == pytest.approx(-0.925700, abs=1e-6)
    assert ka.kinetic_energy(m, tilt.goal_q, tilt.goal_v) == pytest.approx(1.000932, abs=1e-6)
    assert ka.potential_energy(m, tilt.goal_q) == pytest.approx(110.275508, abs=1e-6)
    # The holding forces keep the start at rest.
    zero = np.zeros(m.nq)
    np.testing.assert_allclose(ka.inverse_dynamics(m, tilt.start_q, zero, zero), 23.314633, atol=1e-6)


def test_four_bar_reference_derived_checks(lift):
    # docs/REFERENCE_TASKS.md, "The four-bar lift", "Derived checks"
    m, zero = lift.model, np.zeros(4)
    assert ka.singularity_function(m, lift.start_q) == pytest.approx(1.049333, abs=1e-6)
    assert ka.singularity_function(m, lift.goal_q) == pytest.approx(0.66, abs=1e-6)
    assert total_energy(m, lift.start_q, zero) == pytest.approx(-31.006839, abs=1e-5)
    assert total_energy(m, lift.goal_q, zero) == pytest.approx(20.593965, abs=1e-5)


def test_lift_plan_passes_check(lift, lift_plan):
    assert lift_plan.solved and lift_plan.status == "solved" and lift_plan.message == ""
    report = ka.check(lift, lift_plan.trajectory)
    assert report.passed, report.text
    assert report.failures == []
    assert report.max_resimulation_v <= report.tolerances.resimulation_v
    assert report.min_abs_det_samples >= lift.margin
    assert not report.det_sign_changes
    assert "check passed" in report.text
    stats = lift_plan.stats
    assert stats.seed == 2 and stats.nodes == stats.start_tree_nodes + stats.goal_tree_nodes
    # The goal tree grew on at most one turn per iteration, and added at most a node per turn.
    assert stats.goal_tree_nodes - 1 <= stats.goal_tree_extensions <= stats.iterations


def test_trajectory_arrays_have_numpy_shapes_and_dtypes(lift_plan):
    t = lift_plan.trajectory
    n = len(t)
    assert n > 10
    for name, shape in [("t", (n,)), ("q", (n, 4)), ("v", (n, 4)), ("u", (n, 1)), ("b", (n,))]:
        array = getattr(t, name)
        assert isinstance(array, np.ndarray) and array.dtype == np.float64 and array.shape == shape, name
        assert array.flags["C_CONTIGUOUS"]
    assert np.all(np.diff(t.t) >= 0) and t.t[0] == 0.0
    assert t.duration == pytest.approx(t.t[-1])
    # b = 1 / det(Phi_r) along the plan.
    dets = np.array([ka.singularity_function(ka.load_problem(LIFT).model, q) for q in t.q[::25]])
    np.testing.assert_allclose(t.b[::25] * dets, 1.0, atol=1e-9)


def test_plan_equals_the_command_lines(lift, tmp_path):
    out = tmp_path / "cli.json"
    subprocess.run([os.environ["KINOATLAS_CLI"], "plan", LIFT, "--seed", "4", "--out", str(out), "--quiet"],
                   check=True, capture_output=True)
    cli = ka.read_trajectory(str(out))
    mine = ka.plan(lift, seed=4)
    assert cli.success and cli.stats.seed == 4
    for name in ["t", "q", "v", "u", "b"]:
        np.testing.assert_array_equal(getattr(cli.trajectory, name), getattr(mine.trajectory, name))
    assert cli.stats.nodes == mine.stats.nodes


def test_save_and_read_round_trip(lift_plan, tmp_path):
    path = tmp_path / "plan.json"
    lift_plan.save(str(path))
    again = ka.read_trajectory(str(path))
    np.testing.assert_array_equal(again.trajectory.q, lift_plan.trajectory.q)
    assert again.stats.nodes == lift_plan.stats.nodes
    mine, back = lift_plan.trajectory.junction, again.trajectory.junction
    assert (mine is None) == (back is None)
    if mine is not None:
        assert (back.index, back.gap, back.gap_before) == (mine.index, mine.gap, mine.gap_before)


def test_results_are_typed_objects(lift_plan):
    stats = lift_plan.stats
    assert isinstance(stats, ka.PlannerStats) and "nodes" in repr(stats)
    assert isinstance(stats.nodes, int) and isinstance(stats.planning_time_s, float)
    assert stats.planning_time_s >= 0 and stats.charts > 0 and stats.iterations > 0
    assert all(isinstance(g, ka.GrowthPoint) and g.nodes <= stats.nodes for g in stats.growth)
    g = lift_plan.gap_closing
    junction = lift_plan.trajectory.junction
    if junction is not None:  # the gap closer ran and closed it
        assert isinstance(g, ka.GapClosing) and isinstance(junction, ka.Junction)
        assert g.attempted and g.closed and g.gap_after <= 1e-6 and junction.gap == pytest.approx(g.gap_after)
        assert junction.gap_before == pytest.approx(g.gap_before)
    with pytest.raises(AttributeError):
        stats.nodes = 3  # read-only, as the C++ result


def test_bad_input_raises_input_error_with_file_line_and_field(tmp_path):
    text = open(LIFT).read().replace("tolerance: ", "tolerance: -", 1)
    assert "tolerance: -" in text
    with pytest.raises(ka.InputError) as error:
        ka.parse_problem(text, "bad.yaml", base_directory="problems")
    assert error.value.file == "bad.yaml" and error.value.line > 0 and "tolerance" in error.value.field
    assert isinstance(error.value, ValueError)
    with pytest.raises(ka.InputError) as error:
        ka.load_problem(str(tmp_path / "missing.yaml"))
    with pytest.raises(ka.InputError) as error:  # not LIFT: a C string would end at the NUL
        ka.load_problem(LIFT + "\0junk")
    assert "NUL" in str(error.value)
    model = ka.load_problem(LIFT).model
    with pytest.raises(ka.InputError) as error:
        ka.forward_dynamics(model, np.zeros(3), np.zeros(4), np.zeros(1))
    assert error.value.field == "q"
    with pytest.raises(ka.InputError):
        ka.forward_dynamics(model, np.full(4, np.nan), np.zeros(4), np.zeros(1))
    with pytest.raises(ka.InputError) as error:
        ka.plan(ka.load_problem(LIFT), time_limit=-1.0)
    assert "time_limit" in error.value.field
    with pytest.raises(ka.InputError) as error:
        ka.plan(ka.load_problem(LIFT), threads=0)
    assert error.value.field == "planner.threads"


def test_threads_race_searches_to_one_plan():
    p = ka.load_problem("problems/pendulum_swing_up.yaml")
    assert [ka.search_count(p, threads=t) for t in (1, 2, 3, 4)] == [1, 1, 2, 2]
    with pytest.raises(ka.InputError) as error:
        ka.search_count(p, threads=65)
    assert error.value.field == "planner.threads"
    raced = ka.plan(p, seed=2, threads=4)  # two searches, each tree on a thread of its own
    again = ka.plan(p, seed=2, threads=4)
    assert raced.solved and raced.stats.threads == 4 and raced.stats.seed == 2
    assert raced.stats.search_seed != 2  # search 1 won
    assert np.array_equal(raced.trajectory.q, again.trajectory.q)
    # The winner's seed, planned alone on two threads, is the same plan.
    alone = ka.plan(p, seed=raced.stats.search_seed, threads=2)
    assert np.array_equal(raced.trajectory.q, alone.trajectory.q)
    assert ka.check(p, raced.trajectory).passed


def test_singular_dynamics_raise_numerical_error(lift):
    # q3 = 0 folds coupler and follower: det(Phi_r) = 1.1 sin(q3) = 0.
    with pytest.raises(ka.NumericalError):
        ka.inverse_dynamics(lift.model, np.zeros(4), np.zeros(4), np.zeros(4))


def test_settings_are_attributes(lift):
    p = ka.load_problem(LIFT)
    p.seed, p.time_limit, p.effort_reserve = 9, 5.0, 0.1
    assert (p.seed, p.time_limit, p.effort_reserve) == (9, 5.0, 0.1)
    assert p.margin == pytest.approx(lift.margin) and p.singularity_avoidance
    assert lift.seed != 9  # a copy, not the fixture
    assert p.simulated_actions == 1  # the default: the best-predicted candidate
    assert p.always_extend  # the default
    p.always_extend = False
    assert not p.always_extend
    p.simulated_actions = 65
    with pytest.raises(ka.InputError) as error:
        p.validate()
    assert error.value.field == "planner.simulated_actions"


@pytest.mark.parametrize("planner", ["atlas-rrt", "ompl-kpiece-ambient"])
def test_ctrl_c_stops_a_plan(planner):
    throw = ka.load_problem(THROW)
    throw.goal_tolerance = 1e-9  # the trees never meet: the search runs to its limit
    throw.goal_bias = throw.connect_bias = 0.0  # (steering towards the other tree would converge)
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            ka.plan(throw, seed=9, time_limit=60, planner=planner)
    except ka.InputError as error:  # a build without OMPL
        timer.cancel()
        assert planner != "atlas-rrt" and error.field == "planner"
        pytest.skip(str(error))
    assert time.monotonic() - start < 5.0


def test_ctrl_c_stops_a_long_read(tmp_path):
    # A file of 400,000 samples takes seconds to read; Ctrl-C early in the
    # read ends it long before it would have returned.
    path = tmp_path / "long.json"
    sample = '{"t": 0, "q": [0], "v": [0], "u": [0]}'
    path.write_text('{"format": "kinoatlas.trajectory.v1", "success": true, "model": "m", "coordinates": ["a"], '
                    '"actuated": ["a"], "samples": [' + ",".join([sample] * 400000) + "]}")
    start = time.monotonic()
    assert len(ka.read_trajectory(str(path)).trajectory) == 400000
    whole = time.monotonic() - start
    timer = threading.Timer(whole / 10, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        ka.read_trajectory(str(path))
    assert time.monotonic() - start < whole / 2


EXIT_DURING_PLAN = """
import sys, threading, time
import kinoatlas as ka
throw = ka.load_problem(sys.argv[1])
throw.goal_tolerance = 1e-9  # never met: the plan runs until stopped (no target
throw.goal_bias = throw.connect_bias = 0.0  # the other tree: steering would converge on it)
def plan():
    result = ka.plan(throw, seed=9, time_limit=60, threads=int(sys.argv[2]))
    sys.stdout.write(result.status + "\\n")  # one write: the exit may take the GIL between two
    sys.stdout.flush()
threading.Thread(target=plan, daemon=True).start()
time.sleep(float(sys.argv[3]))
print("exiting", flush=True)
"""


@pytest.mark.parametrize("threads", [1, 2])
def test_the_interpreter_exits_cleanly_while_a_daemon_thread_plans(threads):
    # At exit the running plan is stopped and awaited, so it never takes the
    # GIL of a finalising interpreter (that killed the process by SIGABRT):
    # it returns as cancelled. Its thread then says so, unless the
    # finalising interpreter takes the GIL first (a loaded machine) and the
    # daemon thread ends before its write.
    for delay in (0.2, 0.55, 0.9):
        start = time.monotonic()
        out = subprocess.run([sys.executable, "-c", EXIT_DURING_PLAN, THROW, str(threads), str(delay)],
                             capture_output=True, text=True, timeout=60)
        assert out.returncode == 0, out.stderr
        assert out.stdout in ("exiting\ncancelled\n", "exiting\n"), out.stdout
        assert "terminate" not in out.stderr and "Fatal" not in out.stderr, out.stderr
        assert time.monotonic() - start < 30.0  # not the plan's 60 s limit


def test_simulate_stays_on_the_manifold(lift):
    result = ka.simulate(lift.model, lift.start_q, lift.start_v, np.zeros(1), duration=0.5, step=0.01)
    assert result.completed and result.message == ""
    t = result.trajectory
    assert len(t) == 51 and t.t[-1] == pytest.approx(0.5)
    assert max(np.linalg.norm(ka.closure(lift.model, q)) for q in t.q) < 1e-9
    # Released from rest with u = 0 it starts to fall: its potential energy drops.
    assert ka.potential_energy(lift.model, t.q[-1]) < ka.potential_energy(lift.model, t.q[0])
    # A state off the loop closure is refused, as by `kinoatlas simulate`.
    with pytest.raises(ka.InputError) as error:
        ka.simulate(lift.model, lift.start_q + 0.3, lift.start_v, np.zeros(1))
    assert error.value.field == "q0"


def test_track_and_replay(lift, lift_plan):
    tracked = ka.track(lift, lift_plan.trajectory)  # on the exact model
    assert tracked.completed and tracked.engine == "kinoatlas"
    assert tracked.report.max_error < 1e-6
    assert len(tracked.executed) > len(lift_plan.trajectory)
    engines = ["kinoatlas"] + (["mujoco"] if ka.engine_available("mujoco") else [])
    for engine in engines:
        replayed = ka.replay(lift, lift_plan.trajectory, engine=engine)
        assert replayed.engine and replayed.report.steps > 0
    with pytest.raises(ka.InputError):
        ka.track(lift, lift_plan.trajectory, engine="no-such-engine")


def test_render_writes_a_page_and_a_strip(lift, lift_plan, tmp_path):
    page, strip = tmp_path / "lift.html", tmp_path / "lift.svg"
    ka.render(lift, lift_plan.trajectory, str(page), samples=2000)
    ka.render(lift, lift_plan.trajectory, str(strip), frames=4, samples=2000)
    assert "<html" in page.read_text() and '<span class="pass">passes' in page.read_text()
    # The strip is the command line's, byte for byte.
    lift_plan.save(str(tmp_path / "plan.json"))
    subprocess.run([os.environ["KINOATLAS_CLI"], "render", LIFT, str(tmp_path / "plan.json"), "--out",
                    str(tmp_path / "cli.svg"), "--frames", "4", "--samples", "2000"], check=True, capture_output=True)
    assert strip.read_text() == (tmp_path / "cli.svg").read_text()
    with pytest.raises(ka.InputError):
        ka.render(lift, lift_plan.trajectory, str(tmp_path / "lift.png"))
    # Another plan beside it, dashed; one of another model refused.
    other = ka.plan(lift, seed=3)
    ka.render(lift, lift_plan.trajectory, str(page), samples=2000, beside=other.trajectory)
    assert 'class="beside"' in page.read_text()
    pendulum = ka.load_problem("problems/pendulum_swing_up.yaml")
    with pytest.raises(ka.InputError, match="trajectory is for"):
        ka.render(lift, lift_plan.trajectory, str(page), samples=2000, beside=ka.plan(pendulum, seed=1).trajectory)


def test_render_of_the_delta_is_a_3d_page(tmp_path):
    delta = ka.load_problem("problems/delta_pick_place.yaml")
    fall = ka.simulate(delta.model, delta.start_q, delta.start_v, np.zeros(3), duration=0.1, step=0.01)
    page = tmp_path / "delta.html"
    ka.render(delta, fall.trajectory, str(page))
    text = page.read_text()
    assert 'id="scene3d"' in text and "OrbitControls" in text
