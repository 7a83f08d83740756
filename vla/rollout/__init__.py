"""The shared rollout core: chunk executors, the one episode loop and parallel workers.

collect, eval and grpo are the same loop (an environment, a policy, a chunk executor); only the policy
and what is kept differ. ``executor`` turns chunks into per-step actions, ``runner.run_episode`` plays
one episode, ``workers`` runs many over W processes.
"""

from vla.rollout.executor import (
    ChunkExecutor,
    ChunkRecord,
    EnsembleExecutor,
    ExecutorConfig,
    Policy,
    RecedingExecutor,
    make_executor,
)
from vla.rollout.runner import EpisodeResult, run_episode

__all__ = [
    "ChunkExecutor",
    "ChunkRecord",
    "EnsembleExecutor",
    "EpisodeResult",
    "ExecutorConfig",
    "Policy",
    "RecedingExecutor",
    "make_executor",
    "run_episode",
]
