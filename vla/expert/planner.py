"""Task-space plans for the right hand: minimum-jerk segments between grasp-site poses.

A :class:`Segment` moves the grasp site (``right_grasp``, world frame, metres) from one :class:`Pose`
to another along a minimum-jerk profile (zero velocity and acceleration at both ends), slerps the hand
orientation with the same profile, and moves the finger closure (0 = open, 1 = the closed finger
targets) the same way. A :class:`Plan` is segments back to back from a start time (s).

:func:`pick_plan` and :func:`move_plan` write the plans of the two task kinds from FACTS' measured
recipe (via point beside the table edge, straight down from above the object, close, then lift and
hold, or lift, carry sideways, lower, open and retreat); :func:`regrasp_plan` is the retry: open, rise
above the object, come straight down again and close. The grasp check itself lives in
:mod:`vla.expert.grasp`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from vla.sim.rotations import quat_mul  # noqa: F401  (re-exported for the expert)


def min_jerk(s: float | np.ndarray) -> float | np.ndarray:
    """Minimum-jerk blend ``10 s^3 - 15 s^4 + 6 s^5`` of the phase ``s`` in [0, 1] (clipped)."""
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 + s * (-15.0 + 6.0 * s))


def min_jerk_velocity(s: float | np.ndarray) -> float | np.ndarray:
    """d/ds of :func:`min_jerk` (multiply by 1/duration for a time derivative); 0 at s = 0 and 1."""
    s = np.clip(s, 0.0, 1.0)
    return 30.0 * s**2 * (1.0 - s) ** 2


def yaw_quat(yaw: float) -> np.ndarray:
    """The wxyz quaternion of a rotation by ``yaw`` (rad) about the world z axis: the hand frame with z
    vertical (up), x (fingers) pointing ``yaw`` left of straight ahead."""
    return np.array([np.cos(yaw / 2.0), 0.0, 0.0, np.sin(yaw / 2.0)])


def slerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    """Spherical interpolation of unit wxyz quaternions (shortest arc), ``s`` in [0, 1]."""
    q0 = np.asarray(q0, dtype=np.float64)
    q1 = np.asarray(q1, dtype=np.float64)
    d = float(q0 @ q1)
    if d < 0.0:
        q1, d = -q1, -d
    if d > 0.9995:
        q = q0 + s * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = np.arccos(min(d, 1.0))
    return (np.sin((1.0 - s) * theta) * q0 + np.sin(s * theta) * q1) / np.sin(theta)


@dataclass(frozen=True)
class Pose:
    """A grasp-site pose: ``pos`` (3,) world frame (m) and ``wxyz`` unit quaternion (world frame)."""

    pos: np.ndarray
    wxyz: np.ndarray

    def moved(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> Pose:
        """This pose translated by (dx, dy, dz) metres in the world frame."""
        return Pose(self.pos + np.array([dx, dy, dz]), self.wxyz)

    def at(self, pos: Sequence[float]) -> Pose:
        """This orientation at ``pos`` (world, m)."""
        return Pose(np.asarray(pos, dtype=np.float64), self.wxyz)


@dataclass(frozen=True)
class Segment:
    """One minimum-jerk move of ``duration`` seconds from ``start`` to ``end`` with the finger closure
    going from ``grip_start`` to ``grip_end`` (0 open, 1 closed). ``name`` is the phase it reports."""

    name: str
    duration: float
    start: Pose
    end: Pose
    grip_start: float
    grip_end: float

    def __post_init__(self) -> None:
        if not self.duration > 0:
            raise ValueError(f"segment {self.name}: duration must be > 0 s, got {self.duration}")

    def sample(self, tau: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(position (m), wxyz, closure) ``tau`` seconds into the segment (clipped to [0, duration])."""
        s = float(min_jerk(tau / self.duration))
        pos = self.start.pos + s * (self.end.pos - self.start.pos)
        return (
            pos,
            slerp(self.start.wxyz, self.end.wxyz, s),
            self.grip_start + s * (self.grip_end - self.grip_start),
        )

    def velocity(self, tau: float) -> np.ndarray:
        """Linear velocity of the grasp site (m/s, world) ``tau`` seconds into the segment."""
        return float(min_jerk_velocity(tau / self.duration)) / self.duration * (self.end.pos - self.start.pos)


