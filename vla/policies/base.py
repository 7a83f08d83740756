"""The policy interface: the learned-policy base module, the runner's ``Policy`` protocol and the
adapter that feeds one numpy observation to a learned policy.

Units: states and actions are joint radians (order ``vla.sim.robots.UPPER_BODY_JOINTS``) everywhere
outside a model; images are uint8 RGB. A batch dict uses the canonical keys of :mod:`vla.keys`:
``observation.images.<cam>`` uint8 (B, 3, H, W), ``observation.state`` float32 (B, 31), ``action``
float32 (B, k, 31) and ``action_is_pad`` bool (B, k) (training only), ``task`` list[str], and
``timestamp`` float32 (B,) seconds since the episode's start (read only by policies with ``uses_time``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np
import torch
from torch import Tensor, nn

from vla.errors import DataError
from vla.keys import ACTION, OBS_STATE, TASK, TASK_FEATURES, TIMESTAMP
from vla.policies.config import PolicyConfig
from vla.policies.normalize import Normalization

IMAGE_PREFIX = "observation.images."
ACTION_IS_PAD = "action_is_pad"


def image_key(camera: str) -> str:
    """``head`` -> ``observation.images.head``."""
    return IMAGE_PREFIX + camera


@dataclass(frozen=True)
class PolicyFeatures:
    """What a policy consumes and produces: camera names, image size (H, W) pixels, state/action dims."""

    cameras: tuple[str, ...]
    image_size: tuple[int, int]
    state_dim: int = 31
    action_dim: int = 31

    def __post_init__(self) -> None:
        object.__setattr__(self, "cameras", tuple(str(c) for c in self.cameras))
        object.__setattr__(self, "image_size", tuple(int(s) for s in self.image_size))
        if len(self.image_size) != 2 or min(self.image_size) <= 0:
            raise DataError(f"features.image_size={self.image_size} is invalid: expected [height, width] > 0")

    def to_dict(self) -> dict[str, Any]:
        return {
            "cameras": list(self.cameras),
            "image_size": list(self.image_size),
            "state_dim": self.state_dim,
            "action_dim": self.action_dim,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "features") -> PolicyFeatures:
        try:
            return cls(
                cameras=tuple(d["cameras"]),
                image_size=tuple(d["image_size"]),
                state_dim=int(d["state_dim"]),
                action_dim=int(d["action_dim"]),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise DataError(f"{source} is incomplete or malformed ({type(e).__name__}: {e})") from None

    @classmethod
    def from_lerobot_info(cls, info: Mapping[str, Any], source: str = "meta/info.json") -> PolicyFeatures:
        """From a LeRobot dataset's ``meta/info.json`` (its ``features`` section; image shape (H, W, 3))."""
        feats = info.get("features", info)
        cams, sizes = [], set()
        for key, spec in feats.items():
            if key.startswith(IMAGE_PREFIX) and spec.get("dtype") in ("image", "video"):
                shape = list(spec["shape"])
                names = spec.get("names") or ["height", "width", "channels"]
                if list(names)[:1] == ["channels"]:
                    shape = shape[1:] + shape[:1]
                cams.append(key[len(IMAGE_PREFIX) :])
                sizes.add((int(shape[0]), int(shape[1])))
        if not cams:
            raise DataError(f"{source} has no observation.images.* features: the dataset has no cameras")
        if len(sizes) != 1:
            raise DataError(f"{source}: cameras have different image sizes {sorted(sizes)}; use one size")
        for key in (OBS_STATE, ACTION):
            if key not in feats:
                raise DataError(f"{source} has no '{key}' feature")
        return cls(
            cameras=tuple(cams),
            image_size=sizes.pop(),
            state_dim=int(feats[OBS_STATE]["shape"][0]),
            action_dim=int(feats[ACTION]["shape"][0]),
        )

    def check_matches(
        self, other: PolicyFeatures, what: str = "environment", cameras: Sequence[str] = ()
    ) -> None:
        """Raise DataError naming both sides unless ``other`` provides what this policy needs.

        ``cameras``: the cameras actually used (default: all of this policy's); ``other`` must have them.
        """
        need = tuple(cameras) or self.cameras
        missing = [c for c in need if c not in other.cameras]
        problems = []
        if missing:
            problems.append(f"cameras {list(need)} vs {list(other.cameras)}")
        if tuple(self.image_size) != tuple(other.image_size):
            problems.append(f"image size {list(self.image_size)} vs {list(other.image_size)}")
        if self.state_dim != other.state_dim:
            problems.append(f"state_dim {self.state_dim} vs {other.state_dim}")
        if self.action_dim != other.action_dim:
            problems.append(f"action_dim {self.action_dim} vs {other.action_dim}")
        if problems:
            raise DataError(
                f"policy does not fit the {what}: " + "; ".join(problems) + " (policy vs " + what + ")"
            )


