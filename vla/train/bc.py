"""The behavior-cloning trainer behind ``vla train`` (single process or DDP under torchrun / accelerate).

One update s (0-based) draws this rank's frames ``StepSampler.rows(s)`` (a pure function of the seed
and s), augments the uint8 images with a generator seeded by (seed, s, rank), re-seeds torch's global
RNG the same way (dropout, the CVAE's noise), runs the policy's ``forward(batch)["loss"]`` under
optional bf16 autocast, clips the global gradient norm and steps AdamW + warmup/cosine (+ EMA). A
resumed run therefore repeats an uninterrupted one update for update.

A non-finite loss or gradient norm stops training before the update is applied: the error names the
update and the last checkpoint written (every checkpoint holds weights that only finite updates made).

Checkpoints (rank 0): ``<out>/checkpoints/<step:06d>/`` through ``vla.policies.checkpoint.save_checkpoint``
(weights, policy config, normalization, meta) plus the train state: optimizer, scheduler, RNG states,
sampler position and EMA, as safetensors + JSON (no pickle); ``<out>/checkpoints/last`` points at the
newest.
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from vla.data.dataset import (
    Augmenter,
    ChunkRows,
    StepSampler,
    check_same_scene,
    eval_rows,
    open_chunks,
    split_episodes,
    task_phrasings,
)
from vla.errors import ConfigError, DataError, VLAError
from vla.keys import ACTION_DIM, STATE_DIM
from vla.train.config import TrainConfig
from vla.train.logging import RunLogger, Throughput, TrainProgress, summary_table
from vla.train.optim import EMA, build_optimizer, scaled_lr, warmup_cosine
from vla.train.runtime import (
    Dist,
    autocast,
    init_distributed,
    mix_seed,
    resolve_amp,
    resolve_device,
    seed_step,
    step_generator,
)
from vla.train.state import capture_rng, restore_rng

RUN_ARTIFACTS = ("checkpoints", "config.yaml", "metrics.jsonl", "summary.json", "wandb", "wandb_run_id")
"""What a training run writes into ``out`` (``overwrite=true`` removes exactly these)."""

_AUG_STREAM = 1


class NonFiniteLoss(VLAError):
    """The loss or gradient norm became NaN/inf; training stopped (the message names the update)."""


@dataclass
class TrainResult:
    """What a ``train`` call did. Losses are rank-averaged, one per update of this invocation."""

    out: Path
    start_step: int
    step: int
    train_loss: float | None
    val_loss: float | None
    samples_per_s: float
    seconds: float
    checkpoint: Path | None
    world_size: int = 1
    losses: list[float] = field(default_factory=list)
    num_params: int = 0


def train(cfg: TrainConfig) -> TrainResult:
    """Run (or resume) behavior cloning as configured; returns a ``TrainResult`` on every rank."""
    device = resolve_device(cfg.device, int(os.environ.get("LOCAL_RANK", "0")))
    dist = init_distributed(device)
    try:
        return _Trainer(cfg, device, dist).run()
    finally:
        dist.close()


def prepare_out(out: Path, resume: bool, overwrite: bool) -> None:
    """Refuse an existing run unless resume/overwrite; with overwrite remove the old run's artefacts only."""
    existing = [name for name in RUN_ARTIFACTS if (out / name).exists()]
    if out.exists() and not out.is_dir():
        raise DataError(f"out={out} exists and is not a folder")
    if existing and not (resume or overwrite):
        raise DataError(
            f"out={out} already holds a training run ({', '.join(existing)}): "
            "pass resume=true to continue it or overwrite=true to start over"
        )
    if overwrite:
        for name in existing:
            path = out / name
            if path.is_dir() and not path.is_symlink():
                shutil.rmtree(path)
            else:
                path.unlink()
    out.mkdir(parents=True, exist_ok=True)


