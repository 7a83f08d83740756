"""``vla train policy=<act|token|tiny> dataset=<dir> out=<dir> steps=<N> batch_size=<B> seed=<S>``.

Behavior cloning on a LeRobot v3 dataset (``vla convert`` output); see ``vla.train.config.TrainConfig``
for every option and ``vla.train.bc`` for the loop. The same command under
``torchrun --nproc_per_node=N -m vla.cli train ...`` (or ``accelerate launch``) trains with DDP.

The ``policy`` group files (``configs/policy/*.yaml``) are plain mappings with a ``name``;
``TrainConfig`` turns the node into the typed policy config (``vla.policies.factory``), so a bad policy
key or value is a one-line error like any other.
"""

from __future__ import annotations

from vla.train.config import TrainConfig

HELP = "behavior-clone a chunked policy (act | token | tiny) on a LeRobot dataset, with resume and DDP"

SCHEMA = TrainConfig


def run(cfg: TrainConfig):
    from vla.train.bc import train

    return train(cfg)
