"""Push-to-talk: the page records the microphone, the studio decodes it, the session hears it.

viser has no microphone API and its server answers only GET, so the capture runs in
a same-origin ``<iframe srcdoc allow="microphone">`` put in the panel with
``gui.add_html`` (its script runs in the page's own origin, docs/security.md). Its
Talk button records with ``getUserMedia`` while held, or from one click to the next;
the script encodes 16-bit PCM WAV and hands the file to a hidden viser upload button
of the page (:data:`MIME` tells it apart), so the audio travels on viser's own
websocket, behind the Origin guard: no new route, one origin. The script is static
text of this module; no data enters it.

On the studio side (:class:`SpokenTurns`) a recording is one input like any other.
The session clock is read in input order when it arrives (the end of the speech:
the button was released a moment before), the audio is decoded on a thread of its
own (pocketsphinx takes a fraction of the utterance's length, and the other
browsers' inputs must not wait for it), and the reading goes back through the input
queue as a script's ``speak`` line, ``late`` by the time decoding took, so each
pointing word fuses with the gesture made as it was said.
"""

from __future__ import annotations

import html
import logging
import queue
import threading
import traceback
from collections.abc import Callable
from dataclasses import replace
from functools import partial
from typing import TYPE_CHECKING, Any

from studio.formats.script import Event
from studio.speech.audio import AudioError, require_sound, wav_samples
from studio.speech.heard import Heard

if TYPE_CHECKING:
    from studio.engine.session import Session

log = logging.getLogger(__name__)

#: the hidden upload button's MIME type: how the Talk script finds it among the page's inputs
MIME = "audio/wav"
#: the name a browser recording gets in the session's recording (its words are kept, not the audio)
RECORDING_NAME = "talk.wav"
#: a recording is stopped after this many seconds (the studio refuses longer audio anyway)
MAX_TALK_SECONDS = 25

SCRIPT = f"""<script>
const doc = parent.document;
const button = document.getElementById("talk");
const state = document.getElementById("state");
let rec = null, downAt = 0, ignoreUp = false;
// the samples are taken on the audio thread (an AudioWorklet), in blocks posted to this page:
// a busy page (software WebGL) delays the blocks but loses none, where a ScriptProcessor
// dropped them and the recording came out garbled
const TAP = `class Tap extends AudioWorkletProcessor {{
  constructor() {{
    super(); this.block = new Float32Array(4096); this.n = 0; this.on = true;
    this.port.onmessage = () => {{
      this.on = false; this.port.postMessage(this.block.slice(0, this.n)); this.port.postMessage(null);
    }};
  }}
  process(inputs) {{
    if (!this.on) return false;
    const x = inputs[0][0];
    if (x) for (let i = 0; i < x.length; i++) {{
      this.block[this.n++] = x[i];
      if (this.n === this.block.length) {{ this.port.postMessage(this.block); this.block = new Float32Array(4096); this.n = 0; }}
    }}
    return true;
  }}
}}
registerProcessor("studio-tap", Tap);`;
const tapUrl = URL.createObjectURL(new Blob([TAP], {{type: "text/javascript"}}));
function say(text) {{ state.textContent = text; }}
// viser 1.1 draws an upload button even when it is hidden: hide the one this frame feeds
const hide = doc.createElement("style");
hide.textContent = 'div:has(> input[type="file"][accept="{MIME}"]) {{ display: none; }}';
doc.head.appendChild(hide);
function upload(blob) {{
  const input = doc.querySelector('input[type="file"][accept="{MIME}"]');
  if (!input) {{ say("The studio page is not ready."); return; }}
  const files = new parent.DataTransfer();
  files.items.add(new parent.File([blob], "{RECORDING_NAME}", {{type: "{MIME}"}}));
  input.files = files.files;
  input.dispatchEvent(new parent.Event("change", {{bubbles: true}}));
}}
function wav(chunks, rate) {{
  const n = chunks.reduce((a, c) => a + c.length, 0);
  const view = new DataView(new ArrayBuffer(44 + 2 * n));
  const text = (at, s) => [...s].forEach((ch, i) => view.setUint8(at + i, ch.charCodeAt(0)));
  text(0, "RIFF"); view.setUint32(4, 36 + 2 * n, true); text(8, "WAVEfmt ");
  view.setUint32(16, 16, true); view.setUint16(20, 1, true); view.setUint16(22, 1, true);
  view.setUint32(24, rate, true); view.setUint32(28, 2 * rate, true);
  view.setUint16(32, 2, true); view.setUint16(34, 16, true);
  text(36, "data"); view.setUint32(40, 2 * n, true);
  let at = 44;
  for (const c of chunks) for (const x of c) {{
    view.setInt16(at, Math.max(-1, Math.min(1, x)) * 32767, true); at += 2;
  }}
  return new Blob([view.buffer], {{type: "{MIME}"}});
}}
async function start() {{
  if (!navigator.mediaDevices || !navigator.mediaDevices.getUserMedia) {{
    say("No microphone here: it needs the studio on localhost or https."); return;
  }}
  rec = {{chunks: [], ready: false}};
  const mine = rec;
  button.classList.add("on"); button.textContent = "Listening… (release or click to send)";
  try {{
    mine.stream = await navigator.mediaDevices.getUserMedia({{audio: {{channelCount: 1,
      echoCancellation: false, noiseSuppression: false, autoGainControl: false}}}});
  }} catch (e) {{ rec = null; idle(); say("No microphone: " + e.name + "."); return; }}
  mine.ctx = new AudioContext();
  await mine.ctx.resume();
  await mine.ctx.audioWorklet.addModule(tapUrl);
  const source = mine.ctx.createMediaStreamSource(mine.stream);
  mine.node = new AudioWorkletNode(mine.ctx, "studio-tap");
  mine.node.port.onmessage = (e) => mine.chunks.push(e.data);
  source.connect(mine.node); mine.node.connect(mine.ctx.destination);  // silent: no output
  mine.ready = true;
  mine.timer = setTimeout(() => {{ if (rec === mine) stop(); }}, {MAX_TALK_SECONDS * 1000});
  say("");
  if (mine.stopWanted) stop();
}}
function idle() {{ button.classList.remove("on"); button.textContent = "Talk"; }}
function stop() {{
  const mine = rec;
  if (!mine) return;
  if (!mine.ready) {{ mine.stopWanted = true; return; }}
  rec = null; idle(); clearTimeout(mine.timer);
  mine.stream.getTracks().forEach((t) => t.stop());
  say("Sending…");
  mine.node.port.onmessage = (e) => {{  // the blocks still on their way, then null: the end
    if (e.data !== null) {{ mine.chunks.push(e.data); return; }}
    mine.node.disconnect();
    const rate = mine.ctx.sampleRate;
    mine.ctx.close();
    say("Sent.");
    upload(wav(mine.chunks, rate));
  }};
  mine.node.port.postMessage("stop");
}}
button.addEventListener("pointerdown", () => {{
  if (rec) {{ ignoreUp = true; stop(); return; }}
  downAt = performance.now(); start();
}});
button.addEventListener("pointerup", () => {{
  if (ignoreUp) {{ ignoreUp = false; return; }}
  if (rec && performance.now() - downAt > 600) stop();
}});
button.addEventListener("keydown", (e) => {{
  if (e.key !== " " && e.key !== "Enter") return;
  e.preventDefault(); if (rec) stop(); else start();
}});
</script>"""

