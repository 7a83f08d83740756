"""``G1TableEnv``: the one environment every stage uses (collect, eval, grpo, render, benchmarks).

Action: 31 absolute joint position targets (rad, order ``vla.sim.robots.UPPER_BODY_JOINTS``), clipped
to the joint limits, held for one control step of ``sim.substeps`` physics steps (default 16 x 1/480 s
= 1/30 s). Observation: ``{OBS_HEAD, OBS_WRIST: uint8 (H, W, 3) RGB, OBS_STATE: float32 (31,) joint
positions (rad), TASK: instruction str, TIMESTAMP: float32 episode time (s, control steps x control_dt)}``;
image keys are absent for cameras that are off.

Frames: world frame (origin on the floor under the pelvis, x forward, y left, z up); with the fixed
pelvis it is also the robot frame.
"""

from __future__ import annotations

import math

import numpy as np

from vla.errors import ConfigError
from vla.keys import OBS_HEAD, OBS_STATE, OBS_WRIST, TASK, TIMESTAMP
from vla.sim import objects as obj
from vla.sim import randomization
from vla.sim.balance import make_rig
from vla.sim.config import ConditionConfig, RobotConfig, SimConfig, TaskConfig
from vla.sim.robots import (
    GRASP_SITE,
    RIGHT_HAND_ROOT_BODY,
    RIGHT_PALM_SITE,
    JointIndex,
    RobotRig,
)
from vla.sim.scene import build_model
from vla.sim.tasks import TaskMonitor, expand_tasks

CAMERA_KEYS = {"head": OBS_HEAD, "wrist": OBS_WRIST}


