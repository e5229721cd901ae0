"""The 3-D drawing (veloce_pin.robot.drawing) and ``veloce-pin draw``: file written, something drawn, the
drawn points are the model's (independent check against kinematics.py), bad poses give clear errors."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.colors as mcolors  # noqa: E402
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from veloce_pin.cli import main  # noqa: E402
from veloce_pin.exceptions import UnreachablePoseError  # noqa: E402
from veloce_pin.robot import closed_chain as cc  # noqa: E402
from veloce_pin.robot import drawing  # noqa: E402
from veloce_pin.robot import kinematics as kin  # noqa: E402

POSE = [0.08, -0.05, -0.5, 0.6]


@pytest.fixture(scope="module")
def robot(params):
    return cc.load_robot(params)


def _pixels_near(img, colour, tol=0.12):
    rgb = np.array(mcolors.to_rgb(colour))
    return int(np.sum(np.all(np.abs(img[..., :3] - rgb) < tol, axis=-1)))


def test_geometry_is_the_model(params, robot):
    """Points read from the Pinocchio frames equal the closed-form kinematics of kinematics.py."""
    g = drawing.robot_geometry(robot, POSE)
    X = np.array(POSE)
    q = kin.inverse_kinematics(params, X)
    E = kin.elbow_points(params, q)
    P = kin.attachment_points(params, X)
    u, t, B = kin.chain_frames(params)
    np.testing.assert_allclose(g["rear_arms"][:, 0], B, atol=1e-12)
    np.testing.assert_allclose(g["rear_arms"][:, 1], E, atol=1e-12)
    np.testing.assert_allclose(g["lower_edges"].mean(axis=1), P, atol=1e-10)
    # both rods of every parallelogram have the forearm length and are parallel
    d = g["rods"][:, :, 1] - g["rods"][:, :, 0]
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), params.geometry.forearm_length_m, atol=1e-10)
    np.testing.assert_allclose(d[:, 0], d[:, 1], atol=1e-10)
    # actuator segments are along t_i, centred at B_i
    seg = g["actuator_axes"][:, 1] - g["actuator_axes"][:, 0]
    np.testing.assert_allclose(np.cross(seg, t), 0.0, atol=1e-12)
    np.testing.assert_allclose(g["actuator_axes"].mean(axis=1), B, atol=1e-12)
    # base circle radius = R; upper half at (x, y, z); lower half screw offset -e0 + k alpha
    np.testing.assert_allclose(np.linalg.norm(g["base_circle"][:, :2], axis=1), params.geometry.base_radius_m,
                               atol=1e-12)
    np.testing.assert_allclose(g["frames"]["plate_upper"], X[:3], atol=1e-12)
    dz = -params.geometry.plate_half_offset_m + params.screw_k_m_rad * X[3]
    np.testing.assert_allclose(g["frames"]["plate_lower"], X[:3] + [0, 0, dz], atol=1e-12)
    assert g["lower_half_chains"] == tuple(i + 1 for i in range(4) if params.lower_half_mask[i])
    assert len(g["plate_upper"]) == 4 and len(g["plate_lower"]) == 4
    # tool point lies below the lower half on the plate axis
    tp = g["tool_point"]
    np.testing.assert_allclose(tp[:2], X[:2], atol=1e-12)
    assert tp[2] < g["frames"]["plate_lower"][2]


def test_png_written_and_something_drawn(tmp_path, params):
    out = tmp_path / "sub" / "robot.png"
    assert drawing.save_drawing(out, POSE, params=params, frames=True) == os.fspath(out)
    assert out.stat().st_size > 10_000
    img = mpimg.imread(out)
    assert img.shape[0] >= 400 and img.shape[1] >= 500
    non_white = np.mean(np.any(img[..., :3] < 0.9, axis=-1))
    assert 0.02 < non_white < 0.6, non_white
    # every part is drawn in its colour: rear arms, both plate halves, tool, actuators
    for colour, n_min in ((drawing.ARM_COLOUR, 200), (drawing.UPPER_COLOUR, 30), (drawing.LOWER_COLOUR, 30),
                          (drawing.TOOL_COLOUR, 20), (drawing.ACTUATOR_COLOUR, 100)):
        assert _pixels_near(img, colour) >= n_min, colour
    assert not [f for f in os.listdir(out.parent) if f != "robot.png"]  # no temporary left behind


def test_pose_changes_the_picture_and_frames_add_labels(tmp_path, params, robot):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    drawing.save_drawing(a, None, params=params)
    drawing.save_drawing(b, POSE, params=params)
    ia, ib = mpimg.imread(a), mpimg.imread(b)
    assert ia.shape == ib.shape
    assert np.mean(np.any(np.abs(ia - ib) > 0.1, axis=-1)) > 0.005
    fig, ax, _ = drawing.draw_robot(POSE, robot=robot, frames=True)
    names = {t.get_text().strip() for t in ax.texts}
    assert set(drawing.KEY_FRAMES) <= names
    fig2, ax2, _ = drawing.draw_robot(POSE, robot=robot, frames=False, focus="plate")
    assert not ax2.texts
    lo, hi = ax2.get_xlim()
    assert hi - lo < 0.5 * (ax.get_xlim()[1] - ax.get_xlim()[0])  # zoomed on the plate
    assert type(fig).__name__ == "Figure" and fig.canvas.manager is None  # not registered with pyplot


def test_unreachable_pose_clear_error_nothing_written(tmp_path, params):
    out = tmp_path / "bad.png"
    with pytest.raises(UnreachablePoseError, match="chain"):
        drawing.save_drawing(out, [2.0, 0.0, -0.5, 0.0], params=params)
    assert not out.exists() and not list(tmp_path.iterdir())
    with pytest.raises(UnreachablePoseError, match="4 numbers"):
        drawing.save_drawing(out, [0.0, 0.0, -0.5], params=params)
    with pytest.raises(UnreachablePoseError, match="NaN"):
        drawing.save_drawing(out, [0.0, np.nan, -0.5, 0.0], params=params)


def test_cli(tmp_path, capsys):
    out = tmp_path / "cli.png"
    assert main(["draw", "--pose", "0.05", "0", "-0.5", "0.3", "--out", str(out), "--frames"]) == 0
    assert out.stat().st_size > 10_000
    assert main(["draw", "--out", str(tmp_path / "home.png")]) == 0
    capsys.readouterr()
    bad = tmp_path / "bad.png"
    assert main(["draw", "--pose", "2", "0", "-0.5", "0", "--out", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "unreachable" in err and "chain 1" in err and "Traceback" not in err
    assert not bad.exists()
    assert main(["draw", "--out", str(tmp_path / "x.jpg")]) == 2
    assert "PNG" in capsys.readouterr().err
