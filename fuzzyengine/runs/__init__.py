"""Running controllers in robot worlds: batched episodes, their metrics and trajectories."""
