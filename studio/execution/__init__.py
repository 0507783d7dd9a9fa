"""Carrying out a taught task: the pick-and-place skill, free moves, the executor, the preview."""
