"""GRPO for token policies: group-relative advantages, dynamic filtering, a clipped objective, the loop.

One iteration (``vla grpo``):

1. Sample G groups. Group q of iteration ``it`` starts from env seed ``group_seed(seed, it, q)`` (>= 1e6,
   so disjoint from collect's ``0 + i`` and eval's default ``100000 + i``) on task ``task_for_episode(task,
   q)``; its n rollouts share that initial state and differ in the token sampling (rollout m's generator
   seed: ``rollout_seed(seed, it, q, m)``). Rollouts run the shared episode loop
   (``vla.rollout.runner.run_episode``) over the shared worker pool with the chunk executor keeping, per
   policy call, the observation and the sampled tokens + behaviour log-probs (``SamplingPolicy``).
2. Reward = task success (0 / 1). Advantage A = (R - group mean) / (group std + eps) (population std),
   given to every executed token of the rollout. Groups whose rewards are all equal carry no signal and
   are dropped (dynamic filtering, DAPO); replacements are sampled (q = G, G+1, ...) until G groups are
   kept or ``group_budget`` groups have been sampled this iteration.
3. ``epochs`` passes over the kept chunks in shuffled minibatches of the clipped surrogate (asymmetric
   clip ``[1 - clip_low, 1 + clip_high]``) averaged per rollout then over rollouts (``loss_agg=rollout``,
   GRPO's 1/|o_i| form: every rollout weighs its advantage whatever its length) or over all executed
   tokens (``loss_agg=token``, DAPO's form, where a failed rollout that runs to the step limit outweighs
   a short success and the net push-down on sampled tokens flattens the policy), plus
   ``kl_coef`` x KL(current || frozen initial policy) (k3 estimator); AdamW, gradient-norm clipping, the
   learning rate constant or decayed linearly over ``lr_decay_iterations`` (:func:`learning_rate`).
4. Save a checkpoint (same layout as ``vla train``: ``<out>/checkpoints/<iteration:06d>`` + ``last``; eval
   loads it) with the optimizer + RNG state; append a line to ``<out>/metrics.jsonl``.

Log-probabilities are natural logs of the per-(step, DOF) token probabilities under softmax(logits / T).
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import torch

from vla.errors import ConfigError, DataError, VLAError
from vla.train.runtime import mix_seed

if TYPE_CHECKING:
    from vla.rollout.runner import EpisodeResult
    from vla.stages.grpo import GRPOConfig

GROUP_SEED_BASE = 1_000_000
"""GRPO env seeds are GROUP_SEED_BASE + (a 30-bit hash of (seed, iteration, group)): never eval's
default 100000 + i (i < 900000) nor collect's 0 + i."""

RUN_ARTIFACTS = ("checkpoints", "config.yaml", "metrics.jsonl", "summary.json", "wandb", "wandb_run_id")


# ----------------------------------------------------------------------------------------------------
# seeds


def group_seed(seed: int, iteration: int, group: int) -> int:
    """The env seed of group ``group`` (0-based, counting resampled groups) of ``iteration``."""
    return GROUP_SEED_BASE + mix_seed(seed, iteration, group, 1) % (1 << 30)


def rollout_seed(seed: int, iteration: int, group: int, member: int) -> int:
    """The token-sampling generator seed of rollout ``member`` of a group."""
    return mix_seed(seed, iteration, group, member, 2) % (1 << 62)


# ----------------------------------------------------------------------------------------------------
# advantages, filtering, loss


def learning_rate(lr: float, iteration: int, decay_iterations: int | None, min_ratio: float = 0.0) -> float:
    """The learning rate of GRPO ``iteration`` (1-based): ``lr`` when ``decay_iterations`` is None, else
    linear from ``lr`` at iteration 1 to ``min_ratio * lr`` at iteration ``decay_iterations + 1``, held
    there. A function of the iteration alone, so a resumed run continues the same schedule."""
    if decay_iterations is None:
        return float(lr)
    frac = min(1.0, max(0, int(iteration) - 1) / int(decay_iterations))
    return float(lr) * (1.0 - (1.0 - float(min_ratio)) * frac)


