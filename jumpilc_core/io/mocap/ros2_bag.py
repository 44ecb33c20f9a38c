"""A robot log from a ROS 2 bag (``rosbags``: a bag folder with sqlite3 or MCAP storage, or one ``.mcap`` file).

Topics (names are options; the defaults are ``BAG_TOPICS``):

* ``joint_topic`` (``/joint_states``, ``sensor_msgs/msg/JointState``, required): ``header.stamp`` (the robot's
  clock), ``name`` (the 12 joints of :data:`jumpilc_core.model.robot.JOINT_NAMES`, any order; others are
  ignored), ``position`` (rad), ``velocity`` (rad/s), ``effort`` (the applied or estimated torque, N*m);
* ``command_topic`` (``/joint_commands``, ``sensor_msgs/msg/JointState``, optional): the commanded torque in
  ``effort`` (N*m), interpolated onto the joint states' stamps;
* ``foot_force_prefix`` (``/foot_force``, optional): ``<prefix>/<LEG>`` for each leg of
  :data:`jumpilc_core.model.robot.LEGS`, ``geometry_msgs/msg/WrenchStamped`` whose ``wrench.force.z`` is the
  foot's normal force (N), all four or none.

Time is the joint states' stamp less the first one (s): the first joint state is the command's start, as
the first row of a robot-log CSV (``meta["t0_ns"]`` keeps the stamp; ``meta["capture_id"]`` names the
recording, so that one bag is never used for two trials). Stamps must increase strictly. Every problem is
a :class:`BagError` naming the bag, the topic and the message number.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...model import robot
from .csvfile import CsvFormatError
from .robot_log import RobotLog

BAG_TOPICS = {"joint_topic": "/joint_states", "command_topic": "/joint_commands", "foot_force_prefix": "/foot_force"}
"""The topics a bag's robot log is read from, by default (module docstring)."""
JOINT_STATE = "sensor_msgs/msg/JointState"
WRENCH = "geometry_msgs/msg/WrenchStamped"


class BagError(CsvFormatError):
    """A ROS 2 bag that cannot be read as a robot log (message names the bag, the topic and the message)."""


def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def _stamp(msg) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def read_bag(path: str | Path, joint_topic: str = BAG_TOPICS["joint_topic"],
             command_topic: str | None = BAG_TOPICS["command_topic"],
             foot_force_prefix: str | None = BAG_TOPICS["foot_force_prefix"]) -> RobotLog:
    """Read a robot log from the ROS 2 bag at ``path`` (module docstring) into a :class:`RobotLog` (SI units)."""
    from rosbags.highlevel import AnyReader

    path = Path(path)
    if not path.exists():
        raise BagError(path, "no such bag (a bag folder or an .mcap file)")
    try:
        with AnyReader([path], default_typestore=_typestore()) as reader:
            conns = {c.topic: c for c in reader.connections}
            if joint_topic not in conns:
                raise BagError(path, f"no topic {joint_topic!r} (the joint states); topics: {', '.join(sorted(conns)) or 'none'}")
            for topic, want in [(joint_topic, JOINT_STATE)] + ([(command_topic, JOINT_STATE)] if command_topic in conns
                                                                 else []):
                if conns[topic].msgtype != want:
                    raise BagError(path, f"topic {topic!r} is {conns[topic].msgtype}, not {want}")
            js = _joint_series(path, reader, conns[joint_topic], "joint")
            cmd = _joint_series(path, reader, conns[command_topic], "command") if command_topic in conns else None
            ff = _foot_forces(path, reader, conns, foot_force_prefix)
    except BagError:
        raise
    except Exception as e:  # noqa: BLE001 - rosbags raises many kinds on a damaged bag; each named here
        raise BagError(path, f"not a readable ROS 2 bag ({type(e).__name__}: {e}): damaged, cut or another "
                             "format") from None
    stamps, q, qd, tau = js
    t = (stamps - stamps[0]) / 1e9
    tau_cmd = None
    if cmd is not None:
        tau_cmd = np.stack([np.interp(stamps, cmd[0], cmd[3][:, j]) for j in range(12)], axis=1)
    foot = None
    if ff is not None:
        foot = np.stack([np.interp(stamps, s, f) for s, f in ff], axis=1)
    return RobotLog(t=t, q=q, qd=qd, tau=tau, tau_cmd=tau_cmd, foot_force_z=foot, phase=None,
                    meta={"file": str(path), "format": "ROS 2 bag", "locator": f"{joint_topic} message",
                          "rows": int(len(t)), "has_tau_cmd": tau_cmd is not None, "has_foot_force": foot is not None,
                          "has_phase": False, "t0_ns": int(stamps[0]), "topics": {"joint": joint_topic,
                          "command": command_topic if cmd is not None else None,
                          "foot_force": foot_force_prefix if ff is not None else None},
                          "capture_id": f"ros2:{joint_topic}@{int(stamps[0])}"},
                    lines=np.arange(1, len(t) + 1))