class _BatchSource:
    """CPU batches of each update, built in the loop or ahead by ``num_workers`` threads."""

    def __init__(self, ds: ChunkRows, sampler: StepSampler, num_workers: int, pin: bool):
        self.ds, self.sampler, self.pin = ds, sampler, pin
        self.pool = ThreadPoolExecutor(num_workers) if num_workers > 0 else None
        self.ahead = max(1, num_workers)
        self._futures: dict[int, Any] = {}

    def _build(self, step: int) -> dict[str, Any]:
        batch = self.ds.get_batch(self.sampler.rows(step))
        if self.pin:
            batch = {k: (v.pin_memory() if isinstance(v, torch.Tensor) else v) for k, v in batch.items()}
        return batch

    def get(self, step: int, last: int) -> dict[str, Any]:
        if self.pool is None:
            return self._build(step)
        for s in range(step, min(step + self.ahead + 1, last)):
            if s not in self._futures:
                self._futures[s] = self.pool.submit(self._build, s)
        return self._futures.pop(step).result()

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


def _to_device(batch: dict[str, Any], device: torch.device) -> dict[str, Any]:
    if device.type == "cpu":
        return batch
    return {
        k: (v.to(device, non_blocking=True) if isinstance(v, torch.Tensor) else v) for k, v in batch.items()
    }