class VLAPolicy(nn.Module):
    """Base of the learned policies (``act``, ``token``, ``tiny``).

    Holds the typed ``config``, the ``normalization`` (also as buffers ``state_mean``, ``state_std``,
    ``action_low``, ``action_high``, radians, and with ``action_frame=delta`` ``delta_low``,
    ``delta_high`` (k, action_dim): the normalization's delta bounds, the action bounds in the columns of
    ``absolute_dofs``) and the ``features``. Subclasses implement
    ``forward(batch) -> {"loss": scalar, ...logged detached scalars}`` and ``_predict_normalized(batch)
    -> (B, k, action_dim)`` normalized actions in [-1, 1].
    """

    name: ClassVar[str] = ""
    has_token_head: bool = False
    uses_time: bool = False
    """Whether the policy reads the episode time (``timestamp``, s) besides images, state and instruction."""
    int8_float_modules: tuple[str, ...] = ()
    """Names of ``nn.Linear`` submodules that int8 quantization keeps in float32
    (:func:`vla.policies.quantize.quantize_dynamic_int8`)."""

    def __init__(self, config: PolicyConfig, normalization: Normalization, features: PolicyFeatures) -> None:
        super().__init__()
        self.config = config
        self.normalization = normalization
        self.features = features
        missing = [c for c in config.cameras if c not in features.cameras]
        if missing:
            raise DataError(
                f"policy.cameras={list(config.cameras)} but the dataset has {list(features.cameras)}: "
                "use a subset of the dataset's"
            )
        if normalization.state_dim != features.state_dim or normalization.action_dim != features.action_dim:
            raise DataError(
                f"normalization has state/action dims {normalization.state_dim}/{normalization.action_dim} "
                f"but the features have {features.state_dim}/{features.action_dim}"
            )
        self.chunk_size = config.chunk_size
        self.state_dim = features.state_dim
        self.action_dim = features.action_dim
        self.image_keys = tuple(image_key(c) for c in config.cameras)
        self.register_buffer("state_mean", torch.from_numpy(normalization.state_mean.copy()))
        self.register_buffer("state_std", torch.from_numpy(normalization.state_std.copy()))
        self.register_buffer("action_low", torch.from_numpy(normalization.action_low.copy()))
        self.register_buffer("action_high", torch.from_numpy(normalization.action_high.copy()))
        self.delta_actions = config.action_frame == "delta"
        if self.delta_actions:
            if normalization.delta_low is None:
                raise DataError(
                    "policy.action_frame=delta but the normalization has no delta bounds: train the policy "
                    "with vla train, which computes them from the training chunks"
                )
            if normalization.delta_low.shape != (config.chunk_size, features.action_dim):
                raise DataError(
                    f"normalization delta bounds are {normalization.delta_low.shape} but the policy needs "
                    f"(chunk_size={config.chunk_size}, {features.action_dim})"
                )
            if features.state_dim != features.action_dim:
                raise DataError(
                    f"policy.action_frame=delta needs state_dim == action_dim (the state holds the "
                    f"commanded joints), got {features.state_dim}/{features.action_dim}: use absolute"
                )
            bad = [i for i in config.absolute_dofs if i >= features.action_dim]
            if bad:
                raise DataError(
                    f"policy.absolute_dofs has {bad[0]}, past the {features.action_dim} actions: use 0.."
                    f"{features.action_dim - 1}"
                )
            # per DOF: 1 = relative to the observed state, 0 = absolute (its bounds the action bounds)
            relative = torch.ones(features.action_dim)
            relative[list(config.absolute_dofs)] = 0.0
            self.register_buffer("delta_relative", relative, persistent=False)
            keep = relative.bool().numpy()
            low = np.where(keep, normalization.delta_low, normalization.action_low)
            high = np.where(keep, normalization.delta_high, normalization.action_high)
            self.register_buffer("delta_low", torch.from_numpy(low.astype(np.float32)))
            self.register_buffer("delta_high", torch.from_numpy(high.astype(np.float32)))

    # ---- normalization (torch, inside the model) ----
    def normalize_state(self, state: Tensor) -> Tensor:
        """Radians (B, state_dim) -> normalized."""
        return (state.float() - self.state_mean) / self.state_std

    def _reference(self, state: Tensor | None, chunk: Tensor) -> Tensor:
        """The observed joint positions (B, 1, action_dim) that delta actions are relative to (0 for the
        ``absolute_dofs``)."""
        if state is None:
            raise DataError(f"policy.action_frame=delta needs the batch's '{OBS_STATE}' (radians)")
        if state.dim() != 2 or state.shape[1] != self.action_dim or chunk.shape[:1] != state.shape[:1]:
            raise DataError(
                f"'{OBS_STATE}' has shape {tuple(state.shape)}: "
                f"expected ({chunk.shape[0]}, {self.action_dim})"
            )
        return (state.float() * self.delta_relative).unsqueeze(1)

    def normalize_action(self, action: Tensor, state: Tensor | None = None) -> Tensor:
        """Radians -> [-1, 1] (clamped): ``action`` (..., action_dim) absolute; with ``action_frame=delta``
        a chunk (B, k, action_dim), taken relative to ``state`` (B, state_dim) radians."""
        if self.delta_actions:
            a = (action.float() - self._reference(state, action) - self.delta_low) / (
                self.delta_high - self.delta_low
            )
        else:
            a = (action.float() - self.action_low) / (self.action_high - self.action_low)
        return (a * 2.0 - 1.0).clamp(-1.0, 1.0)

    def unnormalize_action(self, action_norm: Tensor, state: Tensor | None = None) -> Tensor:
        """[-1, 1] (clamped) -> absolute radians; with ``action_frame=delta`` a chunk (B, k, action_dim)
        added to ``state`` (B, state_dim) radians and clamped to the action bounds."""
        n = (action_norm.float().clamp(-1.0, 1.0) + 1.0) * 0.5
        if not self.delta_actions:
            return n * (self.action_high - self.action_low) + self.action_low
        delta = n * (self.delta_high - self.delta_low) + self.delta_low
        action = self._reference(state, action_norm) + delta
        return torch.minimum(torch.maximum(action, self.action_low), self.action_high)

    # ---- batch access ----
    def batch_images(self, batch: Mapping[str, Any]) -> list[Tensor]:
        """The uint8 (B, 3, H, W) image of each configured camera (accepts (B, H, W, 3) too)."""
        out = []
        h, w = self.features.image_size
        for key in self.image_keys:
            try:
                img = batch[key]
            except KeyError:
                raise DataError(
                    f"batch has no '{key}' (policy cameras {list(self.config.cameras)})"
                ) from None
            if img.dim() != 4:
                raise DataError(f"'{key}' has shape {tuple(img.shape)}: expected (B, 3, {h}, {w}) uint8")
            if img.shape[1] != 3 and img.shape[-1] == 3:
                img = img.permute(0, 3, 1, 2)
            if tuple(img.shape[1:]) != (3, h, w):
                raise DataError(f"'{key}' has shape {tuple(img.shape)}: expected (B, 3, {h}, {w})")
            out.append(img)
        return out

    def batch_state(self, batch: Mapping[str, Any]) -> Tensor:
        """Normalized state (B, state_dim)."""
        try:
            state = batch[OBS_STATE]
        except KeyError:
            raise DataError(f"batch has no '{OBS_STATE}'") from None
        if state.dim() != 2 or state.shape[1] != self.state_dim:
            raise DataError(f"'{OBS_STATE}' has shape {tuple(state.shape)}: expected (B, {self.state_dim})")
        return self.normalize_state(state)

    def batch_time(self, batch: Mapping[str, Any]) -> Tensor:
        """The episode time (B, 1) float32 seconds since the episode's start (``batch["timestamp"]``, (B,)
        or (B, 1))."""
        try:
            t = batch[TIMESTAMP]
        except KeyError:
            raise DataError(
                f"batch has no '{TIMESTAMP}' (the episode time in s): this policy was trained with the time "
                "input, so its observations need it (vla's environment and datasets provide it)"
            ) from None
        b = batch[OBS_STATE].shape[0] if OBS_STATE in batch else t.shape[0]
        if t.dim() == 1:
            t = t.unsqueeze(1)
        if t.shape != (b, 1):
            raise DataError(f"'{TIMESTAMP}' has shape {tuple(t.shape)}: expected ({b},) seconds")
        return t.float()

    @property
    def language_encoder(self) -> nn.Module:
        """The instruction encoder (``vla.policies.encoders.language``: texts -> (B, out_dim) float32)."""
        raise NotImplementedError(f"{type(self).__name__} does not name its language encoder")

    def batch_language(self, batch: Mapping[str, Any], batch_size: int, device: torch.device) -> Tensor:
        """The language encoder's (B, out_dim) output for the batch's instructions: ``batch[TASK_FEATURES]``
        when given (the traced inference graph, :mod:`vla.policies.graph`), else ``batch[TASK]`` encoded."""
        given = batch.get(TASK_FEATURES)
        if given is None:
            return self.language_encoder(self.batch_tasks(batch, batch_size), device=device)
        out_dim = self.language_encoder.out_dim
        if given.dim() != 2 or given.shape[0] != batch_size or given.shape[1] != out_dim:
            raise DataError(
                f"'{TASK_FEATURES}' has shape {tuple(given.shape)}: expected ({batch_size}, {out_dim})"
            )
        return given

    @staticmethod
    def batch_tasks(batch: Mapping[str, Any], batch_size: int) -> list[str]:
        tasks = batch.get(TASK)
        if tasks is None:
            raise DataError(f"batch has no '{TASK}' (instructions)")
        if isinstance(tasks, str):
            tasks = [tasks] * batch_size
        tasks = list(tasks)
        if len(tasks) != batch_size:
            raise DataError(f"batch has {len(tasks)} instructions for {batch_size} samples")
        return tasks

    def batch_targets(self, batch: Mapping[str, Any]) -> tuple[Tensor, Tensor]:
        """(normalized action chunk (B, k, A) in [-1, 1], valid mask (B, k) bool)."""
        try:
            action = batch[ACTION]
        except KeyError:
            raise DataError(f"training batch has no '{ACTION}' chunk") from None
        if action.dim() != 3 or action.shape[1] != self.chunk_size or action.shape[2] != self.action_dim:
            raise DataError(
                f"'{ACTION}' has shape {tuple(action.shape)}: expected (B, chunk_size={self.chunk_size}, "
                f"{self.action_dim})"
            )
        pad = batch.get(ACTION_IS_PAD)
        valid = (
            torch.ones(action.shape[:2], dtype=torch.bool, device=action.device)
            if pad is None
            else ~pad.bool()
        )
        return self.normalize_action(action, batch.get(OBS_STATE)), valid

    # ---- public API ----
    def forward(self, batch: Mapping[str, Any]) -> dict[str, Tensor]:  # pragma: no cover - abstract
        raise NotImplementedError

    def _predict_normalized(self, batch: Mapping[str, Any]) -> Tensor:  # pragma: no cover - abstract
        raise NotImplementedError

    @torch.no_grad()
    def predict_chunk(self, batch_obs: Mapping[str, Any]) -> Tensor:
        """Deterministic action chunk (B, k, action_dim) in raw radians, inside the action bounds.

        Runs as in eval mode (no dropout; z = 0 for ACT; argmax for token heads) whatever ``.training`` is.
        """
        was_training = self.training
        if was_training:
            self.eval()
        try:
            return self.unnormalize_action(self._predict_normalized(batch_obs), batch_obs.get(OBS_STATE))
        finally:
            if was_training:
                self.train()

    def num_params(self, trainable_only: bool = False) -> int:
        """Parameter count (frozen text encoders are not part of the module and are not counted)."""
        return sum(p.numel() for p in self.parameters() if p.requires_grad or not trainable_only)

    def backbone_parameters(self) -> list[nn.Parameter]:
        """Parameters of the vision backbone(s) (for a separate learning rate); subclasses override."""
        return []

    def param_groups(self, lr: float, backbone_lr: float | None = None) -> list[dict[str, Any]]:
        """Optimizer groups: the backbone at ``backbone_lr`` (default ``lr``), the rest at ``lr``."""
        bb = {id(p) for p in self.backbone_parameters()}
        rest = [p for p in self.parameters() if p.requires_grad and id(p) not in bb]
        groups: list[dict[str, Any]] = [{"params": rest, "lr": lr}]
        bbp = [p for p in self.backbone_parameters() if p.requires_grad]
        if bbp:
            groups.append({"params": bbp, "lr": lr if backbone_lr is None else backbone_lr})
        return groups


