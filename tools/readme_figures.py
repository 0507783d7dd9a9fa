"""The README's figures in one generated block, so they cannot go stale unnoticed.

``python tools/readme_figures.py`` rewrites the block between the markers in README.md:

- the number of tests, from one ``pytest --collect-only`` (total, the fast tier, per marker);
- the real output of ``studio pick red_cube --to box`` and of ``studio parse``;
- the tier times, which only a person who ran them can give: they are typed into the
  block's table (with the date and the machine's load) and this script keeps those rows.

``tests/house/test_readme_figures.py`` checks the block against the code: the counts by a fresh
collection, the outputs by running the commands (all but ``wall_seconds``, a time).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
BEGIN = "<!-- generated: tools/readme_figures.py (run it to refresh; the tier times are typed in, and kept) -->"
END = "<!-- end generated -->"
MARKERS = ("browser", "mqtt", "slow", "fuzz", "speech", "physics", "matrix")
PICK = ("pick", "red_cube", "--to", "box")
PARSE = ("parse", "pick the red cube", "--scene", "kitchen")
TIMES_HEADER = "| tier | command | took | run on | machine |"

#: one collection in a child process; prints the counts as a JSON line after ``COUNTS``
_COLLECT = """
import json, pytest
class Counter:
    def pytest_collection_finish(self, session):
        self.items = list(session.items)
c = Counter()
pytest.main(["--collect-only", "-q", "-p", "no:randomly", "-p", "no:cacheprovider"], plugins=[c])
marks = [{m.name for m in item.iter_markers()} for item in c.items]
counts = {"total": len(marks)}
for name in MARKERS:
    counts[name] = sum(name in m for m in marks)
counts["fast"] = sum("fast" in m for m in marks)
print("COUNTS " + json.dumps(counts))
""".replace("MARKERS", repr(MARKERS))


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    return env


def collect_counts() -> dict[str, int]:
    """How many tests the suite has, in all and per marker (one collection, no test run)."""
    proc = subprocess.run(
        [sys.executable, "-c", _COLLECT],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=_env(),
        timeout=600,
    )
    line = next((ln for ln in proc.stdout.splitlines() if ln.startswith("COUNTS ")), None)
    if line is None:
        raise RuntimeError(f"collection failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    return dict(json.loads(line[len("COUNTS ") :]))


def studio_output(args: tuple[str, ...]) -> dict[str, Any]:
    """What ``studio ARGS`` prints (one JSON object)."""
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env=_env(),
        timeout=300,
    )
    return dict(json.loads(proc.stdout))


def block_of(readme: str) -> str:
    """The generated block, markers included."""
    start, end = readme.index(BEGIN), readme.index(END) + len(END)
    return readme[start:end]


def typed_times(block: str) -> list[str]:
    """The tier-time rows a person typed into the block's table (kept as they are)."""
    lines = block.splitlines()
    if TIMES_HEADER not in lines:
        return []
    rows = []
    for line in lines[lines.index(TIMES_HEADER) + 2 :]:
        if not line.startswith("|"):
            break
        rows.append(line)
    return rows


def sample_json(block: str, command: str) -> dict[str, Any]:
    """The sample output shown for ``command`` in the block."""
    pattern = re.escape(f"`{command}` prints") + r"[^\n]*\s*```json\n(.*?)\n```"
    found = re.search(pattern, block, flags=re.S)
    if found is None:
        raise ValueError(f"no sample output for {command} in the block")
    return dict(json.loads(found.group(1)))


def _shown(args: tuple[str, ...]) -> str:
    return "studio " + " ".join(f'"{a}"' if " " in a else a for a in args)


def render(
    counts: dict[str, int], pick: dict[str, Any], parse: dict[str, Any], times: list[str]
) -> str:
    """The block's text, markers included."""
    per_marker = ", ".join(f"{counts[m]:,} `{m}`" for m in MARKERS)
    return "\n".join(
        [
            BEGIN,
            f"**{counts['total']:,} tests** (`pytest --collect-only -q`); the fast tier "
            f"(`-m fast`) is {counts['fast']:,} of them. By marker: {per_marker}.",
            "",
            "How long the tiers took, typed in by whoever ran them (times depend on the machine",
            "and its load; the script keeps these rows):",
            "",
            TIMES_HEADER,
            "|---|---|---|---|---|",
            *times,
            "",
            f"`{_shown(PICK)}` prints (one line; `wall_seconds` is this machine's time)",
            "",
            "```json",
            json.dumps(pick),
            "```",
            "",
            f"`{_shown(PARSE)}` prints",
            "",
            "```json",
            json.dumps(parse),
            "```",
            END,
        ]
    )


def main() -> None:
    readme = README.read_text(encoding="utf-8")
    old = block_of(readme)
    new = render(collect_counts(), studio_output(PICK), studio_output(PARSE), typed_times(old))
    README.write_text(readme.replace(old, new), encoding="utf-8")
    print("README.md: generated block rewritten" if new != old else "README.md: up to date")


if __name__ == "__main__":
    main()
