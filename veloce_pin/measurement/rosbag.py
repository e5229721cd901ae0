"""ROS bags (ROS 2 sqlite3 ``.db3`` / MCAP, and ROS 1 ``.bag``) with ``sensor_msgs/JointState``.

Read with ``rosbags`` (pure Python, no ROS install): :func:`read_joint_state_bag` returns schema
columns for :class:`veloce_pin.measurement.logs.Log`:

* time ``t_s`` [s]: the message header stamp (sec + nanosec * 1e-9) when it is set, else the bag's
  receive time; re-based to start at 0 in integer nanoseconds before the conversion to float (a UNIX
  epoch in float seconds only resolves about 0.2 us), the first stamp goes in the meta as ``t0_unix_s``;
* ``position`` [rad] -> ``qK_rad``, ``velocity`` [rad/s] -> ``dqK_rad_s`` (when every message has
  one), ``effort`` [N m] -> ``tauK_Nm`` (required);
* joint order by NAME: ``joint_names`` (the URDF's joint names, when known) else the first message's
  order; a message missing one of these joints is an error naming it; extra joints (e.g. a gripper's
  fingers) are ignored.

The topic: ``topic`` when given, else the only ``JointState`` topic of the bag; several give one
line listing them (``--topic``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import numpy as np

from veloce_pin.exceptions import LogFormatError

__all__ = ["read_joint_state_bag", "JOINT_STATE_TYPES"]

JOINT_STATE_TYPES = ("sensor_msgs/msg/JointState", "sensor_msgs/JointState")


def _bag_path(path: Path) -> Path:
    """A bag folder, a ROS 1 ``.bag`` file, or a storage file (``.db3`` / ``.mcap``) inside a bag folder
    (its folder, the one with ``metadata.yaml``, is what rosbags opens); a lone storage file
    without metadata is opened as it is."""
    if path.is_file() and path.suffix in (".db3", ".mcap") and (path.parent / "metadata.yaml").is_file():
        return path.parent
    return path


def read_joint_state_bag(path: str | os.PathLike, topic: str | None = None,
                         joint_names: Sequence[str] | None = None) -> tuple[dict[str, np.ndarray], dict]:
    """Schema columns and meta of the JointState messages of a bag (module doc)."""
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:  # pragma: no cover - rosbags is a dependency
        raise LogFormatError(f"{path}: reading ROS bags needs the 'rosbags' package (pip install rosbags)") from None
    p = _bag_path(Path(path))
    try:
        reader = AnyReader([p], default_typestore=get_typestore(Stores.ROS2_HUMBLE))
        reader.open()
    except Exception as exc:  # rosbags raises its own error classes per storage
        msg = " ".join(str(exc).split())
        raise LogFormatError(f"{path}: cannot open as a ROS bag: {msg}") from None
    try:
        conns = [c for c in reader.connections if c.msgtype in JOINT_STATE_TYPES]
        topics = sorted({c.topic for c in conns})
        if not topics:
            found = sorted({f"{c.topic} ({c.msgtype})" for c in reader.connections})
            raise LogFormatError(f"{path}: no sensor_msgs/JointState topic in the bag (topics: {', '.join(found)})")
        if topic is None:
            if len(topics) > 1:
                raise LogFormatError(f"{path}: several JointState topics ({', '.join(topics)}); "
                                     "choose one with --topic")
            topic = topics[0]
        elif topic not in topics:
            raise LogFormatError(f"{path}: no JointState topic '{topic}' (JointState topics: {', '.join(topics)})")
        sel = [c for c in conns if c.topic == topic]
        stamps, pos, vel, eff = [], [], [], []
        order: list[str] | None = list(joint_names) if joint_names is not None else None
        has_vel = True
        for k, (conn, t_ns, raw) in enumerate(reader.messages(connections=sel)):
            msg = reader.deserialize(raw, conn.msgtype)
            names = list(msg.name)
            twice = sorted({nm for nm in names if names.count(nm) > 1})
            if twice:  # which of the two columns is the joint's? Neither can be told
                raise LogFormatError(f"{path}: message {k + 1} on {topic} names joint(s) {twice} twice "
                                     f"(it has {', '.join(names)})")
            if order is None:
                order = names
            where = {nm: i for i, nm in enumerate(names)}
            missing = [nm for nm in order if nm not in where]
            if missing:
                raise LogFormatError(f"{path}: message {k + 1} on {topic} lacks joint(s) {missing} "
                                     f"(it has {', '.join(names)})")
            idx = [where[nm] for nm in order]
            position, velocity, effort = (np.asarray(x, dtype=float) for x in (msg.position, msg.velocity, msg.effort))
            if position.size != len(names) or effort.size != len(names):
                raise LogFormatError(f"{path}: message {k + 1} on {topic} has {len(names)} names but "
                                     f"{position.size} positions and {effort.size} efforts (efforts are required)")
            if velocity.size not in (0, len(names)):  # none is allowed (then estimated from q), a partial set not
                raise LogFormatError(f"{path}: message {k + 1} on {topic} has {len(names)} names but "
                                     f"{velocity.size} velocities (all of them or none)")
            has_vel = has_vel and velocity.size == len(names)
            stamp = msg.header.stamp
            stamps.append(int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec) if (stamp.sec or stamp.nanosec)
                          else int(t_ns))
            pos.append(position[idx])
            eff.append(effort[idx])
            vel.append(velocity[idx] if has_vel else None)
    finally:
        reader.close()
    if len(stamps) < 2:
        raise LogFormatError(f"{path}: {len(stamps)} JointState message(s) on {topic}, need at least 2")
    t_ns = np.asarray(stamps, dtype=np.int64)
    cols: dict[str, np.ndarray] = {"t_s": (t_ns - t_ns[0]).astype(float) * 1e-9}
    groups = [("q{}_rad", np.vstack(pos)), ("tau{}_Nm", np.vstack(eff))]
    if has_vel:
        groups.append(("dq{}_rad_s", np.vstack(vel)))
    for fmt, a in groups:
        for j in range(a.shape[1]):
            cols[fmt.format(j + 1)] = a[:, j]
    meta = {"format": "ros-bag", "file": str(path), "topic": topic, "t0_unix_s": float(t_ns[0]) * 1e-9,
            "joint_names": list(order)}
    return cols, meta