class TokenHeadMixin:
    """Sampling API shared by policies with a discretized action head (``has_token_head = True``).

    Subclasses provide ``n_bins`` and ``token_logits(batch) -> (B, k, A, n_bins)``.
    """

    has_token_head = True
    n_bins: int

    def token_logits(self, batch_obs: Mapping[str, Any]) -> Tensor:  # pragma: no cover - abstract
        raise NotImplementedError

    def tokens_to_actions(self, tokens: Tensor, state: Tensor | None = None) -> Tensor:
        """Tokens (B, k, A) -> bin-centre actions in raw radians (``state`` (B, A) radians: the observed
        joint positions, needed with ``action_frame=delta``)."""
        from vla.policies.tokens import undiscretize

        return self.unnormalize_action(undiscretize(tokens, self.n_bins), state)  # type: ignore[attr-defined]

    def actions_to_tokens(self, actions: Tensor, state: Tensor | None = None) -> Tensor:
        """Raw radians (B, k, A) -> tokens (clamped to the bounds first; ``state`` as for
        :meth:`tokens_to_actions`)."""
        from vla.policies.tokens import discretize

        return discretize(self.normalize_action(actions, state), self.n_bins)  # type: ignore[attr-defined]

    @torch.no_grad()
    def sample(
        self, batch_obs: Mapping[str, Any], temperature: float, generator: torch.Generator | None = None
    ) -> tuple[Tensor, Tensor, Tensor]:
        """(actions radians (B,k,A), tokens long (B,k,A), logprobs (B,k,A)); greedy when temperature == 0.

        Log-probs are under softmax(logits / T) (T = 1 for greedy). Runs as in eval mode (no dropout).
        """
        from vla.policies.tokens import sample_tokens

        module: nn.Module = self  # type: ignore[assignment]
        was_training = module.training
        if was_training:
            module.eval()
        try:
            tokens, logp = sample_tokens(self.token_logits(batch_obs), float(temperature), generator)
        finally:
            if was_training:
                module.train()
        return self.tokens_to_actions(tokens, batch_obs.get(OBS_STATE)), tokens, logp

    def log_probs(self, batch_obs: Mapping[str, Any], tokens: Tensor, temperature: float = 1.0) -> Tensor:
        """Differentiable log-probs (B, k, A) of ``tokens`` under the current weights and softmax(logits / T).

        Uses the module's current mode (call ``.eval()`` to match rollouts exactly when dropout > 0).
        """
        from vla.policies.tokens import token_log_probs

        return token_log_probs(self.token_logits(batch_obs), tokens, temperature)