STYLE = """<style>
body { margin: 0 10px; font-family: sans-serif; font-size: 13px; }
button { width: 100%; height: 2.2em; border: 0; border-radius: 4px; cursor: pointer;
  background: rgb(214, 60, 100); color: white; font-size: 14px; }
button.on { background: rgb(200, 30, 30); }
#state { color: #666; }
</style>"""

PAGE = (
    f'<!doctype html><html><head>{STYLE}</head><body><button id="talk" type="button">Talk'
    f'</button><div id="state"></div>{SCRIPT}</body></html>'
)

#: the frame the panel shows: a Talk button, same origin as the page, allowed the microphone
FRAME = (
    f'<iframe data-studio="talk" title="Talk" allow="microphone" '
    f'srcdoc="{html.escape(PAGE, quote=True)}" '
    'style="width:100%;height:3.6em;border:0;display:block"></iframe>'
)

Said = Callable[[str], None]


class SpokenTurns:
    """Browser recordings heard by the session: decoded on a thread of their own, applied in
    input order through ``submit`` (the app's input queue), their words shown by ``show``."""

    def __init__(
        self,
        session: Session,
        submit: Callable[[Callable[[], object]], None],
        apply: Callable[[Event], Any],
        show: Said,
    ) -> None:
        self.session = session
        self._submit, self._apply, self._show = submit, apply, show
        self._jobs: queue.Queue[tuple[bytes, float] | None] = queue.Queue()
        #: recordings arrived and not yet heard (their reading applied), and its guard
        self._pending = 0
        self._settled = threading.Condition()
        self._thread = threading.Thread(target=self._work, name="studio-speech", daemon=True)
        self._thread.start()

    def audio(self, content: bytes) -> None:
        """A recording arrived (viser's event loop): its end is read off the session clock in
        input order, then it is decoded off the viser thread."""
        with self._settled:
            self._pending += 1
        self._submit(lambda: self._jobs.put((content, self.session.clock)))

    def join(self, timeout: float = 120.0) -> bool:
        """Wait until every recording so far has been heard by the session (tests)."""
        with self._settled:
            return self._settled.wait_for(lambda: self._pending == 0, timeout)

    def close(self) -> None:
        self._jobs.put(None)

    def _work(self) -> None:
        while (job := self._jobs.get()) is not None:
            content, end = job
            try:
                heard = self._decode(content)
            except AudioError as exc:
                self._submit(partial(self.session.unheard, str(exc)))
            except Exception:  # noqa: BLE001 - a recogniser failure must not stop the studio
                log.error("decoding a recording failed:\n%s", traceback.format_exc())
                self._submit(lambda: self.session.unheard("the recogniser failed on it"))
            else:
                self._submit(partial(self._hear, heard, end))
            self._submit(self._heard_one)

    def _heard_one(self) -> None:
        with self._settled:
            self._pending -= 1
            self._settled.notify_all()

    def _decode(self, content: bytes) -> Heard:
        samples = require_sound(wav_samples(content, "the recording"), "the recording")
        from studio.speech.recogniser import recogniser_for  # a typed studio never loads it

        return recogniser_for(self.session.scene).hear(samples)

    def _hear(self, heard: Heard, end: float) -> None:
        """The input worker, under the session's lock: the reading as a speak line."""
        heard = replace(heard, late=max(0.0, self.session.clock - end))
        self._apply(Event(0, "speak", RECORDING_NAME, None, None, heard.to_json()))
        if heard.text:
            self._show(heard.text)
