"""Studio streaming and reply latency with one headless browser connected.

Measures, on a real session and a real Chromium (software rendering):

1. the server's achieved pose-update rate during an execution (robot joint
   updates actually pushed per second) and the studio process's CPU share
   (simulation, streaming and viser together) over the same window;
2. the delay from a click on ``Send`` to the robot's reply appearing in the page
   (a new notification node in the DOM, timed in the page with
   ``performance.now()`` so Playwright's own overhead is not counted).

Goals (issue 5): >= 30 Hz at <= 25 % of one core; p95 reply delay <= 150 ms.
The last line prints the ratios, measured side by side.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from conftest_browser import chromium, command_box, open_studio, running_studio, wait_until  # noqa: E402

RATE_GOAL_HZ = 30.0
CPU_GOAL = 0.25
LATENCY_GOAL_MS = 150.0

WATCH_JS = """
() => {
  window.__replies = [];
  new MutationObserver((mutations) => {
    for (const m of mutations) for (const n of m.addedNodes) {
      if (n.nodeType === 1 && (n.matches?.('.mantine-Notification-root') || n.querySelector?.('.mantine-Notification-root'))
          && n.textContent.includes('Robot')) window.__replies.push(performance.now());
    }
  }).observe(document.body, {childList: true, subtree: true});
  document.addEventListener('click', (e) => {
    if (e.target.closest('button')?.textContent.trim() === 'Send') window.__sent = performance.now();
  }, true);
}
"""


def measure_stream(studio) -> dict[str, float]:
    """Teach through the session, press Run, and watch the streamer while the arm moves."""
    s, app = studio.session, studio.app
    with s.lock:
        s.say("pick the red cube and place it in the box")
    for _ in range(6):
        if s.dialogue_state != "Confirm":
            break
        time.sleep(0.5)
        with s.lock:
            s.confirm(True)
    wait_until(lambda: s.dialogue_state == "Execute", 20, "Execute")
    with s.lock:
        s.run_task()
    updates0, wall0, cpu0 = app.stats.robot_updates, time.monotonic(), time.process_time()
    wait_until(lambda: s.execution_outcome is not None, 120, "the execution to finish")
    wall = time.monotonic() - wall0
    cpu = time.process_time() - cpu0
    return {
        "rate_hz": (app.stats.robot_updates - updates0) / wall,
        "cpu_share": cpu / wall,
        "seconds": wall,
        "outcome": s.execution_outcome.get("status") == "success",
    }


def measure_replies(page, trials: int) -> list[float]:
    """Send 'help' ``trials`` times; the in-page delay from the click to the reply's notification."""
    page.evaluate(WATCH_JS)
    delays = []
    for _ in range(trials):
        before = page.evaluate("window.__replies.length")
        command_box(page).fill("help")
        page.get_by_role("button", name="Send").click()
        page.wait_for_function(f"window.__replies.length > {before}", timeout=10_000)
        delays.append(page.evaluate(f"window.__replies[{before}] - window.__sent"))
        # close them: notifications beyond Mantine's limit wait in a queue and would delay the next one
        page.evaluate(
            "document.querySelectorAll('.mantine-Notification-closeButton').forEach(b => b.click())"
        )
        time.sleep(0.5)
    return delays


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20, help="Send -> reply trials")
    args = parser.parse_args()
    with running_studio() as studio, chromium() as ctx:
        page, _ = open_studio(ctx, studio)
        time.sleep(3.0)  # let the first software-rendered frames settle
        stream = measure_stream(studio)
        delays = measure_replies(page, args.trials)
    p50, p95 = (float(np.percentile(delays, q)) for q in (50, 95))
    print(f"{'measure':<36}{'value':>10}{'goal':>12}")
    print(f"{'pose updates during execution (Hz)':<36}{stream['rate_hz']:>10.1f}{'>= 30':>12}")
    print(f"{'studio CPU share of one core':<36}{stream['cpu_share']:>10.1%}{'<= 25%':>12}")
    print(f"{'execution wall time (s)':<36}{stream['seconds']:>10.1f}{'':>12}")
    print(f"{'Send -> reply in page p50 (ms)':<36}{p50:>10.1f}{'':>12}")
    print(f"{'Send -> reply in page p95 (ms)':<36}{p95:>10.1f}{'<= 150':>12}")
    print(f"{'cube placed in the box':<36}{str(stream['outcome']):>10}{'':>12}")
    print(
        f"ratios: rate/goal {stream['rate_hz'] / RATE_GOAL_HZ:.2f}, "
        f"cpu/goal {stream['cpu_share'] / CPU_GOAL:.2f}, "
        f"p95/goal {p95 / LATENCY_GOAL_MS:.2f} (rate >= 1, cpu <= 1, p95 <= 1 meet the goals)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
