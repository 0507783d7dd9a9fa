#!/usr/bin/env sh
# 01 · One pick-and-place, no browser
#
# Picks the red cube and places it in the box on the pybullet simulation of the
# default scene (workbench), with grasp poses derived from the cube's shape, and
# prints the outcome as one JSON line (status, where the cube ended, times).
# Exit status 0 when the cube is in the box.
set -eu
studio pick red_cube --to box