def _joint_series(path: Path, reader, conn, what: str):
    """(stamps ns, q, qd, effort) (N,), (N, 12) x 3 of a JointState topic, in JOINT_NAMES order; checked."""
    stamps, rows = [], []
    for i, (c, _, raw) in enumerate(reader.messages(connections=[conn]), start=1):
        msg = reader.deserialize(raw, c.msgtype)
        names = list(msg.name)
        missing = [j for j in robot.JOINT_NAMES if j not in names]
        if missing:
            raise BagError(path, f"topic {conn.topic!r} message {i}: joints missing from 'name': "
                                 f"{', '.join(missing[:4])}{' ...' if len(missing) > 4 else ''}")
        idx = [names.index(j) for j in robot.JOINT_NAMES]
        fields = {}
        for f in ("position", "velocity", "effort"):
            a = np.asarray(getattr(msg, f), float)
            if what == "command" and f != "effort":
                fields[f] = np.zeros(12)
                continue
            if len(a) != len(names):
                raise BagError(path, f"topic {conn.topic!r} message {i}: {len(a)} values in {f!r} for {len(names)} "
                                     "names")
            v = a[idx]
            if not np.all(np.isfinite(v)):
                j = int(np.argmax(~np.isfinite(v)))
                raise BagError(path, f"topic {conn.topic!r} message {i}: {f}[{robot.JOINT_NAMES[j]}] is {v[j]!r}")
            fields[f] = v
        stamps.append(_stamp(msg))
        rows.append((fields["position"], fields["velocity"], fields["effort"]))
    if len(stamps) < 2:
        raise BagError(path, f"topic {conn.topic!r}: {len(stamps)} message(s); a robot log of a jump has hundreds")
    st = np.array(stamps, np.int64)
    bad = np.flatnonzero(np.diff(st) <= 0)
    if len(bad):
        i = int(bad[0]) + 1
        raise BagError(path, f"topic {conn.topic!r} message {i + 1}: stamp {st[i]} ns after {st[i - 1]} ns: the "
                             "stamps must increase strictly")
    q, qd, tau = (np.stack([r[m] for r in rows]) for m in range(3))
    return st, q, qd, tau


def _foot_forces(path: Path, reader, conns: dict, prefix: str | None):
    """[(stamps ns, force z N)] per leg from ``<prefix>/<LEG>`` WrenchStamped topics; None if there are none."""
    if prefix is None:
        return None
    topics = [f"{prefix}/{leg}" for leg in robot.LEGS]
    present = [t for t in topics if t in conns]
    if not present:
        return None
    if len(present) != len(topics):
        raise BagError(path, f"foot forces on {', '.join(present)} but not on "
                             f"{', '.join(t for t in topics if t not in conns)} (give all four or none)")
    out = []
    for t in topics:
        if conns[t].msgtype != WRENCH:
            raise BagError(path, f"topic {t!r} is {conns[t].msgtype}, not {WRENCH}")
        st, fz = [], []
        for i, (c, _, raw) in enumerate(reader.messages(connections=[conns[t]]), start=1):
            msg = reader.deserialize(raw, c.msgtype)
            v = float(msg.wrench.force.z)
            if not np.isfinite(v):
                raise BagError(path, f"topic {t!r} message {i}: wrench.force.z is {v!r}")
            st.append(_stamp(msg))
            fz.append(v)
        s = np.array(st, np.int64)
        if len(s) < 2 or np.any(np.diff(s) <= 0):
            raise BagError(path, f"topic {t!r}: {len(s)} messages whose stamps do not increase strictly")
        out.append((s, np.array(fz)))
    return out


def write_bag(path: str | Path, log: RobotLog, *, storage: str = "sqlite3", t0_ns: int = 1_767_261_600_000_000_000,
              joint_topic: str = BAG_TOPICS["joint_topic"], command_topic: str = BAG_TOPICS["command_topic"],
              foot_force_prefix: str = BAG_TOPICS["foot_force_prefix"]) -> Path:
    """Write ``log`` as a ROS 2 bag folder with rosbags' own writer (``storage`` "sqlite3" or "mcap"); its path.

    The layout :func:`read_bag` reads (module docstring): joint states, commanded torques if ``log`` has
    them, foot forces if it has them; stamps ``t0_ns`` + ``log.t``. The folder must not exist.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = _typestore()
    JointState, Header, Time = ts.types[JOINT_STATE], ts.types["std_msgs/msg/Header"], ts.types["builtin_interfaces/msg/Time"]
    Wrench, WrenchStamped, Vector3 = (ts.types[n] for n in ("geometry_msgs/msg/Wrench", WRENCH, "geometry_msgs/msg/Vector3"))
    plugin = {"sqlite3": StoragePlugin.SQLITE3, "mcap": StoragePlugin.MCAP}[storage]
    path = Path(path)
    names = list(robot.JOINT_NAMES)
    with Writer(path, version=9, storage_plugin=plugin) as w:
        cj = w.add_connection(joint_topic, JOINT_STATE, typestore=ts)
        cc = w.add_connection(command_topic, JOINT_STATE, typestore=ts) if log.tau_cmd is not None else None
        cf = [w.add_connection(f"{foot_force_prefix}/{leg}", WRENCH, typestore=ts) for leg in robot.LEGS] \
            if log.foot_force_z is not None else []
        for i, t in enumerate(np.asarray(log.t, float)):
            ns = int(t0_ns + round(t * 1e9))
            hdr = Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id="base")
            msg = JointState(header=hdr, name=names, position=np.ascontiguousarray(log.q[i], float),
                             velocity=np.ascontiguousarray(log.qd[i], float), effort=np.ascontiguousarray(log.tau[i], float))
            w.write(cj, ns, ts.serialize_cdr(msg, JOINT_STATE))
            if cc is not None:
                m = JointState(header=hdr, name=names, position=np.zeros(0), velocity=np.zeros(0),
                               effort=np.ascontiguousarray(log.tau_cmd[i], float))
                w.write(cc, ns, ts.serialize_cdr(m, JOINT_STATE))
            for leg, c in enumerate(cf):
                m = WrenchStamped(header=hdr, wrench=Wrench(force=Vector3(x=0.0, y=0.0, z=float(log.foot_force_z[i, leg])),
                                                            torque=Vector3(x=0.0, y=0.0, z=0.0)))
                w.write(c, ns, ts.serialize_cdr(m, WRENCH))
    return path