class _Trainer:
    def __init__(self, cfg: TrainConfig, device: torch.device, dist: Dist):
        self.cfg, self.device, self.dist = cfg, device, dist
        self.out = Path(cfg.out).expanduser().resolve()
        self.ckpt_dir = self.out / "checkpoints"
        self.main = dist.is_main

    # ------------------------------------------------------------------ setup
    def _setup(self) -> None:
        from vla.policies.base import PolicyFeatures
        from vla.policies.factory import make_policy
        from vla.policies.normalize import Normalization

        cfg, dist = self.cfg, self.dist
        t0 = time.perf_counter()
        if cfg.threads > 0:
            torch.set_num_threads(cfg.threads)
        # Denormals made the first CPU steps 10x slower (FACTS.md); numpy then warns once about them.
        warnings.filterwarnings("ignore", message="The value of the smallest subnormal")
        torch.set_flush_denormal(True)
        # Inputs first (nothing is written for a dataset that cannot feed the policy), then the run folder.
        datasets = [Path(d).expanduser() for d in cfg.datasets]
        infos = []
        for dataset in datasets:
            if not (dataset / "meta" / "info.json").is_file():
                raise DataError(
                    f"dataset={dataset} is not a LeRobot dataset (no meta/info.json); run `vla convert`"
                )
            infos.append((dataset, self._check_dataset_fits(dataset)))
        check_same_scene(infos)
        self._main_first(lambda: prepare_out(self.out, cfg.resume, cfg.overwrite))
        resume_dir = self.ckpt_dir / "last" if cfg.resume and (self.ckpt_dir / "last").exists() else None

        # Data: rank 0 builds the frame cache, the others then map it.
        kwargs = dict(
            chunk_size=cfg.chunk_size,
            cache_dir=cfg.cache_dir,
            repo_id=cfg.repo_id,
            driven_chunk=cfg.driven_chunk,
        )
        ds = self._main_first(
            lambda: open_chunks(datasets, cameras=cfg.policy.cameras, progress=cfg.progress, **kwargs),
            lambda: open_chunks(
                datasets, cameras=cfg.policy.cameras, progress=False, build_cache=False, **kwargs
            ),
        )
        self.ds = ds
        self.features = PolicyFeatures(
            cameras=tuple(ds.cameras),
            image_size=ds.image_size,
            state_dim=ds.state_dim,
            action_dim=ds.action_dim,
        )

        n_val = cfg.val_episodes if cfg.val_episodes is not None else int(cfg.val_fraction * ds.num_episodes)
        self.train_eps, self.val_eps = split_episodes(ds.num_episodes, n_val, cfg.seed)
        train_rows = ds.frames_of(self.train_eps)
        self.sampler = StepSampler(
            train_rows,
            cfg.batch_size,
            cfg.seed,
            world_size=dist.world_size,
            rank=dist.rank,
            groups=ds.task_index[train_rows] if cfg.task_balance else None,
        )
        self.val_rows = eval_rows(ds.frames_of(self.val_eps), cfg.val_samples)

        # Model, optimizer, schedule.
        init = None
        if cfg.init_from:  # fine-tuning: the starting policy's weights and its bounds (its tokens' meaning)
            init = self._load_matching(Path(cfg.init_from).expanduser(), "init_from")
            self.normalization = init.normalization
        else:
            self.normalization = Normalization.from_stats(
                ds.stats,
                action_norm=cfg.action_norm,
                source=" + ".join(str(d / "meta" / "stats.json") for d in datasets),
            )
            if cfg.policy.action_frame == "delta":  # bounds of a_k - s over the training chunks
                action_rows, is_pad = ds.chunk_indices(train_rows)
                self.normalization = self.normalization.with_chunk_deltas(
                    ds.states[train_rows], ds.actions[action_rows], ~is_pad
                )
        torch.manual_seed(mix_seed(cfg.seed, 0x1417))
        self.model: nn.Module = make_policy(cfg.policy, self.normalization, self.features).to(self.device)
        if init is not None and resume_dir is None:
            self.model.load_state_dict(init.state_dict())
        del init
        self.model.train()
        self.amp_dtype = resolve_amp(cfg.amp, self.device)
        self.lr = scaled_lr(cfg.lr, dist.world_size, cfg.lr_scaling)
        backbone_lr = (
            None if cfg.backbone_lr is None else scaled_lr(cfg.backbone_lr, dist.world_size, cfg.lr_scaling)
        )
        self.optimizer = build_optimizer(self.model, self.lr, cfg.weight_decay, backbone_lr)
        self.scheduler = warmup_cosine(self.optimizer, cfg.warmup_steps, cfg.steps, cfg.min_lr_ratio)
        self.ema = EMA(self.model, cfg.ema_decay) if cfg.ema else None
        self.augment = Augmenter(
            cfg.augment, [f"observation.images.{c}" for c in cfg.policy.cameras], phrasings=task_phrasings()
        )
        self.start_step = 0
        if resume_dir is not None:
            self.start_step = self._load_resume(resume_dir)
        elif cfg.resume and self.main:
            print(f"resume=true: no checkpoint in {self.ckpt_dir} yet, starting at update 0")
        self.ddp = self._wrap_ddp() if dist.initialized else None
        self.setup_seconds = time.perf_counter() - t0

    def _main_first(self, on_main, on_others=None):
        """Run ``on_main`` on rank 0, then (if it succeeded everywhere) ``on_others`` on the other ranks.

        A ``VLAError`` on rank 0 is raised on every rank (no rank is left waiting at a collective).
        """
        result, error = None, None
        if self.main:
            try:
                result = on_main()
            except VLAError as ex:
                error = ex
        if self.dist.any_failed(error is not None):
            raise error or DataError("rank 0 could not prepare the run (its error is printed above)")
        if on_others is not None:
            if not self.main:
                try:
                    result = on_others()
                except VLAError as ex:
                    error = ex
            if self.dist.any_failed(error is not None):
                raise error or DataError(
                    "another rank could not prepare the run (its error is printed above)"
                )
        return result

    def _check_dataset_fits(self, dataset: Path) -> dict:
        """One-line DataError naming both sides when the dataset cannot feed the configured policy; returns
        its ``meta/info.json``."""
        import json

        from vla.policies.base import PolicyFeatures

        try:
            info = json.loads((dataset / "meta" / "info.json").read_text())
            have = PolicyFeatures.from_lerobot_info(info, source=f"dataset {dataset}")
        except (OSError, ValueError) as ex:
            raise DataError(f"dataset {dataset}: meta/info.json is unreadable ({ex})") from None
        want = PolicyFeatures(
            cameras=tuple(self.cfg.policy.cameras),
            image_size=have.image_size,
            state_dim=STATE_DIM,
            action_dim=ACTION_DIM,
        )
        missing = [c for c in want.cameras if c not in have.cameras]
        problems = []
        if missing:
            problems.append(f"cameras {list(want.cameras)} vs {list(have.cameras)}")
        if have.state_dim != want.state_dim:
            problems.append(f"state_dim {want.state_dim} vs {have.state_dim}")
        if have.action_dim != want.action_dim:
            problems.append(f"action_dim {want.action_dim} vs {have.action_dim}")
        if problems:
            raise DataError(
                f"policy={self.cfg.policy_name} does not fit dataset {dataset}: "
                + "; ".join(problems)
                + " (policy vs dataset)"
            )
        return info

    def _wrap_ddp(self) -> nn.Module:
        from torch.nn.parallel import DistributedDataParallel as DDP

        # Probe one update's graph: parameters that get no gradient need find_unused_parameters.
        batch = _to_device(self.ds.get_batch(self.sampler.rows(self.start_step)), self.device)
        with autocast(self.device, self.amp_dtype):
            loss = self.model(batch)["loss"]
        loss.backward()
        unused = any(p.grad is None for p in self.model.parameters() if p.requires_grad)
        self.model.zero_grad(set_to_none=True)
        ids = [self.device.index] if self.device.type == "cuda" else None
        return DDP(self.model, device_ids=ids, find_unused_parameters=unused)

    # ------------------------------------------------------------------ resume
    def _load_matching(self, ckpt: Path, what: str) -> Any:
        """The policy saved at ``ckpt``, refused (one line) unless its policy config equals this run's and
        its features fit the dataset."""
        from vla.policies.checkpoint import load_policy

        saved = load_policy(ckpt, device="cpu")
        want, have = self.cfg.policy.to_dict(), saved.config.to_dict()
        diff = [k for k in sorted(set(want) | set(have)) if want.get(k) != have.get(k)]
        if diff:
            k = diff[0]
            raise ConfigError(
                f"{what}: policy.{k}={want.get(k)!r} here but {have.get(k)!r} in {ckpt}; "
                "use the same policy config or start a new run"
            )
        saved.features.check_matches(self.features, what=f"dataset {', '.join(map(str, self.ds.roots))}")
        return saved

    def _load_resume(self, ckpt: Path) -> int:
        from vla.policies.checkpoint import load_train_state, read_meta

        ckpt = ckpt.resolve()
        meta = read_meta(ckpt)
        if meta.get("policy") != self.cfg.policy_name:
            raise ConfigError(
                f"resume: {ckpt} holds policy={meta.get('policy')} "
                f"but this run has policy={self.cfg.policy_name}"
            )
        saved = self._load_matching(ckpt, "resume")
        state = load_train_state(ckpt)
        if state is None:
            raise DataError(
                f"resume: {ckpt} has no train state (optimizer, scheduler, RNG); cannot resume exactly"
            )
        step = int(meta["step"])
        if int(state["sampler"]["step"]) != step:
            raise DataError(f"resume: {ckpt} meta step {step} disagrees with its train state")
        self._check_batch_stream(ckpt, state["sampler"])
        weights = saved.state_dict()
        if self.ema is not None:
            if state.get("model") is None:
                raise DataError(f"resume: ema=true but {ckpt} was trained without EMA; resume with ema=false")
            self.ema.module.load_state_dict(weights)
            self.ema.updates = int(state["ema"]["updates"])
            weights = state["model"]
        elif state.get("model") is not None:
            raise DataError(f"resume: {ckpt} was trained with EMA; resume with ema=true")
        self.model.load_state_dict(weights)
        self.optimizer.load_state_dict(_int_keys(state["optimizer"]))
        self.scheduler.load_state_dict(state["scheduler"])
        restore_rng(state["rng"])
        return step

    def _batch_stream(self) -> dict[str, Any]:
        """What decides which frames every update draws, as each checkpoint's train state records it."""
        return {
            "seed": self.cfg.seed,
            "batch_size": self.cfg.batch_size,
            "world_size": self.dist.world_size,
            "task_balance": self.cfg.task_balance,
        }

    def _check_batch_stream(self, ckpt: Path, recorded: dict) -> None:
        """Refuse a resume whose batch stream would differ from the checkpoint's (``_batch_stream``):
        ``resume=true`` continues exactly only when they match (``init_from=`` fine-tunes instead)."""
        from vla.experiment import to_overrides

        recorded = {"task_balance": False, **recorded}  # absent: written before the option
        current = self._batch_stream()
        differ = [k for k, v in current.items() if k in recorded and type(v)(recorded[k]) != v]
        if differ:
            was = to_overrides({k: recorded[k] for k in differ})
            now = to_overrides({k: current[k] for k in differ})
            raise ConfigError(
                f"resume: {ckpt} was trained with {', '.join(was)} but this run has {', '.join(now)}; "
                f"resume with {' '.join(was)} to continue its batch stream, or start a new run "
                "(another out=, or init_from= to fine-tune)"
            )

    # ------------------------------------------------------------------ loop
    def run(self) -> TrainResult:
        t_start = time.perf_counter()
        self._setup()
        cfg, dist = self.cfg, self.dist
        module = self.ddp if self.ddp is not None else self.model
        target = min(cfg.steps, cfg.stop_after) if cfg.stop_after is not None else cfg.steps
        step = self.start_step
        num_params = sum(p.numel() for p in self.model.parameters())
        logger = RunLogger(
            cfg.wandb,
            self.out,
            cfg.to_dict(),
            enabled=self.main,
            resume=cfg.resume,
            start_step=step,
        )
        if self.main:
            from omegaconf import OmegaConf

            from vla.config import save_config

            save_config(OmegaConf.create(cfg.to_dict()), self.out / "config.yaml")
            print(
                f"train {cfg.policy_name} ({num_params / 1e6:.2f}M params) on {self.ds.name}: "
                f"{len(self.train_eps)} train / {len(self.val_eps)} val episodes, "
                f"{self.sampler.pool.size} frames"
                f"{self._balance_note()}; "
                f"updates {step}->{target} of {cfg.steps}, batch {cfg.batch_size} x {dist.world_size}, "
                f"device {self.device}, amp {'bf16' if self.amp_dtype is not None else 'off'}"
            )
        source = _BatchSource(self.ds, self.sampler, cfg.num_workers, pin=self.device.type == "cuda")
        progress = TrainProgress(cfg.steps, start=step, enabled=self.main and cfg.progress)
        meter = Throughput()
        losses: list[float] = []
        interval: dict[str, list[float]] = {}
        last_ckpt = self._last_checkpoint()
        val_loss: float | None = None
        global_batch = self.sampler.global_batch_size
        t_loop, c_loop = time.perf_counter(), time.process_time()
        meter.mark(0)
        try:
            while step < target:
                batch = _to_device(source.get(step, target), self.device)
                batch = self.augment(batch, step_generator(cfg.seed, step, dist.rank, _AUG_STREAM))
                seed_step(cfg.seed, step, dist.rank)
                with autocast(self.device, self.amp_dtype):
                    out = module(batch)
                loss = out["loss"]
                terms = torch.stack([loss.detach().float()] + [v.detach().float() for k, v in _terms(out)])
                terms = dist.all_reduce_mean(terms).cpu()
                loss_value = float(terms[0])
                if not math.isfinite(loss_value):
                    raise NonFiniteLoss(self._nan_message("loss", loss_value, step + 1, last_ckpt))
                self.optimizer.zero_grad(set_to_none=True)
                loss.backward()
                max_norm = cfg.grad_clip if cfg.grad_clip > 0 else float("inf")
                gnorm = float(torch.nn.utils.clip_grad_norm_(self.model.parameters(), max_norm))
                if not math.isfinite(gnorm):
                    raise NonFiniteLoss(self._nan_message("gradient norm", gnorm, step + 1, last_ckpt))
                lr = self.optimizer.param_groups[0]["lr"]
                self.optimizer.step()
                self.scheduler.step()
                if self.ema is not None:
                    self.ema.update(self.model)
                step += 1
                losses.append(loss_value)
                interval.setdefault("loss", []).append(loss_value)
                interval.setdefault("grad_norm", []).append(gnorm)
                for (k, _), v in zip(_terms(out), terms[1:].tolist()):
                    interval.setdefault(k, []).append(v)
                meter.mark((step - self.start_step) * global_batch)

                final = step == target
                if step % cfg.log_every == 0 or final:
                    row = {k: float(np.mean(v)) for k, v in interval.items()}
                    row.update(
                        lr=lr,
                        samples_per_s=meter.rate(),
                        epoch=self.sampler.epoch_of(step),
                        time_s=time.perf_counter() - t_loop,
                        cpu_s=time.process_time() - c_loop,
                    )
                    logger.log(row, step)
                    progress.update(step, loss=row["loss"], lr=lr, samples_s=row["samples_per_s"])
                    interval = {}
                if len(self.val_rows) and ((cfg.val_every and step % cfg.val_every == 0) or final):
                    val = self._validate()
                    val_loss = val["val_loss"]
                    logger.log(val, step)
                if (cfg.save_every and step % cfg.save_every == 0) or final:
                    last_ckpt = self._save(step, train_loss=losses[-1], val_loss=val_loss)
        except BaseException:
            logger.finish()
            raise
        finally:
            progress.close()
            source.close()
        loop_seconds = time.perf_counter() - t_loop
        divergence = dist.max_divergence(self.model)
        done = step - self.start_step
        result = TrainResult(
            out=self.out,
            start_step=self.start_step,
            step=step,
            train_loss=float(np.mean(losses[-max(1, cfg.log_every) :])) if losses else None,
            val_loss=val_loss,
            samples_per_s=done * global_batch / loop_seconds if done else float("nan"),
            seconds=time.perf_counter() - t_start,
            checkpoint=last_ckpt,
            world_size=dist.world_size,
            losses=losses,
            num_params=num_params,
        )
        summary = {
            "policy": cfg.policy_name,
            "step": result.step,
            "updates_this_run": done,
            "train_loss": result.train_loss,
            "val_loss": result.val_loss,
            "samples_per_s": result.samples_per_s,
            "seconds": result.seconds,
            "setup_seconds": self.setup_seconds,
            "world_size": dist.world_size,
            "device": str(self.device),
            "amp": "bf16" if self.amp_dtype is not None else "off",
            "effective_batch": global_batch,
            "ddp_max_param_divergence": divergence,
            "num_params": num_params,
            "checkpoint": str(last_ckpt) if last_ckpt else None,
        }
        logger.summary(summary)
        logger.finish()
        if self.main:
            from vla.data.atomic import atomic_write_json

            atomic_write_json(self.out / "summary.json", summary)
            summary_table(f"vla train {cfg.policy_name}: {self.out}", summary)
        dist.barrier()
        return result

    def _nan_message(self, what: str, value: float, step: int, last: Path | None) -> str:
        kept = f"last good checkpoint {last}" if last else "no checkpoint was written yet"
        return (
            f"{what} is {value} at update {step}: training stopped ({kept}); lower lr, enable grad_clip "
            "or check the dataset"
        )

    def _balance_note(self) -> str:
        """`` drawn task-balanced (N tasks: f1, f2, ... frames)`` when ``task_balance`` is on, else ``""``."""
        counts = self.sampler.group_sizes
        if not counts:
            return ""
        return f" drawn task-balanced ({len(counts)} tasks: {', '.join(map(str, counts))} frames)"

    def _last_checkpoint(self) -> Path | None:
        last = self.ckpt_dir / "last"
        return last.resolve() if last.exists() else None

    @torch.no_grad()
    def _validate(self) -> dict[str, float]:
        """Loss over the fixed held-out frames (eval mode, no augmentation; the EMA weights when enabled)."""
        model = self.ema.module if self.ema is not None else self.model
        was_training = model.training
        model.eval()
        rows = self.val_rows[self.dist.rank :: self.dist.world_size]
        sums: dict[str, float] = {}
        count = 0
        bs = self.cfg.batch_size
        for i in range(0, len(rows), bs):
            chunk = rows[i : i + bs]
            batch = _to_device(self.ds.get_batch(chunk), self.device)
            seed_step(self.cfg.seed, -1 - i, self.dist.rank)
            with autocast(self.device, self.amp_dtype):
                out = model(batch)
            for k, v in [("loss", out["loss"]), *_terms(out)]:
                sums[k] = sums.get(k, 0.0) + float(v.detach().float()) * len(chunk)
            count += len(chunk)
        keys = sorted(sums)
        t = torch.tensor([count] + [sums[k] for k in keys], dtype=torch.float64)
        if self.dist.initialized:
            t = t.to(self.device) if self.device.type == "cuda" else t
            self.dist.all_reduce_sum(t)
            t = t.cpu()
        if was_training:
            model.train()
        n = max(float(t[0]), 1.0)
        return {f"val_{k}": float(v) / n for k, v in zip(keys, t[1:].tolist())}

    def _save(self, step: int, train_loss: float, val_loss: float | None) -> Path | None:
        from vla.policies.checkpoint import save_checkpoint

        last = None
        if self.main:
            state = {
                "optimizer": self.optimizer.state_dict(),
                "scheduler": self.scheduler.state_dict(),
                "rng": capture_rng(),
                "sampler": {"step": step, **self._batch_stream()},
                "ema": None if self.ema is None else {"decay": self.ema.decay, "updates": self.ema.updates},
                "model": None if self.ema is None else self.model.state_dict(),
            }
            to_save = self.ema.module if self.ema is not None else self.model
            extra = {
                "dataset": str(self.ds.roots[0]),
                # what eval checks the environment against, kept with the weights so that the check
                # holds where the dataset is not (a checkpoint handed to another machine)
                "robot": self.ds.robot,
                "fps": self.ds.fps,
                **({"datasets": [str(r) for r in self.ds.roots]} if len(self.ds.roots) > 1 else {}),
                "train_loss": train_loss,
                "val_loss": val_loss,
                "ema": self.ema is not None,
                "train": {
                    "steps": self.cfg.steps,
                    "batch_size": self.cfg.batch_size,
                    "world_size": self.dist.world_size,
                    "seed": self.cfg.seed,
                    "lr": self.lr,
                    "chunk_size": self.cfg.chunk_size,
                    "action_norm": self.cfg.action_norm,
                },
            }
            last = save_checkpoint(self.ckpt_dir, to_save, step=step, extra_meta=extra, train_state=state)
        self.dist.barrier()
        return Path(last) if last is not None else self._last_checkpoint()


def _terms(out: dict[str, torch.Tensor]) -> list[tuple[str, torch.Tensor]]:
    """The policy's logged scalar terms besides ``loss`` (sorted by name)."""
    return [
        (k, v)
        for k, v in sorted(out.items())
        if k != "loss" and isinstance(v, torch.Tensor) and v.numel() == 1
    ]


def _int_keys(opt_state: dict) -> dict:
    """Optimizer ``state`` keys back to ints (JSON metadata may have turned them into strings)."""
    state = opt_state.get("state", {})
    return {**opt_state, "state": {int(k): v for k, v in state.items()}}


def config_for(cfg: TrainConfig, **changes: Any) -> TrainConfig:
    """A copy of ``cfg`` with ``changes`` applied and validated (for scripts and tests)."""
    return dataclasses.replace(cfg, **changes)
