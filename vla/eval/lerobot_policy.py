"""Serve a lerobot-trained ACT checkpoint through our :class:`vla.rollout.executor.Policy` interface.

``lerobot-train --policy.type=act ... --output_dir=<out>`` leaves ``<out>/checkpoints/last/pretrained_model``
(``config.json``, ``model.safetensors``, ``policy_preprocessor*.json``/``.safetensors``,
``policy_postprocessor*``). :class:`LeRobotPolicy` loads it with lerobot's own code
(``PreTrainedConfig.from_pretrained``, the policy class's ``from_pretrained``, ``make_pre_post_processors``
with ``pretrained_path``) and predicts with ``predict_action_chunk``: one observation ->
preprocessor (images uint8 (H, W, 3) -> float (3, H, W) in [0, 1], batch dim, normalization) -> chunk
(1, k, 31) normalized -> postprocessor (unnormalized joint radians). Our chunk executors then run the
chunk (receding or ensemble), exactly as for our own checkpoints; ``lerobot_select_action`` runs lerobot's
own queueing instead (for latency comparisons). Safetensors and JSON only: nothing is unpickled.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vla.errors import DataError
from vla.keys import ACTION, OBS_STATE, TASK

IMAGE_PREFIX = "observation.images."


def resolve_pretrained_dir(path: Path | str) -> Path:
    """The ``pretrained_model`` directory for ``path``: itself, ``<path>/pretrained_model``, or a
    lerobot-train output dir's ``checkpoints/last/pretrained_model``; DataError when none holds a
    config.json."""
    path = Path(path).expanduser()
    for cand in (path, path / "pretrained_model", path / "checkpoints" / "last" / "pretrained_model"):
        if (cand / "config.json").is_file() and (cand / "model.safetensors").is_file():
            return cand
    raise DataError(
        f"{path} is not a lerobot checkpoint: expected config.json and model.safetensors in it or in "
        "checkpoints/last/pretrained_model (the output_dir of lerobot-train)"
    )


def _dataset_robot_type(pretrained: Path) -> str | None:
    """The robot type of the checkpoint's training dataset, when its train config names a local one."""
    tc = pretrained / "train_config.json"
    if not tc.is_file():
        return None
    try:
        root = json.loads(tc.read_text()).get("dataset", {}).get("root")
        if root and (Path(root) / "meta" / "info.json").is_file():
            return json.loads((Path(root) / "meta" / "info.json").read_text()).get("robot_type")
    except (OSError, json.JSONDecodeError, AttributeError):
        return None
    return None


class LeRobotPolicy:
    """A lerobot ``PreTrainedPolicy`` (ACT) behind ``reset()`` / ``predict_chunk(obs) -> (k, 31)`` radians.

    path: a ``pretrained_model`` dir or a lerobot-train output dir; device: torch device string;
    num_threads: torch intra-op threads (None leaves it). Attributes: ``chunk_size`` (k),
    ``features`` (a :class:`vla.policies.base.PolicyFeatures`: cameras, image size, state/action dims),
    ``robot_type`` (from the training dataset when known), ``policy`` (the lerobot module).
    """

    def __init__(self, path: Path | str, device: str = "cpu", num_threads: int | None = None) -> None:
        import torch
        from lerobot.configs.policies import PreTrainedConfig
        from lerobot.policies.factory import get_policy_class, make_pre_post_processors

        from vla.policies.base import PolicyFeatures

        if num_threads:
            torch.set_num_threads(int(num_threads))
        self.path = resolve_pretrained_dir(path)
        try:
            cfg = PreTrainedConfig.from_pretrained(str(self.path))
            cfg.device = device
            cfg.pretrained_path = str(self.path)
            self.policy = get_policy_class(cfg.type).from_pretrained(str(self.path), config=cfg)
            self.preprocessor, self.postprocessor = make_pre_post_processors(
                cfg,
                pretrained_path=str(self.path),
                preprocessor_overrides={"device_processor": {"device": device}},
            )
        except DataError:
            raise
        except Exception as e:  # noqa: BLE001 - lerobot raises many types for a corrupt or foreign dir
            first = (str(e).strip().splitlines() or [type(e).__name__])[0]
            raise DataError(
                f"cannot load the lerobot checkpoint {self.path}: {type(e).__name__}: {first}"
            ) from None
        self.policy.eval()
        self.config = cfg
        self.device = device
        self.chunk_size = int(getattr(cfg, "chunk_size", 1))
        self.image_keys = [k for k, f in cfg.input_features.items() if k.startswith(IMAGE_PREFIX)]
        shapes = {tuple(cfg.input_features[k].shape) for k in self.image_keys}
        if len(shapes) > 1:
            raise DataError(f"{self.path}: cameras have different image shapes {sorted(shapes)}")
        if not self.image_keys or OBS_STATE not in cfg.input_features or ACTION not in cfg.output_features:
            raise DataError(
                f"{self.path}: needs {IMAGE_PREFIX}* images, '{OBS_STATE}' and '{ACTION}' features, has "
                f"{sorted(cfg.input_features)} -> {sorted(cfg.output_features)}"
            )
        c, h, w = shapes.pop()
        self.features = PolicyFeatures(
            cameras=tuple(k[len(IMAGE_PREFIX) :] for k in self.image_keys),
            image_size=(h, w),
            state_dim=int(cfg.input_features[OBS_STATE].shape[0]),
            action_dim=int(cfg.output_features[ACTION].shape[0]),
        )
        self.robot_type = _dataset_robot_type(self.path)

    def num_params(self) -> int:
        return int(sum(p.numel() for p in self.policy.parameters()))

    def reset(self) -> None:
        """Start an episode (clears lerobot's action queue / temporal ensembler)."""
        self.policy.reset()

    def _batch(self, observation: Mapping[str, Any]) -> dict[str, Any]:
        import torch

        batch: dict[str, Any] = {}
        for key in self.image_keys:
            try:
                img = observation[key]
            except KeyError:
                raise DataError(
                    f"observation has no '{key}': the checkpoint needs cameras {self.features.cameras}"
                ) from None
            batch[key] = torch.from_numpy(np.ascontiguousarray(img)).permute(2, 0, 1).float().div_(255.0)
        batch[OBS_STATE] = torch.as_tensor(np.asarray(observation[OBS_STATE], dtype=np.float32))
        batch[TASK] = str(observation.get(TASK, ""))
        return self.preprocessor(batch)

    def predict_chunk(self, observation: Mapping[str, Any]) -> np.ndarray:
        """(k, 31) float32 joint position targets (rad) for control steps t..t+k-1."""
        import torch

        with torch.inference_mode():
            chunk = self.policy.predict_action_chunk(self._batch(observation))
            chunk = self.postprocessor(chunk)
        return chunk[0].detach().cpu().numpy().astype(np.float32)

    def lerobot_select_action(self, observation: Mapping[str, Any]) -> np.ndarray:
        """One (31,) action (rad) through lerobot's own ``select_action`` (its action queue)."""
        import torch

        with torch.inference_mode():
            action = self.postprocessor(self.policy.select_action(self._batch(observation)))
        return action[0].detach().cpu().numpy().astype(np.float32)
