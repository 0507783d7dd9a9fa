#!/usr/bin/env sh
# 05 · A taught task as a URScript program for a real UR-10
#
# Teaches the task of 02_teach_by_script.jsonl on the ideal kinematic arm, saves it
# as a task file (teachin-task/1), exports it as a standalone URScript program
# (Robotiq 2F-85 gripper, 0.25 speed), dry-runs that program in pybullet, and
# prints the program's grip lines. Files go to $OUT (default: a new temporary folder).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${OUT:-$(mktemp -d)}
studio run "$here/02_teach_by_script.jsonl" --robot kinematic --export "$out/task.json" --result "$out/result.json"
studio export "$out/task.json" --urscript "$out/task.script"
studio replay "$out/task.script"
grep -E "rq_set_force|rq_move_and_wait\(255\)" "$out/task.script"