@runtime_checkable
class Policy(Protocol):
    """What the rollout runner drives (the expert and learned policies alike)."""

    def reset(self) -> None:
        """Called at the start of every episode."""

    def predict_chunk(self, observation: dict[str, Any]) -> np.ndarray:
        """One observation dict (uint8 (H, W, 3) images, state (31,) radians, task str) -> (k, 31) radians."""


def _as_array(x: Any) -> np.ndarray:
    arr = np.asarray(x)
    if not arr.flags.writeable:
        arr = arr.copy()
    return arr


class LearnedPolicy:
    """Adapts a :class:`VLAPolicy` to the runner's :class:`Policy`: one numpy observation per call.

    Copies the observation into preallocated batch-1 tensors (no per-call allocation of inputs) and runs
    under ``torch.inference_mode``. ``num_threads`` sets torch's intra-op threads for this process
    (1 is best for batch-1 inference in parallel rollout workers); None leaves it unchanged. ``jit``:
    ``predict_chunk`` runs a traced and frozen graph of the model (:class:`vla.policies.graph.InferenceGraph`:
    the same chunks, less Python per call), built here; the model's weights must then stay as they are
    (GRPO's rollout policies, whose weights change every iteration, run eagerly). ``sample_chunk`` is
    always eager.
    """

    def __init__(
        self,
        model: VLAPolicy,
        *,
        device: str | torch.device = "cpu",
        num_threads: int | None = None,
        jit: bool = False,
    ):
        if num_threads is not None:
            torch.set_num_threads(int(num_threads))
        self.device = torch.device(device)
        self.model = model.to(self.device).eval()
        self.features = model.features
        self.chunk_size = model.chunk_size
        self.has_token_head = bool(getattr(model, "has_token_head", False))
        h, w = model.features.image_size
        self._images = {
            key: torch.empty((1, 3, h, w), dtype=torch.uint8, device=self.device) for key in model.image_keys
        }
        self._state = torch.empty((1, model.state_dim), dtype=torch.float32, device=self.device)
        self._batch: dict[str, Any] = {**self._images, OBS_STATE: self._state, TASK: [""]}
        self.uses_time = bool(model.uses_time)
        if self.uses_time:
            self._batch[TIMESTAMP] = torch.zeros((1,), dtype=torch.float32, device=self.device)
        self.graph = None
        if jit:
            from vla.policies.graph import InferenceGraph

            self.graph = InferenceGraph(self.model, self.device)

    def reset(self) -> None:
        """Nothing carries over between episodes (instruction embeddings stay cached by text)."""

    def to_batch(self, observation: Mapping[str, Any]) -> dict[str, Any]:
        """Batch-1 tensors for ``observation`` (reused buffers: clone to keep them past the next call)."""
        h, w = self.features.image_size
        for key, buf in self._images.items():
            try:
                img = _as_array(observation[key])
            except KeyError:
                raise DataError(
                    f"observation has no '{key}' (policy cameras {list(self.model.config.cameras)})"
                ) from None
            if img.shape != (h, w, 3) or img.dtype != np.uint8:
                raise DataError(
                    f"observation '{key}' is {img.dtype} {img.shape}: the policy needs uint8 ({h}, {w}, 3)"
                )
            buf[0].copy_(torch.from_numpy(img).permute(2, 0, 1))
        try:
            state = _as_array(observation[OBS_STATE])
        except KeyError:
            raise DataError(f"observation has no '{OBS_STATE}'") from None
        if state.shape != (self.model.state_dim,):
            raise DataError(
                f"observation state has shape {state.shape}: the policy needs ({self.model.state_dim},)"
            )
        self._state[0].copy_(torch.from_numpy(state))
        self._batch[TASK][0] = str(observation.get(TASK, ""))
        if self.uses_time:
            t = observation.get(TIMESTAMP)
            if t is None:
                raise DataError(
                    f"observation has no '{TIMESTAMP}' (the episode time in s): the policy was trained with "
                    "policy.time_input=true"
                )
            t = np.asarray(t, dtype=np.float64)
            if t.size != 1 or not np.isfinite(t).all() or t.item() < 0:
                raise DataError(
                    f"observation '{TIMESTAMP}' is {t.tolist()!r}: expected one finite time >= 0 s"
                )
            self._batch[TIMESTAMP][0] = t.item()
        return self._batch

    def predict_chunk(self, observation: Mapping[str, Any]) -> np.ndarray:
        """(k, action_dim) float32 joint targets in radians."""
        with torch.inference_mode():
            batch = self.to_batch(observation)
            chunk = self.model.predict_chunk(batch) if self.graph is None else self.graph(batch)
        return chunk[0].float().cpu().numpy()

    def sample_chunk(
        self, observation: Mapping[str, Any], temperature: float, generator: torch.Generator | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Token policies: (actions (k, A) float32 radians, tokens (k, A) int64, logprobs (k, A) float32)."""
        if not self.has_token_head:
            raise DataError(
                f"policy '{self.model.name}' has no token head: sampling needs policy=token or tiny/tokens"
            )
        with torch.inference_mode():
            actions, tokens, logp = self.model.sample(self.to_batch(observation), temperature, generator)  # type: ignore[attr-defined]
        return actions[0].float().cpu().numpy(), tokens[0].cpu().numpy(), logp[0].float().cpu().numpy()


def collate_observations(
    observations: Sequence[Mapping[str, Any]],
    device: str | torch.device = "cpu",
    cameras: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Stack single numpy observations (uint8 (H, W, 3) images, (31,) state, task str) into a batch dict.

    ``cameras``: which image keys to take (default: every ``observation.images.*`` key of the first one).
    """
    if not observations:
        raise DataError("collate_observations needs at least one observation")
    first = observations[0]
    keys = (
        [image_key(c) for c in cameras]
        if cameras is not None
        else [k for k in first if k.startswith(IMAGE_PREFIX)]
    )
    batch: dict[str, Any] = {}
    for key in keys:
        arr = np.stack([np.asarray(o[key]) for o in observations])
        batch[key] = torch.from_numpy(arr).permute(0, 3, 1, 2).contiguous().to(device)
    batch[OBS_STATE] = torch.from_numpy(
        np.stack([np.asarray(o[OBS_STATE], np.float32) for o in observations])
    ).to(device)
    batch[TASK] = [str(o.get(TASK, "")) for o in observations]
    if all(TIMESTAMP in o for o in observations):
        batch[TIMESTAMP] = torch.tensor([float(o[TIMESTAMP]) for o in observations], dtype=torch.float32).to(
            device
        )
    return batch