def group_advantages(rewards: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """(G, n) rewards -> (G, n) advantages (R - mean_g) / (std_g + eps), population std per group row."""
    r = np.asarray(rewards, dtype=np.float64)
    if r.ndim != 2 or r.shape[1] < 2:
        raise ConfigError(f"rewards must be (groups, group_size >= 2), got shape {r.shape}")
    mean = r.mean(axis=1, keepdims=True)
    std = r.std(axis=1, keepdims=True)
    return (r - mean) / (std + eps)


def informative_groups(rewards: np.ndarray) -> np.ndarray:
    """(G,) bool: True for groups whose rewards are not all equal (dynamic filtering keeps these)."""
    r = np.asarray(rewards, dtype=np.float64)
    return r.max(axis=1) > r.min(axis=1)


KL_LOG_RATIO_CLAMP = 20.0
"""Bound on |log p_ref - log p| per token inside the k3 KL estimate (nats)."""
KL_TOKEN_CLAMP = 10.0
"""Bound on one token's k3 KL estimate (nats), as verl's ``low_var_kl``."""


@dataclass
class LossStats:
    """Detached statistics of one clipped-loss evaluation (means over the masked tokens)."""

    loss: float
    policy_loss: float
    kl: float
    clip_fraction: float
    approx_kl_behaviour: float
    ratio_mean: float


def clipped_loss(
    logp: torch.Tensor,
    logp_old: torch.Tensor,
    advantages: torch.Tensor,
    mask: torch.Tensor,
    clip_low: float = 0.2,
    clip_high: float = 0.28,
    kl_coef: float = 0.0,
    logp_ref: torch.Tensor | None = None,
    weights: torch.Tensor | None = None,
) -> tuple[torch.Tensor, LossStats]:
    """The PPO/DAPO clipped surrogate over per-token log-probs.

    logp (B, k, A): current log-probs (differentiable); logp_old: behaviour log-probs recorded at rollout
    time; advantages (B,): one per chunk (its rollout's); mask (B, k, A) or (B, k) bool: executed tokens.
    ratio = exp(logp - logp_old); per token -min(ratio A, clip(ratio, 1 - clip_low, 1 + clip_high) A).
    The loss is the mean over masked tokens, weighted per chunk by ``weights`` (B,) when given (None: all
    1, token-level normalization; 1 / its rollout's executed tokens: the per-rollout mean), plus kl_coef
    x the mean k3 estimate of KL(current || ref): k3 = exp(d) - d - 1 with d = ref - logp, bounded as
    verl's ``low_var_kl`` (d clamped to +-KL_LOG_RATIO_CLAMP, k3 to KL_TOKEN_CLAMP), because a token the
    current policy has all but ruled out gives exp(d) ~ 1e7 unbounded and swamps the mean (seen in a CPU
    run). clip_fraction: masked tokens whose clipped term is the active (smaller) one and differs from the
    unclipped one.
    """
    if mask.ndim == logp.ndim - 1:
        mask = mask.unsqueeze(-1).expand_as(logp)
    m = mask.to(logp.dtype)
    if weights is not None:
        m = m * weights.to(logp.dtype).reshape(-1, *([1] * (logp.ndim - 1)))
    denom = m.sum().clamp_min(1.0 if weights is None else 1e-12)
    adv = advantages.to(logp.dtype).reshape(-1, *([1] * (logp.ndim - 1)))
    log_ratio = logp - logp_old
    ratio = torch.exp(log_ratio)
    unclipped = ratio * adv
    clipped = torch.clamp(ratio, 1.0 - clip_low, 1.0 + clip_high) * adv
    per_token = -torch.minimum(unclipped, clipped)
    policy_loss = (per_token * m).sum() / denom
    kl = torch.zeros((), dtype=logp.dtype, device=logp.device)
    if logp_ref is not None:
        d = (logp_ref - logp).clamp(-KL_LOG_RATIO_CLAMP, KL_LOG_RATIO_CLAMP)
        kl = ((torch.expm1(d) - d).clamp(max=KL_TOKEN_CLAMP) * m).sum() / denom
    loss = policy_loss + kl_coef * kl if kl_coef else policy_loss
    with torch.no_grad():
        is_clipped = (clipped < unclipped) & (clipped != unclipped)
        stats = LossStats(
            loss=float(loss.detach()),
            policy_loss=float(policy_loss.detach()),
            kl=float(kl.detach()),
            clip_fraction=float((is_clipped.to(logp.dtype) * m).sum() / denom),
            approx_kl_behaviour=float(((-log_ratio) * m).sum() / denom),
            ratio_mean=float((ratio * m).sum() / denom),
        )
    return loss, stats


# ----------------------------------------------------------------------------------------------------
# the rollout policy (built inside the rollout workers)


class SamplingPolicy:
    """A token checkpoint that samples its chunks: ``predict_chunk`` draws tokens at ``temperature`` with
    a generator seeded by ``reset(seed)`` (the rollout's policy seed) and exposes the tokens (k, 31)
    int64 and their behaviour log-probs (k, 31) float32 through ``chunk_info()``. Actions in radians."""

    def __init__(self, learned: Any, temperature: float) -> None:
        self.learned = learned
        self.temperature = float(temperature)
        self.chunk_size = learned.chunk_size
        self._gen = torch.Generator()
        self._info: dict[str, Any] = {}

    def reset(self, seed: int | None = None) -> None:
        self._gen.manual_seed(int(seed or 0))
        self._info = {}

    def predict_chunk(self, observation: Mapping[str, Any]) -> np.ndarray:
        actions, tokens, logp = self.learned.sample_chunk(observation, self.temperature, self._gen)
        self._info = {"tokens": tokens, "logprobs": logp}
        return actions

    def chunk_info(self) -> dict[str, Any]:
        return dict(self._info)


def sampling_policy(
    env: Any, checkpoint: str, temperature: float = 1.0, num_threads: int | None = 1, device: str = "cpu"
) -> SamplingPolicy:
    """The rollout workers' factory (``PolicySpec("vla.train.grpo:sampling_policy", {...})``)."""
    from vla.policies.base import LearnedPolicy
    from vla.policies.checkpoint import load_policy

    model = load_policy(checkpoint, device=device)
    if not getattr(model, "has_token_head", False):
        raise DataError(f"{checkpoint} has no token head: GRPO needs policy=token or policy=tiny head=tokens")
    return SamplingPolicy(LearnedPolicy(model, device=device, num_threads=num_threads), temperature)


# ----------------------------------------------------------------------------------------------------
# batches of executed chunks


@dataclass
class ChunkBatch:
    """The executed chunks of the kept rollouts, flattened: observations (numpy, as the env gave them),
    tokens (N, k, A) int64, logp_old (N, k, A) float32 behaviour log-probs, mask (N, k) bool executed rows,
    advantages (N,) float32 (their rollout's), rollout_rows (N,) int64: executed rows of the chunk's whole
    rollout (its length in control steps)."""

    observations: list[dict[str, Any]]
    tokens: np.ndarray
    logp_old: np.ndarray
    mask: np.ndarray
    advantages: np.ndarray
    rollout_rows: np.ndarray

    def __len__(self) -> int:
        return len(self.observations)

    def weights(self, loss_agg: str) -> np.ndarray:
        """(N,) float32 per-chunk token weights of ``clipped_loss``: ``token`` all 1; ``rollout``
        1 / rollout_rows (each rollout's tokens sum to one rollout's worth)."""
        if loss_agg == "token":
            return np.ones(len(self), np.float32)
        if loss_agg == "rollout":
            return (1.0 / np.maximum(self.rollout_rows, 1)).astype(np.float32)
        from vla.stages.grpo import LOSS_AGGS

        raise ConfigError(f"unknown loss_agg {loss_agg!r}: use one of {', '.join(LOSS_AGGS)}")


def chunk_batch(results: Sequence[EpisodeResult], advantages: Sequence[float]) -> ChunkBatch:
    """Every executed chunk of ``results`` with its rollout's advantage (chunks with no executed row are
    skipped). Needs the executor's records with observations and ``tokens`` / ``logprobs`` info."""
    obs, toks, lps, masks, advs, rows = [], [], [], [], [], []
    for res, a in zip(results, advantages):
        n_rows = int(sum(int(rec.executed_mask.sum()) for rec in res.chunks))
        for rec in res.chunks:
            mask = rec.executed_mask
            if not mask.any():
                continue
            if rec.observation is None or "tokens" not in rec.info or "logprobs" not in rec.info:
                raise VLAError("GRPO rollouts must record observations, tokens and log-probs per chunk")
            obs.append(rec.observation)
            toks.append(np.asarray(rec.info["tokens"], dtype=np.int64))
            lps.append(np.asarray(rec.info["logprobs"], dtype=np.float32))
            masks.append(mask)
            advs.append(float(a))
            rows.append(n_rows)
    if not obs:
        return ChunkBatch(
            [],
            np.zeros((0, 0, 0), np.int64),
            np.zeros((0, 0, 0), np.float32),
            np.zeros((0, 0), bool),
            np.zeros((0,), np.float32),
            np.zeros((0,), np.int64),
        )
    return ChunkBatch(
        obs,
        np.stack(toks),
        np.stack(lps),
        np.stack(masks),
        np.asarray(advs, np.float32),
        np.asarray(rows, np.int64),
    )


# ----------------------------------------------------------------------------------------------------
# the loop


@dataclass
class IterationRollouts:
    """What one iteration's sampling produced: every rollout (kept or not), the kept groups' rollouts
    with their advantages, and counts."""

    results: list[EpisodeResult]
    kept: list[EpisodeResult]
    advantages: list[float]
    groups_sampled: int
    groups_kept: int


class GRPOTrainer:
    """Runs ``GRPOConfig``: build (or resume) the model, optimizer and frozen reference, then iterate."""

    def __init__(self, cfg: GRPOConfig) -> None:
        self.cfg = cfg
        self.out = Path(cfg.out)
        self.ckpt_dir = self.out / "checkpoints"

    # ------------------------------------------------------------------ setup
    def _prepare(self) -> int:
        """Check the checkpoint, the output folder; build model/optimizer; returns the start iteration."""
        from vla.eval.policies import PolicyLoader, check_fits
        from vla.policies.checkpoint import load_policy, read_meta, resolve_checkpoint_dir
        from vla.train.optim import build_optimizer

        cfg = self.cfg
        src = resolve_checkpoint_dir(cfg.checkpoint)
        self.source_meta = read_meta(src)
        if not self.source_meta.get("has_token_head", False):
            raise DataError(
                f"checkpoint {src} (policy {self.source_meta.get('policy')}) has no token head: GRPO needs "
                "a token checkpoint (vla train policy=token, or policy=tiny policy.head=tokens)"
            )
        loaded = PolicyLoader(checkpoint=str(src), num_threads=None).load()
        check_fits(
            loaded, list(cfg.sim.cameras), cfg.sim.image_size, cfg.robot.name, 1.0 / cfg.sim.control_dt
        )
        del loaded
        self.source = src
        start = 0
        existing = [n for n in RUN_ARTIFACTS if (self.out / n).exists()]
        if self.out.exists() and not self.out.is_dir():
            raise DataError(f"out={self.out} exists and is not a folder")
        resume_from = None
        if cfg.resume and (self.ckpt_dir / "last").exists():
            resume_from = resolve_checkpoint_dir(self.ckpt_dir / "last")
        elif existing and not cfg.overwrite and not cfg.resume:
            raise DataError(
                f"out={self.out} already holds a GRPO run ({', '.join(existing)}): pass resume=true to "
                "continue it or overwrite=true to start over"
            )
        if cfg.overwrite and not cfg.resume:
            import shutil

            for name in existing:
                p = self.out / name
                shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()
        self.out.mkdir(parents=True, exist_ok=True)

        torch.manual_seed(mix_seed(cfg.seed, 0, 0, 0))
        self.model = load_policy(src, device=cfg.device)
        self.ref = load_policy(src, device=cfg.device).eval()
        for p in self.ref.parameters():
            p.requires_grad_(False)
        self.optimizer = build_optimizer(self.model, cfg.lr, cfg.weight_decay)
        if resume_from is not None:
            start = self._load_resume(resume_from)
        (self.out / "config.yaml").write_text(json.dumps(_config_json(cfg), indent=2) + "\n")
        return start

    def _load_resume(self, ckpt: Path) -> int:
        from vla.policies.checkpoint import load_policy, load_train_state, read_meta
        from vla.train.bc import _int_keys
        from vla.train.state import restore_rng

        meta = read_meta(ckpt)
        grpo = meta.get("grpo") or {}
        if grpo.get("source") != str(self.source):
            raise ConfigError(
                f"resume: {ckpt} continues GRPO from {grpo.get('source')} but checkpoint={self.source}; "
                "pass the same checkpoint or start a new out"
            )
        state = load_train_state(ckpt)
        if state is None:
            raise DataError(f"resume: {ckpt} has no train state (optimizer, RNG); cannot resume exactly")
        self.model.load_state_dict(load_policy(ckpt, device=self.cfg.device).state_dict())
        self.optimizer.load_state_dict(_int_keys(state["optimizer"]))
        restore_rng(state["rng"])
        return int(meta["step"])

    def _rollout_spec(self):
        from vla.rollout.workers import PolicySpec, RolloutSpec

        cfg = self.cfg
        return RolloutSpec(
            sim=cfg.sim,
            robot=cfg.robot,
            task=cfg.task,
            condition=cfg.condition,
            policy=PolicySpec("vla.train.grpo:sampling_policy", self._policy_options(self.source)),
            executor=cfg.executor,
            record_chunks=True,
            keep_observations=True,
            torch_threads=cfg.threads,
        )

    def _policy_options(self, ckpt: Path | str) -> dict[str, Any]:
        return {"checkpoint": str(ckpt), "temperature": self.cfg.temperature, "num_threads": self.cfg.threads}

    # ------------------------------------------------------------------ sampling
    def sample(self, pool: Any, iteration: int, weights: Path) -> IterationRollouts:
        """Sample groups (with dynamic-filtering resampling) from the weights at ``weights``."""
        from vla.rollout.workers import EpisodeJob, PolicySpec, RolloutProgress
        from vla.sim.tasks import task_for_episode

        cfg = self.cfg
        n = cfg.group_size
        pspec = PolicySpec("vla.train.grpo:sampling_policy", self._policy_options(weights))
        results: list[EpisodeResult] = []
        kept: list[EpisodeResult] = []
        advs: list[float] = []
        q_next, n_kept = 0, 0
        while n_kept < cfg.groups and q_next < cfg.budget:
            want = min(cfg.groups - n_kept, cfg.budget - q_next)
            qs = list(range(q_next, q_next + want))
            q_next += want
            jobs = [
                EpisodeJob(
                    index=q * n + m,
                    seed=group_seed(cfg.seed, iteration, q),
                    task=task_for_episode(cfg.task, q),
                    max_steps=cfg.max_steps,
                    policy=pspec,
                    policy_seed=rollout_seed(cfg.seed, iteration, q, m),
                )
                for q in qs
                for m in range(n)
            ]
            got = []
            bar = RolloutProgress(len(jobs), f"iteration {iteration + 1} rollouts", cfg.progress)
            try:
                for r in pool.imap(jobs):
                    got.append(r)
                    bar.advance(r)
            finally:
                bar.stop()
            got.sort(key=lambda r: r.index)
            results.extend(got)
            rewards = np.array([[float(r.success) for r in got[i * n : (i + 1) * n]] for i in range(len(qs))])
            adv = group_advantages(rewards, cfg.eps)
            keep = informative_groups(rewards)
            for i in np.flatnonzero(keep):
                if n_kept >= cfg.groups:
                    break
                kept.extend(got[i * n : (i + 1) * n])
                advs.extend(adv[i].tolist())
                n_kept += 1
        return IterationRollouts(results, kept, advs, q_next, n_kept)

    # ------------------------------------------------------------------ update
    def learning_rate(self, iteration: int) -> float:
        """The learning rate of 0-based ``iteration`` (row ``iteration + 1``), per ``learning_rate``."""
        cfg = self.cfg
        return learning_rate(cfg.lr, iteration + 1, cfg.lr_decay_iterations, cfg.lr_min_ratio)

    def update(self, batch: ChunkBatch, iteration: int) -> dict[str, float]:
        """``epochs`` passes of minibatch clipped-loss updates at the scheduled learning rate of 0-based
        ``iteration``; returns averaged statistics."""
        from vla.policies.base import collate_observations

        cfg = self.cfg
        stats = {"loss": 0.0, "clip_fraction": 0.0, "kl": 0.0, "approx_kl_behaviour": 0.0, "grad_norm": 0.0}
        if len(batch) == 0:
            return {k: float("nan") if k != "updates" else 0 for k in stats} | {"updates": 0}
        device = torch.device(cfg.device)
        cams = list(self.model.config.cameras)
        self.model.eval()  # dropout off: the recomputed log-probs match the rollout's at ratio 1

        def obs_batch(idx: np.ndarray) -> dict[str, Any]:
            return collate_observations([batch.observations[i] for i in idx], device=device, cameras=cams)

        mb = cfg.minibatch_size
        all_idx = np.arange(len(batch))
        parts = []  # the frozen initial policy's log-probs: the KL penalty / the reported KL
        with torch.no_grad():
            for s in range(0, len(batch), mb):
                idx = all_idx[s : s + mb]
                tok = torch.from_numpy(batch.tokens[idx]).to(device)
                parts.append(self.ref.log_probs(obs_batch(idx), tok, cfg.temperature))
        ref_lp = torch.cat(parts)
        weights = torch.from_numpy(batch.weights(cfg.loss_agg))
        for group in self.optimizer.param_groups:
            group["lr"] = self.learning_rate(iteration)
        gen = torch.Generator().manual_seed(mix_seed(cfg.seed, iteration, 3))
        count = 0
        for _epoch in range(cfg.epochs):
            order = torch.randperm(len(batch), generator=gen).numpy()
            for s in range(0, len(batch), mb):
                idx = order[s : s + mb]
                tokens = torch.from_numpy(batch.tokens[idx]).to(device)
                logp = self.model.log_probs(obs_batch(idx), tokens, cfg.temperature)
                loss, st = clipped_loss(
                    logp,
                    torch.from_numpy(batch.logp_old[idx]).to(device),
                    torch.from_numpy(batch.advantages[idx]).to(device),
                    torch.from_numpy(batch.mask[idx]).to(device),
                    cfg.clip_low,
                    cfg.clip_high,
                    cfg.kl_coef,
                    ref_lp[torch.from_numpy(idx)],
                    weights[torch.from_numpy(idx)].to(device),
                )
                if not torch.isfinite(loss):
                    raise VLAError(f"GRPO loss became {float(loss)} at iteration {iteration}: lower lr")
                self.optimizer.zero_grad(set_to_none=True)
                loss.backward()
                gn = torch.nn.utils.clip_grad_norm_(self.model.parameters(), cfg.max_grad_norm)
                self.optimizer.step()
                count += 1
                stats["loss"] += st.loss
                stats["clip_fraction"] += st.clip_fraction
                stats["kl"] += st.kl
                stats["approx_kl_behaviour"] += st.approx_kl_behaviour
                stats["grad_norm"] += float(gn)
        return {k: v / count for k, v in stats.items()} | {"updates": count}

    # ------------------------------------------------------------------ save
    def save(self, iteration: int, row: dict[str, Any]) -> Path:
        from vla.policies.checkpoint import save_checkpoint
        from vla.train.state import capture_rng

        extra = {k: self.source_meta[k] for k in ("dataset", "train") if k in self.source_meta}
        # fine-tuned in this environment (load_fitting checked that the source fits it)
        extra["robot"] = self.source_meta.get("robot") or self.cfg.robot.name
        extra["fps"] = self.source_meta.get("fps") or 1.0 / self.cfg.sim.control_dt
        extra["grpo"] = {
            "source": str(self.source),
            "iteration": iteration,
            "seed": self.cfg.seed,
            "success_rate": row.get("success_rate"),
        }
        state = {"optimizer": self.optimizer.state_dict(), "rng": capture_rng(), "iteration": iteration}
        return Path(
            save_checkpoint(self.ckpt_dir, self.model, step=iteration, extra_meta=extra, train_state=state)
        )

    # ------------------------------------------------------------------ run
    def run(self) -> dict[str, Any]:
        from rich.console import Console

        from vla.rollout.workers import RolloutPool
        from vla.train.logging import RunLogger, summary_table

        cfg = self.cfg
        start = self._prepare()
        logger = RunLogger(
            cfg.wandb, self.out, _config_json(cfg), resume=start > 0, start_step=start, job_type="grpo"
        )
        print(
            f"grpo: {self.source} on {cfg.task.name}, iterations {start}->{cfg.iterations}, "
            f"{cfg.groups} groups x {cfg.group_size} rollouts (budget {cfg.budget} groups), "
            f"T={cfg.temperature}, loss_agg={cfg.loss_agg}, "
            f"{cfg.workers} worker(s) -> {self.out}"
        )
        rows: list[dict[str, Any]] = []
        t_run = time.perf_counter()
        weights = (self.ckpt_dir / "last").resolve() if start > 0 else self.source
        console = Console()
        try:
            with RolloutPool(self._rollout_spec(), workers=cfg.workers) as pool:
                for it in range(start, cfg.iterations):
                    t0 = time.perf_counter()
                    ro = self.sample(pool, it, weights)
                    t_sampled = time.perf_counter()
                    batch = chunk_batch(ro.kept, ro.advantages)
                    upd = self.update(batch, it)
                    t_updated = time.perf_counter()
                    sr = float(np.mean([r.success for r in ro.results])) if ro.results else 0.0
                    row = {
                        "iteration": it + 1,
                        "success_rate": sr,
                        "rollouts": len(ro.results),
                        "groups_sampled": ro.groups_sampled,
                        "groups_kept": ro.groups_kept,
                        "mean_abs_advantage": float(np.mean(np.abs(ro.advantages))) if ro.advantages else 0.0,
                        "chunks": len(batch),
                        "clip_fraction": upd["clip_fraction"],
                        "kl": upd["kl"],
                        "approx_kl_behaviour": upd["approx_kl_behaviour"],
                        "loss": upd["loss"],
                        "grad_norm": upd["grad_norm"],
                        "updates": upd["updates"],
                        "lr": self.learning_rate(it),
                    }
                    weights = self.save(it + 1, row)
                    row["seconds"] = time.perf_counter() - t0
                    row["rollout_seconds"] = t_sampled - t0  # where an iteration's time goes
                    row["update_seconds"] = t_updated - t_sampled
                    logger.log(row, step=it + 1)
                    rows.append(row)
                    console.print(
                        f"iteration {it + 1}/{cfg.iterations}: success {sr:.3f} of {len(ro.results)}, "
                        f"groups kept {ro.groups_kept}/{ro.groups_sampled}, clip {upd['clip_fraction']:.3f}, "
                        f"kl {upd['kl']:.2e}, {row['seconds']:.1f} s"
                    )
        finally:
            logger.finish()
        summary = {
            "iterations": cfg.iterations,
            "ran": len(rows),
            "first_success_rate": rows[0]["success_rate"] if rows else None,
            "last_success_rate": rows[-1]["success_rate"] if rows else None,
            "mean_groups_kept": float(np.mean([r["groups_kept"] for r in rows])) if rows else None,
            "rollouts": int(sum(r["rollouts"] for r in rows)),
            "seconds": time.perf_counter() - t_run,
            "checkpoint": str((self.ckpt_dir / "last").resolve())
            if (self.ckpt_dir / "last").exists()
            else None,
        }
        tmp = self.out / ".summary.json.tmp"
        tmp.write_text(json.dumps(summary, indent=2) + "\n")
        tmp.replace(self.out / "summary.json")
        summary_table("grpo", summary, enabled=True)
        return summary


def _config_json(cfg: Any) -> dict[str, Any]:
    return json.loads(json.dumps(dataclasses.asdict(cfg), default=str))


def train_grpo(cfg: GRPOConfig) -> dict[str, Any]:
    """Run (or resume) GRPO as configured; returns the summary (also ``<out>/summary.json``)."""
    return GRPOTrainer(cfg).run()
