"""Paired comparison of eval runs on the same seeds, and the scenes their episodes were drawn in.

Two runs of ``vla eval`` with the same ``seed`` and condition play the same scenes: episode i of task T
starts from seed ``seed0 + i`` in both. So they compare episode by episode (McNemar's test): only the
episodes where exactly one run succeeded carry information, ``won`` (this run succeeded, the other failed)
and ``lost``. ``scripts/compare_evals.py`` prints the table.

Each episode's scene is drawn again from its seed with the run's own condition (``metrics.json``'s
``config.condition``), exactly as ``G1TableEnv.reset`` drew it, so nothing has to be logged at eval time:
``scene`` / ``target_offset`` (metres, world frame) split a randomized run into the far band and the inner
square (``scripts/eval_factors.py`` splits by every factor).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from vla.errors import DataError
from vla.eval.metrics import EpisodeRecord, read_run
from vla.sim import objects as obj
from vla.sim import randomization
from vla.sim.config import ConditionConfig, from_dict


def run_condition(metrics: Mapping[str, Any], source: str | Path) -> ConditionConfig:
    """The condition an eval ran under (``metrics["config"]["condition"]``); DataError when absent."""
    cfg = metrics.get("config", {}).get("condition")
    if not isinstance(cfg, dict):
        raise DataError(f"{source}/metrics.json has no config.condition: run vla eval again")
    return from_dict(ConditionConfig, cfg, f"{source}/metrics.json condition")


def scene(record: EpisodeRecord, condition: ConditionConfig) -> dict[str, Any]:
    """The randomization record of ``record``'s episode, drawn again from its seed (as the env drew it)."""
    target = record.stats.get("target")
    return randomization.sample(np.random.default_rng(record.seed), condition, target=target)


def target_offset(scene_record: Mapping[str, Any], target: str) -> float:
    """max(|dx|, |dy|) (metres, world frame) of ``target``'s start from its nominal spot."""
    dx, dy = np.subtract(scene_record["objects"][target]["xy"], obj.OBJECT_BY_NAME[target].nominal_xy)
    return float(max(abs(dx), abs(dy)))


def mcnemar(won: int, lost: int) -> tuple[float, float]:
    """McNemar's test of ``won`` against ``lost`` discordant pairs: (chi2 with the continuity correction,
    exact two-sided binomial p). (0.0, 1.0) when there is no discordant pair."""
    n = won + lost
    if n == 0:
        return 0.0, 1.0
    chi2 = max(0, abs(won - lost) - 1) ** 2 / n
    k = min(won, lost)
    p = 2 * sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    return chi2, min(1.0, p)


@dataclass
class Pairing:
    """Run ``a`` against run ``b`` on the episodes both hold (keyed by task and seed)."""

    a: str
    b: str
    episodes: int
    a_successes: int
    b_successes: int
    won: int
    lost: int
    identical: int
    """Episodes whose predicted chunks are bit-identical in both runs (equal ``digest``)."""

    @property
    def chi2(self) -> float:
        return mcnemar(self.won, self.lost)[0]

    @property
    def p(self) -> float:
        return mcnemar(self.won, self.lost)[1]


def pair(
    a: Sequence[EpisodeRecord], b: Sequence[EpisodeRecord], names: tuple[str, str] = ("a", "b")
) -> tuple[Pairing, list[tuple[EpisodeRecord, EpisodeRecord]]]:
    """Pair two runs' episodes by (task, seed); DataError when they share none."""
    by_key = {(r.task, r.seed): r for r in b}
    pairs = [(r, by_key[(r.task, r.seed)]) for r in a if (r.task, r.seed) in by_key]
    if not pairs:
        raise DataError(
            f"{names[0]} and {names[1]} share no episode (task, seed): "
            "compare runs of the same seeds and tasks"
        )
    won = sum(x.success and not y.success for x, y in pairs)
    lost = sum(y.success and not x.success for x, y in pairs)
    same = sum(bool(x.digest) and x.digest == y.digest for x, y in pairs)
    stats = Pairing(
        names[0], names[1], len(pairs), sum(x.success for x, _ in pairs), sum(y.success for _, y in pairs),
        won, lost, same,
    )  # fmt: skip
    return stats, pairs


def load_runs(dirs: Sequence[str | Path]) -> list[tuple[str, ConditionConfig, list[EpisodeRecord]]]:
    """(name, condition, records) of each eval directory; DataError for a missing or empty run, or runs
    of different conditions (their seeds draw different scenes)."""
    runs = []
    for d in dirs:
        metrics, records = read_run(d)
        if not records:
            raise DataError(f"{d}/episodes.jsonl holds no episodes: run vla eval with episodes >= 1")
        runs.append((str(d), run_condition(metrics, d), records))
    first = runs[0]
    for name, cond, _ in runs[1:]:
        if cond != first[1]:
            raise DataError(
                f"{name} ran under condition {cond.name} but {first[0]} under {first[1].name}: "
                "the same seeds draw other scenes, so compare runs of one condition"
            )
    return runs
