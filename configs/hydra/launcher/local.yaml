# Shards of a multirun in parallel on this machine (joblib, one process per shard):
#   vla collect -m hydra/launcher=local shard=0,1 shards=2 task=all episodes=250 out='data/episodes_s${shard}'
defaults:
  - joblib

n_jobs: 2
