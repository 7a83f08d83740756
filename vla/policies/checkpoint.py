"""Checkpoints: safetensors weights + YAML config + JSON normalization/meta; never pickle.

Layout of ``<checkpoints_dir>/<step:06d>/``:

- ``model.safetensors``: the policy's state dict (frozen text encoders are not included: they load from
  their packages);
- ``config.yaml``: ``name`` + every field of the policy's config dataclass (enough to rebuild it);
- ``normalization.json``: :class:`~vla.policies.normalize.Normalization` (radians);
- ``meta.json``: ``{"format", "step", "policy", "features": {cameras, image_size, state_dim, action_dim},
  "num_params", **extra_meta}``;
- optionally ``train_state.safetensors`` + ``train_state.json``: optimizer/scheduler/RNG state flattened by
  :func:`state_dict_to_safetensors`.

Each step directory is written into a temporary directory and renamed into place; ``<checkpoints_dir>/last``
is a relative symlink replaced atomically, so a crash never leaves a half-written checkpoint.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import uuid
from pathlib import Path
from typing import Any

import numpy as np
import torch
import yaml
from torch import Tensor

from vla.errors import DataError, VLAError
from vla.policies.base import PolicyFeatures, VLAPolicy
from vla.policies.normalize import Normalization

FORMAT = "vla.checkpoint/1"
MODEL_FILE = "model.safetensors"
CONFIG_FILE = "config.yaml"
NORM_FILE = "normalization.json"
META_FILE = "meta.json"
TRAIN_STATE_FILE = "train_state.safetensors"
TRAIN_META_FILE = "train_state.json"
LAST = "last"


def step_dir_name(step: int) -> str:
    """``30`` -> ``000030``."""
    return f"{int(step):06d}"


def _check_new_step_dir(checkpoints_dir: str | Path, step: int, overwrite: bool) -> None:
    """Refuse, with a one-line :class:`DataError`, a negative step or an existing
    ``<checkpoints_dir>/<step:06d>`` unless ``overwrite`` (then the write replaces it): the check a tool
    that derives a checkpoint (an average, the unaveraged weights) makes before it reads anything."""
    if int(step) < 0:
        raise DataError(f"a checkpoint step must be >= 0, got {step}")
    final = Path(checkpoints_dir) / step_dir_name(step)
    if final.exists() and not overwrite:
        raise DataError(f"{final} exists: pass overwrite (--overwrite) to replace it")


# ---------------------------------------------------------------- nested state <-> safetensors + JSON
def state_dict_to_safetensors(obj: Any) -> tuple[dict[str, Tensor], Any]:
    """Flatten a nested object (dicts with any keys, lists, tuples, tensors, numpy arrays, python scalars
    and strings: e.g. an optimizer's or scheduler's ``state_dict()`` or RNG states) into
    (tensors for ``safetensors.torch.save_file``, a JSON-able structure referring to them by key)."""
    tensors: dict[str, Tensor] = {}

    def _unique(key: str) -> str:
        while key in tensors:
            key += "_"
        return key

    def enc(x: Any, path: str) -> Any:
        if isinstance(x, Tensor):
            key = _unique(path or "root")
            tensors[key] = x.detach().cpu().contiguous().clone()
            return {"__tensor__": key}
        if isinstance(x, np.ndarray):
            key = _unique(path or "root")
            a = np.ascontiguousarray(x)
            tensors[key] = torch.from_numpy(a.view(np.uint8).reshape(-1).copy())
            return {"__ndarray__": key, "dtype": a.dtype.str, "shape": list(a.shape)}
        if isinstance(x, np.generic):
            return enc(x.item(), path)
        if isinstance(x, bool) or x is None or isinstance(x, (int, float, str)):
            return x
        if isinstance(x, tuple):
            return {"__tuple__": [enc(v, f"{path}.{i}") for i, v in enumerate(x)]}
        if isinstance(x, list):
            return [enc(v, f"{path}.{i}") for i, v in enumerate(x)]
        if isinstance(x, dict):
            if all(isinstance(k, str) and not k.startswith("__") for k in x):
                return {k: enc(v, f"{path}.{k}" if path else k) for k, v in x.items()}
            return {
                "__dict__": [
                    [enc(k, f"{path}.k{i}"), enc(v, f"{path}.{i}")] for i, (k, v) in enumerate(x.items())
                ]
            }
        raise VLAError(f"cannot store a {type(x).__name__} at '{path}' in a safetensors train state")

    return tensors, enc(obj, "")


def state_dict_from_safetensors(tensors: dict[str, Tensor], meta: Any) -> Any:
    """Inverse of :func:`state_dict_to_safetensors`."""

    def dec(x: Any) -> Any:
        if isinstance(x, list):
            return [dec(v) for v in x]
        if isinstance(x, dict):
            if "__tensor__" in x:
                return tensors[x["__tensor__"]]
            if "__ndarray__" in x:
                raw = tensors[x["__ndarray__"]].numpy()
                return raw.view(np.dtype(x["dtype"])).reshape(x["shape"]).copy()
            if "__tuple__" in x:
                return tuple(dec(v) for v in x["__tuple__"])
            if "__dict__" in x:
                return {_hashable(dec(k)): dec(v) for k, v in x["__dict__"]}
            return {k: dec(v) for k, v in x.items()}
        return x

    try:
        return dec(meta)
    except KeyError as e:
        raise DataError(f"train state refers to a missing tensor {e}: the checkpoint is corrupt") from None


def _hashable(k: Any) -> Any:
    return tuple(_hashable(v) for v in k) if isinstance(k, (list, tuple)) else k


# ---------------------------------------------------------------- writing
def _write_text(path: Path, text: str) -> None:
    with open(path, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())


def _replace_dir(tmp: Path, final: Path) -> None:
    """Move ``tmp`` to ``final``; an existing ``final`` is moved aside first and deleted after."""
    old = None
    if final.exists() or final.is_symlink():
        old = final.with_name(f".old-{final.name}-{uuid.uuid4().hex[:8]}")
        os.replace(final, old)
    os.replace(tmp, final)
    if old is not None:
        if old.is_symlink() or old.is_file():
            old.unlink()
        else:
            shutil.rmtree(old, ignore_errors=True)


def _point_last(checkpoints_dir: Path, name: str) -> None:
    last = checkpoints_dir / LAST
    tmp = checkpoints_dir / f".last-{uuid.uuid4().hex[:8]}"
    os.symlink(name, tmp)
    if last.exists() and not last.is_symlink():
        _replace_dir(tmp, last)
    else:
        os.replace(tmp, last)


def _own_meta(model: VLAPolicy, step: int) -> dict[str, Any]:
    """The meta.json entries :func:`save_checkpoint` writes itself (``extra_meta`` adds the rest)."""
    return {
        "format": FORMAT,
        "step": int(step),
        "policy": model.name,
        "features": model.features.to_dict(),
        "num_params": model.num_params(),
        "has_token_head": bool(model.has_token_head),
        "chunk_size": model.chunk_size,
    }


def save_checkpoint(
    checkpoints_dir: str | Path,
    model: VLAPolicy,
    *,
    step: int,
    extra_meta: dict[str, Any] | None = None,
    train_state: Any = None,
    update_last: bool = True,
) -> Path:
    """Write ``<checkpoints_dir>/<step:06d>/`` atomically and point ``last`` at it; returns the step dir.

    ``train_state``: anything :func:`state_dict_to_safetensors` takes (e.g. ``{"optimizer":
    opt.state_dict(), "scheduler": sched.state_dict(), "rng": {...}}``); read back with
    :func:`load_train_state`. An existing directory for the same step is replaced.
    """
    from safetensors.torch import save_file

    if getattr(model, "quantized", None):
        raise VLAError("a quantized policy cannot be saved: save the float model and quantize after loading")
    checkpoints_dir = Path(checkpoints_dir)
    checkpoints_dir.mkdir(parents=True, exist_ok=True)
    name = step_dir_name(step)
    tmp = checkpoints_dir / f".tmp-{name}-{os.getpid()}-{uuid.uuid4().hex[:8]}"
    tmp.mkdir()
    try:
        state = {k: v.detach().cpu().contiguous() for k, v in model.state_dict().items()}
        save_file(state, str(tmp / MODEL_FILE), metadata={"format": "pt", "policy": model.name})
        _write_text(tmp / CONFIG_FILE, yaml.safe_dump(model.config.to_dict(), sort_keys=False))
        _write_text(tmp / NORM_FILE, model.normalization.to_json())
        meta = {**_own_meta(model, step), **(extra_meta or {})}
        _write_text(tmp / META_FILE, json.dumps(meta, indent=1))
        if train_state is not None:
            tensors, tmeta = state_dict_to_safetensors(train_state)
            save_file(tensors, str(tmp / TRAIN_STATE_FILE), metadata={"format": "pt"})
            _write_text(tmp / TRAIN_META_FILE, json.dumps(tmeta))
        final = checkpoints_dir / name
        _replace_dir(tmp, final)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if update_last:
        _point_last(checkpoints_dir, name)
    return final


# ---------------------------------------------------------------- reading
def resolve_checkpoint_dir(path: str | Path) -> Path:
    """A step dir (with model.safetensors), checkpoints dir (``last``) or a run dir (``checkpoints/last``)."""
    p = Path(path)
    for cand in (p, p / LAST, p / "checkpoints" / LAST):
        if (cand / MODEL_FILE).is_file() or (cand / META_FILE).is_file():
            return cand.resolve()
    if not p.exists():
        raise DataError(f"checkpoint {p} does not exist")
    raise DataError(
        f"{p} is not a checkpoint: expected {MODEL_FILE} there, in {LAST}/ or in checkpoints/{LAST}/"
    )


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise DataError(f"checkpoint file {path} is missing: the checkpoint is incomplete") from None
    except (OSError, ValueError, UnicodeDecodeError) as e:
        raise DataError(f"checkpoint file {path} is corrupt ({type(e).__name__})") from None


def read_meta(path: str | Path) -> dict[str, Any]:
    """``meta.json`` of the checkpoint at ``path`` (see :func:`resolve_checkpoint_dir`)."""
    d = resolve_checkpoint_dir(path)
    meta = _read_json(d / META_FILE)
    if not isinstance(meta, dict) or "policy" not in meta or "features" not in meta:
        raise DataError(f"checkpoint file {d / META_FILE} lacks 'policy'/'features': not a vla checkpoint")
    return meta


def read_features(path: str | Path) -> PolicyFeatures:
    """The :class:`PolicyFeatures` a checkpoint was trained for."""
    d = resolve_checkpoint_dir(path)
    return PolicyFeatures.from_dict(read_meta(d)["features"], source=str(d / META_FILE))


def load_policy(path: str | Path, device: str | torch.device = "cpu") -> VLAPolicy:
    """Rebuild the policy saved at ``path`` (eval mode, on ``device``) without unpickling anything."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    from vla.policies.factory import make_policy

    d = resolve_checkpoint_dir(path)
    meta = read_meta(d)
    features = PolicyFeatures.from_dict(meta["features"], source=str(d / META_FILE))
    cfg_path = d / CONFIG_FILE
    try:
        cfg = yaml.safe_load(cfg_path.read_text())
    except FileNotFoundError:
        raise DataError(f"checkpoint file {cfg_path} is missing: the checkpoint is incomplete") from None
    except (OSError, yaml.YAMLError, UnicodeDecodeError) as e:
        raise DataError(f"checkpoint file {cfg_path} is corrupt ({type(e).__name__})") from None
    if not isinstance(cfg, dict):
        raise DataError(f"checkpoint file {cfg_path} is not a mapping: the checkpoint is corrupt")
    norm_path = d / NORM_FILE
    try:
        norm = Normalization.from_json(norm_path.read_text(), source=str(norm_path))
    except FileNotFoundError:
        raise DataError(f"checkpoint file {norm_path} is missing: the checkpoint is incomplete") from None
    model = make_policy(cfg, norm, features)
    weights = d / MODEL_FILE
    if not weights.is_file():
        raise DataError(f"checkpoint file {weights} is missing: the checkpoint is incomplete")
    try:
        state = load_file(str(weights), device="cpu")
    except (SafetensorError, OSError, ValueError, RuntimeError) as e:
        raise DataError(f"checkpoint file {weights} is corrupt ({type(e).__name__}: {str(e)[:80]})") from None
    _load_weights(model, state, f"checkpoint file {weights} does not fit its config.yaml")
    return model.to(device).eval()


