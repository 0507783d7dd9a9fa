"""Motion every arm back end shares: the collision model, the planner (hub roadmap, then
OMPL's RRT-Connect), joint trajectories, their timing (TOPP-RA) and straight TCP lines."""
