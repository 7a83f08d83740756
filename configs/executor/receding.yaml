# Receding-horizon chunk execution (vla.rollout.executor.RecedingExecutor): execute the first
# replan_interval actions of each predicted chunk, then re-plan. null = the policy's chunk size (open
# loop); 1 = re-plan every control step. `executor=receding executor.replan_interval=5`
name: receding
replan_interval: null
m: 0.01