def _load_weights(model: VLAPolicy, state: dict[str, Tensor], what: str) -> None:
    """``model.load_state_dict(state, strict=True)``; a mismatch is a one-line :class:`DataError`, ``what``
    followed by the first line of torch's explanation."""
    try:
        model.load_state_dict(state, strict=True)
    except RuntimeError as e:
        lines = str(e).strip().splitlines()
        why = lines[1].strip() if len(lines) > 1 else lines[0]
        raise DataError(f"{what} ({why})") from None


def average_checkpoints(
    paths: list[str | Path],
    checkpoints_dir: str | Path,
    *,
    step: int,
    update_last: bool = False,
    overwrite: bool = False,
    weights: list[float] | None = None,
) -> Path:
    """Average the weights of ``paths`` into ``<checkpoints_dir>/<step:06d>/``, a checkpoint that eval
    loads like any other; returns its dir.

    Uniformly by default: checkpoint averaging as fairseq's ``average_checkpoints.py`` or LAWA (the
    latest-weight average of Kaddour 2022) along one run. ``weights`` (one per path, non-negative, not all
    zero; scaled to sum to 1) gives a weighted mean instead, e.g. WiSE-FT (Wortsman et al. 2022): a start
    and its fine-tune (``init_from``, which keeps the start's normalization) mixed as
    ``(1 - alpha) * start + alpha * fine-tune``.

    Every checkpoint must be the same policy: the same config, features and normalization, else a
    one-line :class:`DataError` names the first one that differs, and a checkpoint named twice (two paths
    that resolve to one step dir) is refused the same way. Floating-point tensors are averaged
    in float64 and cast back; any other tensor (integer buffers) must be equal in all of them. The meta
    of the last path is kept (dataset, robot, train, grpo, ...) with ``averaged_from``: the step dirs
    averaged, in order (and ``averaged_weights`` when ``weights`` is given). No train state is written:
    an average is evaluated, not resumed. An existing ``<checkpoints_dir>/<step:06d>/`` is refused (a
    one-line :class:`DataError`, before any checkpoint is read) unless ``overwrite``."""
    if not paths:
        raise DataError("average_checkpoints needs at least one checkpoint")
    mix = _mixing_weights(weights, len(paths))
    _check_new_step_dir(checkpoints_dir, step, overwrite)
    dirs = [resolve_checkpoint_dir(p) for p in paths]
    twice = next((d for i, d in enumerate(dirs) if d in dirs[:i]), None)
    if twice is not None:
        raise DataError(
            f"a checkpoint is named twice ({twice} is the same checkpoint as an earlier entry): "
            "name each one once (weights= gives one more weight)"
        )
    ref_dir = dirs[-1]
    ref = load_policy(ref_dir)
    ref_cfg, ref_norm = ref.config.to_dict(), ref.normalization.to_json()
    ref_meta = read_meta(ref_dir)
    state = ref.state_dict()
    # the uniform mean sums, then divides (as before weights existed: the same bits)
    scale = [1.0] * len(dirs) if weights is None else mix
    totals = {k: v.detach().to(torch.float64) * scale[-1] for k, v in state.items() if v.is_floating_point()}
    for w, d in zip(scale[:-1], dirs[:-1], strict=True):
        m = load_policy(d)
        for what, a, b in (
            ("policy", m.name, ref.name),
            ("config", m.config.to_dict(), ref_cfg),
            ("features", m.features.to_dict(), ref.features.to_dict()),
            ("normalization", m.normalization.to_json(), ref_norm),
        ):
            if a != b:
                raise DataError(
                    f"cannot average {d} with {ref_dir}: their {what} differs "
                    "(average one policy: one run's checkpoints, or a start and its init_from fine-tune)"
                )
        for k, v in m.state_dict().items():
            if k in totals:
                totals[k] += v.detach().to(torch.float64) * w
            elif not torch.equal(v, state[k]):
                raise DataError(f"cannot average {d} with {ref_dir}: their non-float tensor {k} differs")
    with torch.no_grad():
        for k, total in totals.items():
            state[k].copy_((total if weights is not None else total / len(dirs)).to(state[k].dtype))
    own = _own_meta(ref, step)
    extra = {k: v for k, v in ref_meta.items() if k not in own}
    extra["averaged_from"] = [str(d) for d in dirs]
    if weights is not None:
        extra["averaged_weights"] = mix
    return save_checkpoint(checkpoints_dir, ref, step=step, extra_meta=extra, update_last=update_last)


