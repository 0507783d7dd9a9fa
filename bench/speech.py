"""Spoken input: word error rate, frame agreement with typed input, real-time factor, latency.

The corpus is made here (tests/speech_corpus.py): every scripted session's utterances and
every ``--every``-th line of each NLU set, spoken by espeak-ng in four voices and speeds,
clean and with sox pink noise at 20 and 10 dB SNR. For each condition it prints the word
error rate, how many frames equal the typed ones, how many misses the studio would ask
about (a question) and how many it would act on (a wrong move), and the real-time factor
of decoding. Then the latency from the end of a ~3 s utterance to the robot's reply
(recognition + understanding + the dialogue's turn), against the 300 ms goal. The last
line holds the ratios, all measured in this run.

    python bench/speech.py [--every 24] [--cache DIR]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from speech_corpus import measure, nlu_sample, require_tools, session_utterances, speak  # noqa: E402

GOAL_MS = 300.0


def latency(folder: Path, repeats: int = 5) -> float:
    """Median ms from a 3 s utterance's end to the reply, in a live session (kinematic arm)."""
    from cells import new_session

    from studio.scene import load_scene
    from studio.speech.audio import read_wav
    from studio.speech.recogniser import Recogniser

    scene = load_scene("workbench")
    rec = Recogniser(scene)
    x = read_wav(
        speak("pick up the red cube and put it in the box", folder, "en-us", 130, lead=0.3)
    )
    times = []
    for _ in range(repeats):
        session = new_session(scene)
        before = len(session.transcript)
        t0 = time.perf_counter()
        session.hear(rec.hear(x))
        times.append((time.perf_counter() - t0) * 1000)
        assert len(session.transcript) > before + 1  # a reply was said
        session.cell.close()
    print(f"latency end of speech -> reply ({len(x) / 16000:.1f} s utterance): "
          f"median {statistics.median(times):.0f} ms (goal {GOAL_MS:.0f} ms)")  # fmt: skip
    return statistics.median(times)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--every", type=int, default=24, help="NLU sample: every Nth line (24)")
    p.add_argument("--cache", default=None, help="folder for the generated WAVs (default: temp)")
    args = p.parse_args()
    require_tools()
    folder = Path(args.cache or tempfile.mkdtemp(prefix="speech-bench-"))
    items = session_utterances() + nlu_sample(args.every)
    results = {}
    for label, snr in (("clean", None), ("20 dB", 20.0), ("10 dB", 10.0)):
        m = measure(items, snr, folder)
        results[label] = m
        print(f"{label:>6}: n={m['n']:.0f} WER {m['wer']:.1%}  frames agree {m['agree']:.1%} "
              f"(acted on at once {m['at_once']:.1%})  misses asked {m['asked']:.1%}  "
              f"wrong moves {m['wrong']:.1%}  RTF {m['rtf']:.2f}")  # fmt: skip
    ms = latency(folder)
    print(
        f"ratios: agree20/goal {results['20 dB']['agree'] / 0.95:.2f}  "
        f"agree10/goal {results['10 dB']['agree'] / 0.85:.2f}  "
        f"rtf(clean) {results['clean']['rtf']:.2f}  latency/goal {ms / GOAL_MS:.2f}"
    )


if __name__ == "__main__":
    main()
