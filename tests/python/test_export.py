"""Set-points for a drive (docs/EXPORT.md): `kinoatlas export`'s files, as
ROS's trajectory_msgs/JointTrajectory (Debian's python3-trajectory-msgs)
builds and serialises them, and `Trajectory.resample` against them.

Run by ctest (python_tests) with KINOATLAS_CLI the program and the source
tree as the working directory.
"""
import csv
import io
import json
import os
import subprocess

import numpy as np
import pytest
import yaml

import kinoatlas as ka

genpy = pytest.importorskip("genpy")
trajectory_msgs = pytest.importorskip("trajectory_msgs.msg")

LIFT = "problems/four_bar_lift.yaml"


@pytest.fixture(scope="module")
def lift_export(tmp_path_factory):
    """The lift's plan and its set-points at 200 Hz in the three formats."""
    folder = tmp_path_factory.mktemp("export")
    problem = ka.load_problem(LIFT)
    plan_file = folder / "plan.json"
    subprocess.run([os.environ["KINOATLAS_CLI"], "plan", LIFT, "--seed", "2", "--out", str(plan_file)],
                   check=True, capture_output=True)
    files = {}
    for ext in ("csv", "yaml", "json"):
        files[ext] = folder / f"points.{ext}"
        subprocess.run([os.environ["KINOATLAS_CLI"], "export", LIFT, str(plan_file), "--rate", "200",
                        "--out", str(files[ext])], check=True, capture_output=True)
    return problem, ka.read_trajectory(str(plan_file)).trajectory, files


def joint_trajectory(document):
    """The message built from a document, field by field, with its types checked."""
    header = document["header"]
    message = trajectory_msgs.JointTrajectory()
    message.header.seq = header["seq"]
    message.header.stamp = genpy.Time(header["stamp"]["secs"], header["stamp"]["nsecs"])
    message.header.frame_id = header["frame_id"]
    message.joint_names = document["joint_names"]
    for point in document["points"]:
        message.points.append(trajectory_msgs.JointTrajectoryPoint(
            positions=point["positions"], velocities=point["velocities"],
            accelerations=point["accelerations"], effort=point["effort"],
            time_from_start=genpy.Duration(point["time_from_start"]["secs"],
                                           point["time_from_start"]["nsecs"])))
    message._check_types()
    return message


@pytest.mark.parametrize("ext,load", [("yaml", yaml.safe_load), ("json", json.loads)])
def test_documents_are_joint_trajectory_messages(lift_export, ext, load):
    problem, plan, files = lift_export
    document = load(files[ext].read_text())
    assert set(document) == {"header", "joint_names", "points"}
    for point in document["points"]:
        assert set(point) == set(trajectory_msgs.JointTrajectoryPoint.__slots__)
        assert all(isinstance(x, float) for key in ("positions", "velocities", "accelerations", "effort")
                   for x in point[key])
    message = joint_trajectory(document)
    assert message.joint_names == list(problem.model.actuated)
    buffer = io.BytesIO()
    message.serialize(buffer)  # the wire format: every field of its declared type
    again = trajectory_msgs.JointTrajectory().deserialize(buffer.getvalue())
    assert list(again.points[-1].positions) == message.points[-1].positions
    times = [p.time_from_start.to_sec() for p in message.points]
    np.testing.assert_allclose(times, np.arange(len(times)) / 200.0, atol=1e-9)
    assert times[-1] <= plan.duration + 1e-9 < times[-1] + 1 / 200.0


def test_resample_gives_the_csv_columns(lift_export):
    problem, plan, files = lift_export
    points = plan.resample(200.0, problem.model)
    assert isinstance(points, ka.SetPoints) and len(points) == points.t.shape[0]
    with open(files["csv"], newline="") as f:
        rows = list(csv.reader(f))
    header, values = rows[0], np.array(rows[1:], dtype=float)
    assert header[0] == "t"
    np.testing.assert_array_equal(values[:, 0], points.t)
    for a, joint in enumerate(points.joints):
        for column in ("position", "velocity", "acceleration", "effort"):
            np.testing.assert_array_equal(values[:, header.index(f"{joint}_{column}")],
                                          getattr(points, column)[:, a])
    # The feed-forward effort is the plan's action over periods without a
    # switch, and between two actions over the others.
    start = np.searchsorted(plan.t - plan.t[0], points.t + 1e-9, side="right") - 1
    stop = np.searchsorted(plan.t - plan.t[0], points.t + 1 / points.rate - 1e-9, side="right") - 1
    start, stop = np.minimum(start, len(plan) - 2), np.minimum(stop, len(plan) - 2)
    actions = [plan.u[i:j + 1] for i, j in zip(start, stop)]  # the actions each period holds
    steady = np.array([np.all(a == a[0]) for a in actions])
    assert steady.sum() > 0.8 * len(points)
    np.testing.assert_allclose(points.effort[steady], plan.u[start[steady]], atol=1e-6)
    for effort, held in zip(points.effort, actions):
        assert np.all((held.min(axis=0) - 1e-6 <= effort) & (effort <= held.max(axis=0) + 1e-6))


def test_write_set_points_and_bad_rates(lift_export, tmp_path):
    problem, plan, files = lift_export
    points = plan.resample(200.0, problem.model)
    ka.write_set_points(points, str(tmp_path / "p.yaml"))
    assert (tmp_path / "p.yaml").read_text() == files["yaml"].read_text()
    with pytest.raises(ka.InputError) as error:
        plan.resample(0.0, problem.model)
    assert error.value.field == "rate"
    with pytest.raises(ka.InputError):
        ka.write_set_points(points, str(tmp_path / "p.txt"))