def _mixing_weights(weights: list[float] | None, n: int) -> list[float]:
    """``weights`` scaled to sum to 1 (uniform when None); a one-line DataError for a wrong count, a
    negative or non-finite weight, or all zeros."""
    if weights is None:
        return [1.0 / n] * n
    w = [float(x) for x in weights]
    if len(w) != n:
        raise DataError(f"{len(w)} weights for {n} checkpoints: give one weight per checkpoint")
    if not all(math.isfinite(x) and x >= 0 for x in w) or sum(w) <= 0:
        raise DataError(f"weights {w} must be finite, non-negative and not all zero")
    return [x / sum(w) for x in w]


def unaveraged_checkpoint(path: str | Path, checkpoints_dir: str | Path, *, overwrite: bool = False) -> Path:
    """The raw (not averaged) weights of an ``ema=true`` checkpoint as a checkpoint of their own, in
    ``<checkpoints_dir>/<step:06d>/`` (``last`` untouched); returns its dir. Such a checkpoint holds the EMA
    weights in ``model.safetensors`` and the optimizer's weights in its train state (``model``, kept for
    resume), so this isolates what the averaging does in closed loop: evaluate both. The meta gains
    ``unaveraged_from`` and ``ema: false``; no train state is written. A checkpoint trained without EMA is
    refused with a one-line :class:`DataError`, and so is an existing ``<checkpoints_dir>/<step:06d>/``
    unless ``overwrite``."""
    d = resolve_checkpoint_dir(path)
    meta = read_meta(d)
    _check_new_step_dir(checkpoints_dir, int(meta["step"]), overwrite)
    if not meta.get("ema"):  # refused before the train state (optimizer moments included) is read
        raise DataError(f"{d} was trained without EMA (ema=false): its weights are already the raw ones")
    state = load_train_state(d)
    raw = state.get("model") if isinstance(state, dict) else None
    if raw is None:
        raise DataError(f"{d} has no train state with the raw weights: use a checkpoint written by vla train")
    model = load_policy(d)
    _load_weights(model, raw, f"{d}: the raw weights in its train state do not fit its config.yaml")
    step = int(meta["step"])
    extra = {k: v for k, v in meta.items() if k not in _own_meta(model, step)}
    extra.update(ema=False, unaveraged_from=str(d))
    return save_checkpoint(checkpoints_dir, model, step=step, extra_meta=extra, update_last=False)


def load_train_state(path: str | Path) -> Any | None:
    """The ``train_state`` object saved with the checkpoint at ``path``, or None if it has none."""
    from safetensors import SafetensorError
    from safetensors.torch import load_file

    d = resolve_checkpoint_dir(path)
    tfile, mfile = d / TRAIN_STATE_FILE, d / TRAIN_META_FILE
    if not tfile.exists() and not mfile.exists():
        return None
    meta = _read_json(mfile)
    try:
        tensors = load_file(str(tfile), device="cpu")
    except FileNotFoundError:
        raise DataError(f"checkpoint file {tfile} is missing: the checkpoint is incomplete") from None
    except (SafetensorError, OSError, ValueError, RuntimeError) as e:
        raise DataError(f"checkpoint file {tfile} is corrupt ({type(e).__name__})") from None
    return state_dict_from_safetensors(tensors, meta)
