"""Helpers shared by the bad-input tests (not a test module): a one-joint URDF and the one-line-error check."""
import warnings

from veloce_pin.cli import main

#: a one-link, one-revolute-joint robot (link 'arm', joint 'j1', 1 kg, 0.01 kg m^2 inertias)
ONE_JOINT_URDF = """<robot name="one">
  <link name="base"/>
  <link name="arm"><inertial><mass value="1"/><origin xyz="0.1 0 0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>
"""


def fails(capture, *args) -> str:
    """Run the CLI with Python warnings as errors; assert exit 2 and exactly one stderr line, no internal error;
    return that line. ``capture``: pytest's ``capsys``, or ``capfd`` to see file descriptor 2 too (urdfdom writes
    there, around ``sys.stderr``)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rc = main([str(a) for a in args])
    err = capture.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2 and len(lines) == 1 and "internal error" not in err, err
    return lines[0]
