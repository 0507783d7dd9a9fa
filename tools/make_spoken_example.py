"""Make ``examples/07_spoken``: the paper's session as three WAV files, and the script that plays them.

``python tools/make_spoken_example.py`` speaks the three utterances with Debian's espeak-ng
(en-us, 130 words a minute), brings them to 16 kHz mono 16-bit with sox (0.3 s of silence
first), and writes ``examples/07_spoken.jsonl``: the pointing at the blue cube timed on
"this" from the recogniser's own word timings, each speak line, and a ``confirm`` wherever
the robot will ask "Did you say ...?" (a reading less sure than the studio acts on at once).
The WAVs are committed, so the example runs the same everywhere without espeak-ng; run this
again only to remake them.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from studio.scene import load_scene  # noqa: E402
from studio.speech.audio import read_wav  # noqa: E402
from studio.speech.listening import CONFIDENT  # noqa: E402
from studio.speech.recogniser import Recogniser  # noqa: E402

FOLDER = ROOT / "examples" / "07_spoken"
SCRIPT = ROOT / "examples" / "07_spoken.jsonl"
UTTERANCES = ("robot could you pick this and place it inside the box", "no the red cube", "go")
#: the person starts speaking this long after the session starts (s)
START = 1.0


def spoken(text: str, out: Path) -> None:
    """``text`` as a 16 kHz mono 16-bit WAV with 0.3 s of silence before it."""
    with tempfile.TemporaryDirectory() as tmp:
        raw = Path(tmp) / "raw.wav"
        subprocess.run(["espeak-ng", "-v", "en-us", "-s", "130", "-w", str(raw), text], check=True)
        subprocess.run(
            ["sox", str(raw), "-r", "16000", "-c", "1", "-b", "16", str(out), "pad", "0.3", "0"],
            check=True,
        )


def main() -> None:
    FOLDER.mkdir(parents=True, exist_ok=True)
    recogniser = Recogniser(load_scene("workbench"))
    lines: list[dict[str, object]] = []
    for k, text in enumerate(UTTERANCES):
        wav = FOLDER / f"{k}.wav"
        spoken(text, wav)
        heard = recogniser.hear(read_wav(wav))
        name = f"07_spoken/{k}.wav"
        if k == 0:  # the click lands while "this" is said
            this = next(w for w in heard.words if w.text == "this")
            lines.append({"point": "blue_cube", "t": round(START + (this.start + this.end) / 2, 3)})
            lines.append({"speak": name, "t": round(START + heard.duration, 3)})
        else:
            lines.append({"speak": name})
        if heard.confidence < CONFIDENT:  # "Did you say ...?"
            lines.append({"confirm": True})
        if k == 1:  # the corrected object, then the destination
            lines += [{"confirm": True}, {"confirm": True}]
    SCRIPT.write_text("".join(json.dumps(x) + "\n" for x in lines), encoding="utf-8")
    print(
        f"wrote {SCRIPT.relative_to(ROOT)} and {len(UTTERANCES)} WAVs in {FOLDER.relative_to(ROOT)}"
    )


if __name__ == "__main__":
    main()
