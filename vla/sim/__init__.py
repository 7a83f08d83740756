"""The simulated G1 at the table: scene, tasks, randomization, rendering and the environment.

Importing this package sets rendering defaults before MuJoCo loads its GL backend:
``MUJOCO_GL=egl`` (headless) and ``LP_NUM_THREADS=0`` (llvmpipe's own threads are slower here and
hang forked children). Already-set values are kept.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("LP_NUM_THREADS", "0")

__all__ = ["G1TableEnv", "load_task", "task_names", "render_reset_png"]


def __getattr__(name: str):
    if name == "G1TableEnv":
        from vla.sim.env import G1TableEnv

        return G1TableEnv
    if name in ("load_task", "task_names"):
        from vla.sim import tasks

        return getattr(tasks, name)
    if name == "render_reset_png":
        from vla.sim.render import render_reset_png

        return render_reset_png
    raise AttributeError(name)
