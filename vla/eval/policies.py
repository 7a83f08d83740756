"""What eval drives: the analytic expert, one of our checkpoints or a lerobot ACT checkpoint.

:class:`PolicyLoader` is a small picklable description (checkpoint, format, quantization, device) that
each rollout worker turns into a policy with :meth:`PolicyLoader.load` (through :func:`timed_policy`, the
factory the rollout workers call); :func:`check_fits` refuses a
checkpoint that does not fit the environment (cameras, image size, state/action dims, robot, control
rate) with one line naming both sides. :class:`TimedPolicy` wraps any policy and records the wall-clock
milliseconds of every ``predict_chunk`` call (the latency eval reports); it changes nothing else.
"""

from __future__ import annotations

import json
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vla.errors import ConfigError, DataError
from vla.keys import ACTION_DIM, STATE_DIM

EXPERT = "expert"
POLICY_FORMATS = ("vla", "lerobot")
QUANTIZE = ("none", "int8")


@dataclass
class LoadedPolicy:
    """A built policy and what eval reports about it.

    policy: implements ``reset`` / ``predict_chunk`` (radians); kind: ``expert``, ``vla`` or ``lerobot``;
    params: parameter count (None for the expert); features: what it consumes (None for the expert, which
    reads the simulator); robot: the robot of its training data when known; fps: its training control rate
    (Hz) when known; source: the resolved checkpoint directory (or ``expert``).
    """

    policy: Any
    kind: str
    params: int | None = None
    features: Any = None
    robot: str | None = None
    fps: float | None = None
    source: str = EXPERT


def _dataset_info(dataset_root: str | None) -> dict[str, Any]:
    if not dataset_root:
        return {}
    p = Path(dataset_root) / "meta" / "info.json"
    try:
        return json.loads(p.read_text()) if p.is_file() else {}
    except (OSError, json.JSONDecodeError):
        return {}


@dataclass
class PolicyLoader:
    """A picklable recipe for the policy under evaluation.

    checkpoint: ``expert`` or a checkpoint path (ours: a step dir, a checkpoints dir or a run dir; lerobot:
    a ``pretrained_model`` dir or a lerobot-train output dir); policy_format: ``vla`` or ``lerobot``;
    quantize: ``none`` or ``int8`` (dynamic int8 ``nn.Linear``, CPU only); device: torch device;
    num_threads: torch intra-op threads per process (1 suits parallel workers; None leaves torch's default);
    expert: the expert's ``ExpertConfig`` (None: its defaults), used with ``checkpoint=expert`` only;
    jit: run our checkpoints as a traced and frozen graph (:class:`vla.policies.graph.InferenceGraph`, the
    same chunks with less per-call overhead); lerobot checkpoints and the expert always run eagerly.
    """

    checkpoint: str = EXPERT
    policy_format: str = "vla"
    quantize: str = "none"
    device: str = "cpu"
    num_threads: int | None = 1
    expert: Any = None
    jit: bool = True

    def __post_init__(self) -> None:
        if self.policy_format not in POLICY_FORMATS:
            raise ConfigError(
                f"policy_format must be one of {list(POLICY_FORMATS)}, got {self.policy_format!r}"
            )
        if self.quantize not in QUANTIZE:
            raise ConfigError(f"quantize must be one of {list(QUANTIZE)}, got {self.quantize!r}")
        if self.is_expert and self.quantize != "none":
            raise ConfigError("checkpoint=expert has no network to quantize: drop quantize=int8")
        if self.quantize == "int8" and self.device != "cpu":
            raise ConfigError(
                f"quantize=int8 runs on the CPU only, got device={self.device!r}: set device=cpu"
            )
        if not self.is_expert and not Path(self.checkpoint).expanduser().exists():
            raise DataError(
                f"checkpoint {self.checkpoint} does not exist: pass a checkpoint dir or checkpoint=expert"
            )

    @property
    def is_expert(self) -> bool:
        return self.checkpoint == EXPERT

    def load(self, env: Any = None) -> LoadedPolicy:
        """Load the policy (``env`` is needed by the expert only, which reads the simulator)."""
        if self.is_expert:
            from vla.expert.policy import ExpertPolicy

            if env is None:
                raise ConfigError("checkpoint=expert needs the environment it drives")
            policy = ExpertPolicy(env) if self.expert is None else ExpertPolicy(env, self.expert)
            return LoadedPolicy(policy, kind=EXPERT)
        if self.policy_format == "lerobot":
            return self._build_lerobot()
        return self._build_vla()

    def load_fitting(self, cameras: list[str], image_size: int, robot: str, fps: float) -> LoadedPolicy:
        """Load the policy eagerly (no traced graph: its features are all this reads) and refuse it with
        :func:`check_fits` unless it fits a scene with these cameras, ``image_size`` pixels, ``robot`` and
        ``fps`` Hz: the fail-fast check a stage runs in its own process before its workers load it."""
        import dataclasses

        loaded = dataclasses.replace(self, jit=False).load()
        check_fits(loaded, cameras, image_size, robot, fps)
        return loaded

    def _build_vla(self) -> LoadedPolicy:
        import torch

        from vla.policies.base import LearnedPolicy
        from vla.policies.checkpoint import load_policy, read_meta, resolve_checkpoint_dir

        if self.num_threads:
            torch.set_num_threads(int(self.num_threads))
        src = resolve_checkpoint_dir(self.checkpoint)
        meta = read_meta(src)
        model = load_policy(src, device=self.device)
        params = model.num_params()
        if self.quantize == "int8":
            from vla.policies.quantize import quantize_dynamic_int8

            model = quantize_dynamic_int8(model)
        info = _dataset_info(meta.get("dataset"))
        policy = LearnedPolicy(model, device=self.device, num_threads=self.num_threads, jit=self.jit)
        # Only the cameras the network reads must exist in the environment.
        from vla.policies.base import PolicyFeatures

        used = PolicyFeatures(
            cameras=tuple(model.config.cameras),
            image_size=model.features.image_size,
            state_dim=model.features.state_dim,
            action_dim=model.features.action_dim,
        )
        return LoadedPolicy(
            policy,
            kind="vla",
            params=params,
            features=used,
            robot=meta.get("robot") or info.get("robot_type"),
            fps=meta.get("fps") or info.get("fps"),
            source=str(src),
        )

    def _build_lerobot(self) -> LoadedPolicy:
        from vla.eval.lerobot_policy import LeRobotPolicy

        lp = LeRobotPolicy(self.checkpoint, device=self.device, num_threads=self.num_threads)
        params = lp.num_params()  # before quantization (int8 weights are not parameters)
        if self.quantize == "int8":
            import torch

            torch.ao.quantization.quantize_dynamic(
                lp.policy, {torch.nn.Linear}, dtype=torch.qint8, inplace=True
            )
        info = {}
        tc = lp.path / "train_config.json"
        if tc.is_file():
            try:
                info = _dataset_info(json.loads(tc.read_text()).get("dataset", {}).get("root"))
            except (OSError, json.JSONDecodeError, AttributeError):
                info = {}
        return LoadedPolicy(
            lp,
            kind="lerobot",
            params=params,
            features=lp.features,
            robot=lp.robot_type,
            fps=info.get("fps"),
            source=str(lp.path),
        )


