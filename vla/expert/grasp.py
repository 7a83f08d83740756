"""The grasp state machine: close, check the grasp early in the lift, retry once, or give up.

States (:class:`GraspState`): ``approach`` (hand open, on its way), ``closing`` (fingers closing on
the object), ``checking`` (the first part of the lift, before the check), ``secured`` (check passed:
the rest of the plan runs), ``failed`` (the retry failed too: the expert gives up). A check passes when
the thumb and at least one of the index and middle fingers touch the object and the object has risen
at least ``min_rise_ratio`` of what the grasp site rose since the lift began. A failed first check
triggers one retry (re-open, rise, come straight down over the re-measured object, close, lift).

Heights are world z (m) of the object body and of the grasp site, read from the simulator's ``MjData``.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum

import mujoco
import numpy as np

from vla.errors import ConfigError
from vla.sim.robots import subtree_mask


class GraspState(StrEnum):
    APPROACH = "approach"
    CLOSING = "closing"
    CHECKING = "checking"
    SECURED = "secured"
    FAILED = "failed"


@dataclass
class GraspCheckConfig:
    """When and how a grasp is judged.

    check_fraction: the check happens this fraction of the way through the first lift segment (s/s).
    min_rise_ratio: object rise / grasp-site rise since the lift began must be at least this.
    min_hand_rise (m): the check waits until the grasp site has risen at least this much.
    retries: how many re-grasps after a failed check (FACTS-style recipe: one).
    """

    check_fraction: float = 0.6
    min_rise_ratio: float = 0.5
    min_hand_rise: float = 0.01
    retries: int = 1

    def __post_init__(self) -> None:
        if not 0 < self.check_fraction <= 1:
            raise ConfigError(f"expert.grasp.check_fraction must be in (0, 1], got {self.check_fraction}")
        if not 0 < self.min_rise_ratio <= 1.5:
            raise ConfigError(f"expert.grasp.min_rise_ratio must be in (0, 1.5], got {self.min_rise_ratio}")
        if not 0 <= self.min_hand_rise < 0.1:
            raise ConfigError(f"expert.grasp.min_hand_rise must be in [0, 0.1) m, got {self.min_hand_rise}")
        if not 0 <= int(self.retries) <= 3:
            raise ConfigError(f"expert.grasp.retries must be in 0..3, got {self.retries}")


FINGER_GROUPS = ("thumb", "index", "middle", "palm")


def hand_geom_groups(model: mujoco.MjModel, hand_root: str = "right_wrist_yaw_link") -> dict[int, str]:
    """Map each colliding geom of the hand (``hand_root`` and its descendants) to its finger group:
    ``thumb``, ``index``, ``middle`` (by body name) or ``palm`` (everything else on the hand)."""
    on_hand = subtree_mask(model, [hand_root])
    out: dict[int, str] = {}
    for g in range(model.ngeom):
        b = int(model.geom_bodyid[g])
        if not on_hand[b] or not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or ""
        out[g] = next((f for f in FINGER_GROUPS[:3] if f in name), "palm")
    return out


def touching_groups(data: mujoco.MjData, hand_groups: dict[int, str], object_geom: int) -> set[str]:
    """Finger groups with at least one active contact against ``object_geom`` this step."""
    found: set[str] = set()
    for i in range(data.ncon):
        c = data.contact[i]
        g1, g2 = int(c.geom1), int(c.geom2)
        if g1 == object_geom and g2 in hand_groups:
            found.add(hand_groups[g2])
        elif g2 == object_geom and g1 in hand_groups:
            found.add(hand_groups[g1])
    return found


@dataclass
class GraspCheck:
    """The outcome of one check: ``ok``, the finger groups touching, object and hand rise (m), reason."""

    ok: bool
    touching: tuple[str, ...]
    object_rise: float
    hand_rise: float
    reason: str


class GraspMachine:
    """Tracks one object's grasp. The policy calls :meth:`begin_lift` when the first lift segment
    starts, :meth:`due` each tick during it and :meth:`check` when due; :meth:`on_failed_check` says
    whether to retry (and counts the attempt) or give up."""

    def __init__(
        self, model: mujoco.MjModel, object_geom: int, object_body: int, cfg: GraspCheckConfig
    ) -> None:
        self.cfg = cfg
        self.hand_groups = hand_geom_groups(model)
        self.object_geom = int(object_geom)
        self.object_body = int(object_body)
        self.state = GraspState.APPROACH
        self.attempts = 0
        self.retries_used = 0
        self.checks: list[GraspCheck] = []
        self._lift_start: tuple[float, float] | None = None

    def touching(self, data: mujoco.MjData) -> set[str]:
        return touching_groups(data, self.hand_groups, self.object_geom)

    def begin_close(self) -> None:
        self.state = GraspState.CLOSING
        self.attempts += 1

    def begin_lift(self, data: mujoco.MjData, hand_z: float) -> None:
        """Record the object's and the grasp site's heights (world z, m) as the lift begins."""
        self.state = GraspState.CHECKING
        self._lift_start = (float(data.xpos[self.object_body, 2]), float(hand_z))

    def due(self, fraction: float, hand_z: float) -> bool:
        """Whether the check should run now: ``fraction`` of the lift segment elapsed (s/s)."""
        if self.state != GraspState.CHECKING or self._lift_start is None:
            return False
        return fraction >= self.cfg.check_fraction and hand_z - self._lift_start[1] >= self.cfg.min_hand_rise

    def check(self, data: mujoco.MjData, hand_z: float) -> GraspCheck:
        """Judge the grasp now; a pass moves the machine to ``secured``."""
        assert self._lift_start is not None
        obj_rise = float(data.xpos[self.object_body, 2]) - self._lift_start[0]
        hand_rise = float(hand_z) - self._lift_start[1]
        touch = self.touching(data)
        fingers_ok = "thumb" in touch and bool(touch & {"index", "middle"})
        rise_ok = obj_rise >= self.cfg.min_rise_ratio * max(hand_rise, 1e-6)
        reason = "ok"
        if not fingers_ok:
            reason = f"fingers not on the object (touching: {sorted(touch) or 'none'})"
        elif not rise_ok:
            reason = f"object rose {obj_rise * 1000:.0f} mm of the hand's {hand_rise * 1000:.0f} mm"
        result = GraspCheck(fingers_ok and rise_ok, tuple(sorted(touch)), obj_rise, hand_rise, reason)
        self.checks.append(result)
        if result.ok:
            self.state = GraspState.SECURED
        return result

    def on_failed_check(self) -> bool:
        """After a failed check: True = retry (re-open, re-approach), False = give up (``failed``)."""
        if self.retries_used < self.cfg.retries:
            self.retries_used += 1
            self.state = GraspState.APPROACH
            self._lift_start = None
            return True
        self.state = GraspState.FAILED
        return False

    @property
    def lift_heights(self) -> np.ndarray | None:
        return None if self._lift_start is None else np.asarray(self._lift_start)