class G1TableEnv:
    """The G1 at the table with the red cup, blue box and green bottle.

    ``render=False`` (or ``sim.cameras=[]``) skips the renderer entirely (physics only). The model is
    compiled once; :meth:`reset` re-randomizes it in place from the seed and may switch the task.
    A ``kind: multi`` task (``task=all``) resets into ``tasks[seed % n]`` unless ``reset`` is given a task.
    """

    def __init__(
        self,
        sim: SimConfig | None = None,
        robot: RobotConfig | None = None,
        task: TaskConfig | None = None,
        condition: ConditionConfig | None = None,
        *,
        render: bool = True,
    ) -> None:
        import mujoco

        self.sim = sim or SimConfig()
        self.robot_cfg = robot or RobotConfig()
        self.condition = condition or ConditionConfig()
        self._task_cfg = task or TaskConfig()
        self._tasks = expand_tasks(self._task_cfg)
        self._task = self._tasks[0]
        self._model, self.scene_info = build_model(self.sim, self.robot_cfg)
        self._data = mujoco.MjData(self._model)
        self.rig: RobotRig = make_rig(self.robot_cfg, self._model, self.sim.timestep * self.sim.substeps)
        self.monitor = TaskMonitor(self._model)
        self._defaults = randomization.ModelDefaults.capture(self._model)
        self.cameras = list(self.sim.cameras) if render else []
        self.renderer = None
        if self.cameras:
            from vla.sim.renderer import Renderer

            self.renderer = Renderer(self._model, self.sim.image_size, self.cameras, self.sim.render_quality)
        self._instruction_override: str | None = None
        self._steps = 0
        self._seed: int | None = None
        self._done = False
        self.randomization: dict = {}
        self._ids = {
            "hand": mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_BODY, RIGHT_HAND_ROOT_BODY),
            "grasp": mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, GRASP_SITE),
            "palm": mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, RIGHT_PALM_SITE),
        }
        self._obj_body = {
            o.name: mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_BODY, o.name) for o in obj.OBJECTS
        }

    # ------------------------------------------------------------------------------------------------
    # properties

    @property
    def model(self):
        """The compiled ``mujoco.MjModel`` (fields randomized in place on reset)."""
        return self._model

    @property
    def data(self):
        """The ``mujoco.MjData``."""
        return self._data

    @property
    def control_dt(self) -> float:
        """Seconds per control step (``timestep * substeps``)."""
        return self.sim.timestep * self.sim.substeps

    @property
    def fps(self) -> float:
        """Control steps per second."""
        return 1.0 / self.control_dt

    @property
    def task(self) -> TaskConfig:
        """The current single task (for a multi-task config: the one chosen at the last reset)."""
        return self._task

    @property
    def tasks(self) -> list[TaskConfig]:
        """The single tasks this env's task config stands for."""
        return list(self._tasks)

    @property
    def max_steps(self) -> int:
        """Control steps before truncation (``ceil(task.max_seconds / control_dt)``)."""
        return int(math.ceil(self._task.max_seconds / self.control_dt - 1e-9))

    @property
    def instruction(self) -> str:
        """The instruction given to the policy: the override if set, else the task's canonical one."""
        return self._instruction_override or self._task.instruction

    @instruction.setter
    def instruction(self, text: str | None) -> None:
        """Override the instruction (e.g. with a paraphrase) until set back to None; survives resets."""
        if text is not None and not str(text).strip():
            raise ConfigError("instruction override must not be empty")
        self._instruction_override = None if text is None else str(text)

    @property
    def steps(self) -> int:
        """Control steps taken since the last reset."""
        return self._steps

    @property
    def seed(self) -> int | None:
        return self._seed

    @property
    def upper_index(self) -> JointIndex:
        """qpos/dof/actuator indices and ranges of the 31 upper-body joints."""
        return self.rig.upper

    @property
    def joint_low(self) -> np.ndarray:
        """Lower limits (rad) of the 31 action joints."""
        return self.rig.ctrl_low.copy()

    @property
    def joint_high(self) -> np.ndarray:
        """Upper limits (rad) of the 31 action joints."""
        return self.rig.ctrl_high.copy()

    @property
    def home_posture(self) -> np.ndarray:
        """The 31 joint positions (rad) the robot starts each episode in."""
        return self.rig.home.copy()

    # names the expert needs
    table_height: float = obj.TABLE_TOP_Z
    """Table-top height (m, world z)."""
    hand_body: str = RIGHT_HAND_ROOT_BODY
    """The right hand's root body (palm geometry); it and its children are "the hand"."""
    grasp_site: str = GRASP_SITE
    """Site between the right fingers, at (0.13, 0.045, 0) in ``right_wrist_yaw_link``."""
    palm_site: str = RIGHT_PALM_SITE
    object_names: tuple[str, ...] = tuple(o.name for o in obj.OBJECTS)

    # ------------------------------------------------------------------------------------------------
    # helpers for the expert

    def object_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (m, (3,)) and orientation quaternion (w, x, y, z) of object ``name``."""
        b = self._obj_body[name]
        return self._data.xpos[b].copy(), self._data.xquat[b].copy()

    def object_geometry(self, name: str) -> obj.ObjectSpec:
        """Shape, size (m), mass (kg) and nominal colour of object ``name``."""
        return obj.OBJECT_BY_NAME[name]

    def object_start(self, name: str) -> np.ndarray:
        """World (x, y) (m) where object ``name`` started this episode."""
        return np.asarray(self.randomization["objects"][name]["xy"], dtype=np.float64)

    def site_pose(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position (m) and rotation matrix (3, 3) of a site."""
        import mujoco

        s = mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_SITE, name)
        if s < 0:
            raise KeyError(f"no site {name!r}")
        return self._data.site_xpos[s].copy(), self._data.site_xmat[s].reshape(3, 3).copy()

    def state(self) -> np.ndarray:
        """The 31 upper-body joint positions (rad), float32."""
        return self._data.qpos[self.rig.upper.qpos].astype(np.float32)

    def clip_action(self, action: np.ndarray) -> np.ndarray:
        """``action`` clipped to the 31 joints' limits (rad)."""
        return self.rig.clip(np.asarray(action, dtype=np.float64))

    # ------------------------------------------------------------------------------------------------
    # episode

    def reset(self, seed: int, task: TaskConfig | None = None, render: bool = True) -> dict:
        """Start an episode: robot at its home posture, objects, colours, lights and cameras drawn from
        ``condition`` with ``numpy.random.default_rng(seed)``. ``task`` switches the task (no rebuild).
        ``render=False`` leaves the images out of this observation."""
        import mujoco

        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {seed!r}")
        seed = int(seed)
        if task is not None:
            self._task_cfg = task
            self._tasks = expand_tasks(task)
        self._task = self._tasks[seed % len(self._tasks)] if len(self._tasks) > 1 else self._tasks[0]
        rng = np.random.default_rng(seed)
        m, d = self._model, self._data
        mujoco.mj_resetData(m, d)
        self.rig.reset(d)
        self.randomization = randomization.sample(rng, self.condition, target=self._task.object)
        self.randomization["seed"] = seed
        self.randomization["task"] = self._task.name
        randomization.apply(m, d, self.randomization, self._defaults)
        mujoco.mj_forward(m, d)
        self.monitor.reset(d, self._task)
        self._steps = 0
        self._seed = seed
        self._done = False
        return self._observation(render)

    def step(self, action: np.ndarray, render: bool = True) -> tuple[dict, float, bool, bool, dict]:
        """Apply 31 joint targets (rad, clipped to the limits) for one control step.

        ``render=False`` leaves the images out of this step's observation (e.g. between the policy
        calls of chunked execution); physics and detectors are unaffected.

        Returns (obs, reward, terminated, truncated, info): reward 1.0 on success else 0.0; terminated
        when success has held for ``task.hold_seconds`` or on a hard failure (a fall, the target off the
        table); truncated at ``max_steps``. info: ``success`` (bool), ``events`` (other object -> events
        so far), ``failure_mode`` (the mode if the episode ended now; None on success), ``target`` (the
        target object's state), ``fell``, ``step``, ``time`` (s)."""
        import mujoco

        if self._seed is None:
            raise RuntimeError("call reset(seed) before step()")
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (31,):
            raise ValueError(f"action must have shape (31,), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError("action contains NaN or inf")
        self.rig.command(self._data, self.rig.clip(a))
        mujoco.mj_step(self._model, self._data, nstep=self.sim.substeps)
        self._steps += 1
        fell = self.rig.fallen(self._data)
        success, states = self.monitor.update(self._data, self.control_dt, fell=fell)
        terminated = success or self.monitor.hard_failure
        truncated = (not terminated) and self._steps >= self.max_steps
        self._done = terminated or truncated
        stats = self.monitor.stats
        info = {
            "success": bool(success),
            "events": {k: list(v) for k, v in stats.events.items()},
            "failure_mode": None if success else self.monitor.failure_mode(),
            "target": states[self.monitor.target].as_dict(),
            "fell": bool(fell),
            "step": self._steps,
            "time": self._steps * self.control_dt,
        }
        obs = self._observation(render)
        return obs, (1.0 if success else 0.0), bool(terminated), bool(truncated), info

    def failure_mode(self) -> str | None:
        """The failure mode of the episode so far (None after success)."""
        return self.monitor.failure_mode()

    def episode_stats(self) -> dict:
        """What happened to the objects this episode, and what the robot rig reports of it (the balance
        layer's arm yield: :meth:`vla.sim.robots.RobotRig.episode_stats`), JSON-serializable."""
        return {**self.monitor.stats.as_dict(), **self.rig.episode_stats()}

    def render(self) -> dict[str, np.ndarray]:
        """Images of the enabled cameras now, by camera name (``head``, ``wrist``)."""
        if self.renderer is None:
            return {}
        return self.renderer.render_all(self._data)

    def _observation(self, render: bool = True) -> dict:
        obs: dict = {}
        if render and self.renderer is not None:
            for name in self.cameras:
                obs[CAMERA_KEYS[name]] = self.renderer.render(self._data, name)
        obs[OBS_STATE] = self.state()
        obs[TASK] = self.instruction
        obs[TIMESTAMP] = np.float32(self._steps * self.control_dt)
        return obs

    def close(self) -> None:
        """Free the renderer's GL resources (idempotent)."""
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    def __enter__(self) -> G1TableEnv:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
