"""Closed-loop evaluation (``vla eval``): what is measured and how it is reported.

- :mod:`vla.eval.metrics`: Wilson intervals, per-episode records, aggregation, shard merging.
- :mod:`vla.eval.policies`: the expert / our checkpoints / lerobot checkpoints behind one loader, the
  environment-fit check and per-call latency timing.
- :mod:`vla.eval.lerobot_policy`: a lerobot-trained ACT checkpoint served through our policy interface.
- :mod:`vla.eval.video`: head + wrist mp4s with the instruction and outcome on the frame.
- :mod:`vla.eval.report`: report.md, the success-rate chart, the terminal table.
- :mod:`vla.eval.harness`: the in-worker episode handler, run-directory writing and shard merging.
- :mod:`vla.eval.compare`: runs paired by seed (McNemar) and the scenes their episodes were drawn in.
"""
