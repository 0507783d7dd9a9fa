#!/usr/bin/env sh
# 06 · A study's report from its recordings
#
# `studio serve` records every session (docs/study.md); `studio report` turns a folder
# of such recordings into measures per session, participant and condition: an HTML
# page with plots and a CSV. Here the six recordings the test suite keeps
# (tests/data/recordings/). Files go to $OUT (default: a new temporary folder).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
out=${OUT:-$(mktemp -d)}
studio report "$here/../tests/data/recordings" -o "$out/report.html" --csv "$out/metrics.csv"
head -n 1 "$out/metrics.csv"