@dataclass
class Plan:
    """Segments executed back to back starting at ``t0`` (s, episode time)."""

    segments: list[Segment]
    t0: float = 0.0
    _ends: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.segments:
            raise ValueError("a plan needs at least one segment")
        self._ends = self.t0 + np.cumsum([s.duration for s in self.segments])

    @property
    def t_end(self) -> float:
        """Episode time (s) at which the last segment ends."""
        return float(self._ends[-1])

    def index(self, t: float) -> int:
        """Index of the segment active at episode time ``t`` (the last one after the end)."""
        return int(min(np.searchsorted(self._ends, t, side="right"), len(self.segments) - 1))

    def segment_start(self, i: int) -> float:
        """Episode time (s) at which segment ``i`` begins."""
        return self.t0 if i == 0 else float(self._ends[i - 1])

    def find(self, name: str) -> int:
        """Index of the first segment called ``name`` (ValueError if none)."""
        for i, s in enumerate(self.segments):
            if s.name == name:
                return i
        raise ValueError(f"plan has no segment {name!r}")

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, float, str]:
        """(position (m), wxyz, closure, phase name) at episode time ``t`` (held after the end)."""
        i = self.index(t)
        seg = self.segments[i]
        pos, wxyz, grip = seg.sample(t - self.segment_start(i))
        return pos, wxyz, grip, seg.name

    def finished(self, t: float) -> bool:
        return t >= self.t_end


@dataclass(frozen=True)
class GraspGeometry:
    """Where and how the hand takes one object, all in the world frame (m, rad).

    ``grasp``: the grasp-site pose at the object (object centre x/y plus the per-seed approach offset,
    table height plus the object's grasp height, hand z vertical at the object's yaw). ``hover``: the
    same pose high enough above the object for the hand to come straight down. ``via``: the via point
    beside the table edge (FACTS: a straight path trapped the hand under the table).
    """

    grasp: Pose
    hover: Pose
    via: Pose


def grasp_geometry(
    object_xy: np.ndarray,
    object_height: float,
    table_z: float,
    grasp_height: float,
    yaw: float,
    offset_xy: np.ndarray,
    *,
    via_x: float = 0.20,
    via_dy: float = -0.05,
    via_max_y: float = -0.12,
    via_height: float = 0.26,
    hover_clearance: float = 0.07,
    min_hover: float = 0.10,
    hover_height: float = 0.0,
) -> GraspGeometry:
    """The grasp, hover and via poses for an object standing at ``object_xy`` (world, m) of height
    ``object_height`` on a table whose top is at ``table_z``. The hover point is ``hover_clearance``
    above the object's top relative to the grasp height, at least ``min_hover`` above the grasp and at
    least ``hover_height`` above the table (the hand then travels to it above every object's top); the
    via point is at (``via_x``, min(grasp y + ``via_dy``, ``via_max_y``)), ``via_height`` above the table."""
    q = yaw_quat(yaw)
    xy = np.asarray(object_xy, dtype=np.float64) + np.asarray(offset_xy, dtype=np.float64)
    grasp = Pose(np.array([xy[0], xy[1], table_z + grasp_height]), q)
    rise = max(min_hover, object_height - grasp_height + hover_clearance, hover_height - grasp_height)
    hover = grasp.moved(dz=rise)
    via = Pose(np.array([via_x, min(xy[1] + via_dy, via_max_y), table_z + via_height]), q)
    return GraspGeometry(grasp=grasp, hover=hover, via=via)


@dataclass(frozen=True)
class Timing:
    """Segment durations (s). Picks: via, over, descend, close, lift, hold (10 s). Moves: via, over,
    descend, close, carry_lift, carry, lower, release, retreat, settle (14.3 s). Regrasp: reopen, rise,
    (over), descend, close."""

    via: float = 2.0
    over: float = 2.0
    descend: float = 1.5
    close: float = 1.0
    lift: float = 1.5
    hold: float = 2.0
    carry_lift: float = 1.5
    carry: float = 2.0
    lower: float = 1.0
    release: float = 0.8
    retreat: float = 2.0
    settle: float = 0.5
    reopen: float = 0.8
    rise: float = 1.2
    regrasp_over: float = 1.0

    def scaled(self, factors: dict[str, float]) -> Timing:
        """A copy with each named duration multiplied by its factor."""
        values = {k: getattr(self, k) * factors.get(k, 1.0) for k in self.__dataclass_fields__}
        return Timing(**values)