def check_fits(loaded: LoadedPolicy, cameras: list[str], image_size: int, robot: str, fps: float) -> None:
    """Raise DataError (one line naming the checkpoint's and the environment's side of every misfit) unless
    the policy fits an environment with these cameras, square ``image_size`` pixels, the robot ``robot``
    and a control rate of ``fps`` Hz. The expert always fits."""
    if loaded.kind == EXPERT:
        return
    f = loaded.features
    problems = []
    missing = [c for c in f.cameras if c not in cameras]
    if missing:
        problems.append(
            f"cameras {list(f.cameras)} (checkpoint) vs sim.cameras={list(cameras)} (missing {missing})"
        )
    if tuple(f.image_size) != (image_size, image_size):
        problems.append(f"image size {list(f.image_size)} (checkpoint) vs sim.image_size={image_size}")
    if f.state_dim != STATE_DIM:
        problems.append(f"state_dim {f.state_dim} (checkpoint) vs {STATE_DIM} (environment)")
    if f.action_dim != ACTION_DIM:
        problems.append(f"action_dim {f.action_dim} (checkpoint) vs {ACTION_DIM} (environment)")
    if loaded.robot and robot not in str(loaded.robot).split(","):
        problems.append(f"robot {loaded.robot} (checkpoint's dataset) vs robot={robot}")
    if loaded.fps and abs(float(loaded.fps) - float(fps)) > 1e-6:
        problems.append(
            f"control rate {loaded.fps:g} Hz (checkpoint's dataset) vs {fps:g} Hz (sim.timestep x substeps)"
        )
    if problems:
        raise DataError(f"checkpoint {loaded.source} does not fit the environment: " + "; ".join(problems))


class TimedPolicy:
    """Wraps a policy; records the wall-clock ms of every ``predict_chunk`` call in ``call_ms``.

    ``reset(seed)`` forwards the episode seed to policies whose ``reset`` takes one (the expert), exactly
    as the runner would, and clears ``call_ms``. Other attributes (``chunk_size``, ``chunk_info``, ...)
    are the wrapped policy's.
    """

    def __init__(self, policy: Any) -> None:
        self.inner = policy
        self.call_ms: list[float] = []

    @property
    def chunk_size(self) -> int:
        return int(getattr(self.inner, "chunk_size", 1))

    def reset(self, seed: int | None = None) -> None:
        from vla.rollout.runner import reset_policy

        self.call_ms = []
        if seed is None:
            self.inner.reset()
        else:
            reset_policy(self.inner, seed)

    def predict_chunk(self, observation: Mapping[str, Any]) -> np.ndarray:
        t0 = time.perf_counter()
        out = self.inner.predict_chunk(observation)
        self.call_ms.append((time.perf_counter() - t0) * 1000.0)
        return out

    def chunk_info(self) -> dict[str, Any]:
        """The wrapped policy's ``chunk_info()`` plus ``inference_ms`` of the last call (executors record it
        per chunk)."""
        fn = getattr(self.inner, "chunk_info", None)
        info = dict(fn()) if callable(fn) else {}
        info["inference_ms"] = self.call_ms[-1] if self.call_ms else None
        return info

    def __getattr__(self, name: str) -> Any:
        inner = self.__dict__.get("inner")
        if inner is None:
            raise AttributeError(name)
        return getattr(inner, name)


def timed_policy(env: Any, **loader: Any) -> TimedPolicy:
    """Rollout-worker factory (``vla.eval.policies:timed_policy``): ``PolicyLoader(**loader).load(env)``
    wrapped in a :class:`TimedPolicy`."""
    return TimedPolicy(PolicyLoader(**loader).load(env).policy)
