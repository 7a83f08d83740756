"""Where and how training runs: device, mixed precision, data-parallel processes, per-step seeds.

Data parallelism follows the launcher's environment (``torchrun`` or ``accelerate launch`` set
``RANK``, ``WORLD_SIZE``, ``LOCAL_RANK``, ``MASTER_ADDR``, ``MASTER_PORT``): the process group uses
``nccl`` on CUDA and ``gloo`` on CPU; rank r drives ``cuda:<LOCAL_RANK>``.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import torch
import torch.distributed as tdist

from vla.errors import ConfigError
from vla.proc import die_with_parent

DEVICES = ("auto", "cpu", "cuda")
AMP_MODES = ("auto", "bf16", "off")


@lru_cache(maxsize=1)
def cpu_has_amx_bf16() -> bool:
    """True when the CPU advertises AMX-BF16 (``/proc/cpuinfo``): bf16 autocast is then fast on CPU."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("flags"):
                    return "amx_bf16" in line.split()
    except OSError:
        pass
    return False


def resolve_amp(amp: str, device: torch.device) -> torch.dtype | None:
    """The autocast dtype for ``amp`` on ``device`` (None = full fp32).

    ``auto``: bf16 on CUDA GPUs that support it and on CPUs with AMX-BF16, else fp32. ``bf16``: always
    (on any CPU; slower without AMX). ``off``: fp32.
    """
    if amp not in AMP_MODES:
        raise ConfigError(f"amp={amp!r} is invalid: expected {' | '.join(AMP_MODES)}")
    if amp == "off":
        return None
    if amp == "bf16":
        return torch.bfloat16
    if device.type == "cuda":
        return torch.bfloat16 if torch.cuda.is_bf16_supported() else None
    return torch.bfloat16 if cpu_has_amx_bf16() else None


def autocast(device: torch.device, dtype: torch.dtype | None):
    """``torch.autocast`` for ``dtype`` on ``device`` (a no-op context when dtype is None)."""
    if dtype is None:
        return contextlib.nullcontext()
    return torch.autocast(device_type=device.type, dtype=dtype)


@dataclass
class Dist:
    """This process's place in a data-parallel job (a single process: rank 0 of 1, not initialized)."""

    rank: int = 0
    world_size: int = 1
    local_rank: int = 0
    initialized: bool = False
    device: torch.device = torch.device("cpu")
    """Where collective tensors live (nccl needs them on the GPU)."""

    @property
    def is_main(self) -> bool:
        return self.rank == 0

    def barrier(self) -> None:
        if self.initialized:
            tdist.barrier()

    def all_reduce_sum(self, t: torch.Tensor) -> torch.Tensor:
        if self.initialized:
            tdist.all_reduce(t, op=tdist.ReduceOp.SUM)
        return t

    def all_reduce_mean(self, t: torch.Tensor) -> torch.Tensor:
        if self.initialized:
            tdist.all_reduce(t, op=tdist.ReduceOp.SUM)
            t /= self.world_size
        return t

    def any_failed(self, failed: bool) -> bool:
        """True on every rank when ``failed`` is True on any rank (a collective: every rank must call it)."""
        if not self.initialized:
            return failed
        flag = torch.tensor([1.0 if failed else 0.0], device=self.device)
        tdist.all_reduce(flag, op=tdist.ReduceOp.MAX)
        return bool(flag.item() > 0)

    def max_divergence(self, module: torch.nn.Module) -> float:
        """Largest |parameter - rank 0's parameter| over all ranks (0.0 when the replicas agree bitwise)."""
        if not self.initialized:
            return 0.0
        flat = torch.cat([p.detach().float().reshape(-1) for p in module.parameters()])
        ref = flat.clone()
        tdist.broadcast(ref, src=0)
        diff = (flat - ref).abs().max().reshape(1)
        tdist.all_reduce(diff, op=tdist.ReduceOp.MAX)
        return float(diff)

    def close(self) -> None:
        if self.initialized and tdist.is_initialized():
            tdist.destroy_process_group()
        self.initialized = False


def launcher_world_size() -> int:
    """WORLD_SIZE from the launcher's environment (1 when not launched by torchrun/accelerate)."""
    try:
        return int(os.environ.get("WORLD_SIZE", "1"))
    except ValueError:
        raise ConfigError(f"WORLD_SIZE={os.environ['WORLD_SIZE']!r} is not an integer") from None


def resolve_device(device: str, local_rank: int = 0) -> torch.device:
    """``auto``: ``cuda:<local_rank>`` if a GPU is visible, else ``cpu``; ``cuda`` needs a GPU."""
    if device not in DEVICES:
        raise ConfigError(f"device={device!r} is invalid: expected {' | '.join(DEVICES)}")
    if device == "cuda" or (device == "auto" and torch.cuda.is_available()):
        if not torch.cuda.is_available():
            raise ConfigError("device=cuda but no CUDA GPU is visible; use device=cpu or device=auto")
        return torch.device("cuda", local_rank % max(1, torch.cuda.device_count()))
    return torch.device("cpu")


def init_distributed(device: torch.device) -> Dist:
    """Join the process group when launched with WORLD_SIZE > 1 (else a single-process ``Dist``)."""
    world = launcher_world_size()
    if world <= 1:
        return Dist()
    for var in ("RANK", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT"):
        if var not in os.environ:
            raise ConfigError(
                f"WORLD_SIZE={world} but {var} is not set: launch with torchrun or accelerate launch"
            )
    rank, local_rank = int(os.environ["RANK"]), int(os.environ["LOCAL_RANK"])
    # A rank stops with its launcher (torchrun's agent), even one killed outright, so none is orphaned.
    die_with_parent(os.getppid())
    backend = "nccl" if device.type == "cuda" else "gloo"
    if device.type == "cuda":
        torch.cuda.set_device(device)
    if not tdist.is_initialized():
        kwargs = {"device_id": device} if device.type == "cuda" else {}
        tdist.init_process_group(backend=backend, rank=rank, world_size=world, **kwargs)
    return Dist(rank=rank, world_size=world, local_rank=local_rank, initialized=True, device=device)


def mix_seed(*values: int) -> int:
    """A 63-bit seed that is a pure function of the integers ``values`` (numpy SeedSequence)."""
    return int(
        np.random.SeedSequence([int(v) & 0xFFFFFFFFFFFFFFFF for v in values]).generate_state(1, np.uint64)[0]
        >> 1
    )


def step_generator(seed: int, step: int, rank: int, stream: int) -> torch.Generator:
    """A CPU generator for (seed, step, rank, stream): random draws that do not depend on history."""
    return torch.Generator().manual_seed(mix_seed(seed, step, rank, stream))


def seed_step(seed: int, step: int, rank: int) -> None:
    """Seed torch's global RNG (CPU and CUDA) for ``step``: dropout and sampling inside the model then
    depend only on (seed, step, rank), so a resumed run repeats an uninterrupted one."""
    torch.manual_seed(mix_seed(seed, step, rank, 0))
