"""Two things the viser page does not do by itself, done by a small script of our own.

- **The newest prompt in view.** The panel is one scrolling column: after "Start over" or
  "Reset scene" (at the bottom, in Files) the next Confirm question appeared above,
  off-screen. Whenever the Confirm buttons appear, or the conversation gets a new turn,
  the page scrolls just enough to show it (``block: "nearest"``: nothing moves when it
  is already visible).
- **The software-WebGL notice dismissed once.** viser shows "Software WebGL rendering
  detected" over the top left of the scene and never closes it; it is left up for a
  few seconds to be read, then closed.

viser offers no page scripting; ``gui.add_html`` content goes through ``innerHTML``,
where a ``<script>`` does not run, but an ``<iframe srcdoc>`` does, in the page's own
origin (docs/security.md): the script is static text of this module, no data enters it.
"""

from __future__ import annotations

import html

#: seconds the software-rendering notice stays up before it is closed
NOTICE_SECONDS = 6

SCRIPT = f"""<script>
const doc = parent.document;
const shown = (el) => el && el.offsetParent !== null;
const yesButton = () =>
  [...doc.querySelectorAll("button")].find((b) => b.textContent.trim() === "Yes" && shown(b));
const lastTurn = () => {{
  const names = [...doc.querySelectorAll("strong")].filter(
    (s) => (s.textContent === "You" || s.textContent === "Robot") && shown(s));
  return names[names.length - 1];
}};
let last = "";
function showNewest() {{
  const yes = yesButton();
  const turn = lastTurn();
  const key = (yes ? "confirm|" : "") + (turn ? turn.parentElement.textContent : "");
  if (key === last) return;
  last = key;
  const target = yes || turn;
  if (target) target.scrollIntoView({{block: "nearest"}});
}}
function closeSoftwareNotice() {{
  for (const el of doc.querySelectorAll("[class*='Notification-root']")) {{
    if (el.textContent.includes("Software WebGL rendering detected")) {{
      const close = el.querySelector("button");
      if (close) close.click();
      return true;
    }}
  }}
  return false;
}}
let pending = false;
new MutationObserver(() => {{
  if (pending) return;
  pending = true;
  parent.requestAnimationFrame(() => {{ pending = false; showNewest(); }});
}}).observe(doc.body, {{childList: true, subtree: true, characterData: true}});
parent.setTimeout(function retry(tries) {{
  if (!closeSoftwareNotice() && tries < 10) parent.setTimeout(() => retry(tries + 1), 1000);
}}, {NOTICE_SECONDS * 1000}, 0);
</script>"""

#: the hidden frame that runs :data:`SCRIPT` in the page
FRAME = (
    f'<iframe data-studio="page-script" srcdoc="{html.escape(SCRIPT, quote=True)}" '
    'style="display:none"></iframe>'
)
