"""Training: behavior cloning (``bc``) and the pieces GRPO shares with it.

- ``vla.train.config``: ``TrainConfig``, the typed ``vla train`` config.
- ``vla.train.bc``: ``train(cfg) -> TrainResult`` (single process or DDP), ``prepare_out``.
- ``vla.train.optim``: ``build_optimizer`` (AdamW groups), ``warmup_cosine`` / ``warmup_cosine_factor``,
  ``scaled_lr`` (data-parallel LR rule), ``EMA``.
- ``vla.train.runtime``: ``resolve_device``, ``resolve_amp`` + ``autocast`` (bf16), ``init_distributed`` ->
  ``Dist`` (rank, world size, all-reduce, barrier), ``mix_seed`` / ``seed_step`` / ``step_generator``
  (random streams that are pure functions of (seed, step, rank)).
- ``vla.train.state``: ``capture_rng`` / ``restore_rng`` (torch, numpy, python; stored without pickle).
- ``vla.train.logging``: ``WandbConfig``, ``RunLogger`` (wandb + ``metrics.jsonl``), ``TrainProgress``
  (rich bar), ``Throughput``, ``summary_table``.

Submodules are imported on use (``import vla.train`` stays light).
"""