def approach_segments(start: Pose, geo: GraspGeometry, timing: Timing, *, via: bool = True) -> list[Segment]:
    """From ``start`` (open hand) through the via point (if ``via``) to above the object, straight
    down to the grasp pose, then close the fingers in place."""
    segs: list[Segment] = []
    cur = start
    if via:
        segs.append(Segment("via", timing.via, cur, geo.via, 0.0, 0.0))
        cur = geo.via
    segs.append(Segment("over", timing.over, cur, geo.hover, 0.0, 0.0))
    segs.append(Segment("descend", timing.descend, geo.hover, geo.grasp, 0.0, 0.0))
    segs.append(Segment("close", timing.close, geo.grasp, geo.grasp, 0.0, 1.0))
    return segs


def pick_plan(
    start: Pose, geo: GraspGeometry, timing: Timing, lift_height: float = 0.10, t0: float = 0.0
) -> Plan:
    """Pick: approach, close, lift ``lift_height`` (m) straight up, hold."""
    segs = approach_segments(start, geo, timing)
    segs += pick_tail(geo.grasp, timing, lift_height)
    return Plan(segs, t0)


def pick_tail(grasp: Pose, timing: Timing, lift_height: float = 0.10) -> list[Segment]:
    """The segments of a pick after the fingers have closed at ``grasp``: lift, hold."""
    top = grasp.moved(dz=lift_height)
    return [
        Segment("lift", timing.lift, grasp, top, 1.0, 1.0),
        Segment("hold", timing.hold, top, top, 1.0, 1.0),
    ]


def move_tail(
    grasp: Pose,
    timing: Timing,
    carry: Sequence[float],
    *,
    carry_height: float = 0.04,
    place_above: float = 0.003,
    retreat_height: float = 0.24,
    turn: float = 0.0,
) -> list[Segment]:
    """The segments of a move after the fingers have closed at ``grasp``: lift ``carry_height`` (m),
    carry by ``carry`` = (dx, dy) (m, world) while turning the hand by ``turn`` (rad) about the vertical
    through the grasp site (the object turns with it and stays upright), lower to ``place_above`` (m)
    above the grasp height, open, retreat straight up ``retreat_height`` (m), settle."""
    shift = np.array([float(carry[0]), float(carry[1]), 0.0])
    up = grasp.moved(dz=carry_height)
    turned = quat_mul(yaw_quat(turn), grasp.wxyz)
    over = Pose(up.pos + shift, turned)
    down = Pose(grasp.pos + shift + np.array([0.0, 0.0, place_above]), turned)
    away = down.moved(dz=retreat_height)
    return [
        Segment("carry_lift", timing.carry_lift, grasp, up, 1.0, 1.0),
        Segment("carry", timing.carry, up, over, 1.0, 1.0),
        Segment("lower", timing.lower, over, down, 1.0, 1.0),
        Segment("release", timing.release, down, down, 1.0, 0.0),
        Segment("retreat", timing.retreat, down, away, 0.0, 0.0),
        Segment("settle", timing.settle, away, away, 0.0, 0.0),
    ]


def move_plan(
    start: Pose, geo: GraspGeometry, timing: Timing, carry: Sequence[float], t0: float = 0.0, **kw
) -> Plan:
    """Move: approach, close, then :func:`move_tail` by ``carry`` (dx, dy) metres."""
    return Plan(approach_segments(start, geo, timing) + move_tail(geo.grasp, timing, carry, **kw), t0)


def regrasp_segments(current: Pose, grip: float, geo: GraspGeometry, timing: Timing) -> list[Segment]:
    """The retry: open the fingers in place (from closure ``grip``), rise straight up to the hover
    height, move over the object's (re-measured) hover pose, come straight down and close."""
    up = current.at([current.pos[0], current.pos[1], max(current.pos[2], geo.hover.pos[2])])
    segs = [
        Segment("reopen", timing.reopen, current, current, grip, 0.0),
        Segment("rise", timing.rise, current, up, 0.0, 0.0),
    ]
    segs += approach_segments(up, geo, timing.scaled({"over": timing.regrasp_over / timing.over}), via=False)
    return segs
