# Temporal ensembling (ACT; vla.rollout.executor.EnsembleExecutor): query the policy every control step
# and execute the weighted mean of every prediction covering the step, weights exp(-m * i) with i = 0 for
# the oldest. `executor=ensemble executor.m=0.1`
name: ensemble
replan_interval: null
m: 0.01
