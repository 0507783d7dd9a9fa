"""No text from a file, a message or a person reaches the page as markup (issue 22, defect 0).

viser renders markdown with raw HTML: a scene name ``<iframe srcdoc="<script>…">``
ran script in the studio's own origin, and a ``<style>`` hid every button. Two
defences, each tested on its own: the schemas refuse such names in files, and
:func:`studio.markup.text` makes whatever still arrives (a typed sentence, a
label, a scene built in code) inert, checked in a real Chromium.
"""

from __future__ import annotations

import dataclasses
import json
import time

import pytest

from studio import markup
from studio.paths import SCENES_DIR
from studio.scene import SceneError, load_scene, scene_from_dict

IFRAME = '<iframe srcdoc="<script>parent.window.pwned=1</script>"></iframe>'
STYLE = "<style>button, .mantine-Button-root {display: none !important}</style>"
LINK = "[click](javascript:parent.window.pwned=2) $x^2$ **b** `c` | d |"
PAYLOADS = (IFRAME, STYLE, LINK)


@pytest.mark.parametrize("payload", PAYLOADS)
def test_text_leaves_no_markup(payload):
    shown = markup.text(payload)
    assert "<" not in shown and ">" not in shown
    for ch in "[]`|*$":
        assert f"\\{ch}" in shown or ch not in payload
    assert markup.text("a\nb\r\x1bc") == "a b  c"


def test_text_keeps_plain_names_readable():
    assert markup.text("red_cube (P07), 0.5 m: ok?") == "red_cube (P07), 0.5 m: ok?"
    assert markup.text("_x_ a_") == "\\_x\\_ a\\_"


def test_text_is_bounded():
    assert len(markup.text("x" * 10_000, limit=50)) == 50


def _scene_doc(**changes):
    doc = json.loads((SCENES_DIR / "workbench.json").read_text())
    doc.update(changes)
    return doc


@pytest.mark.parametrize(
    "name", [IFRAME, "wb" + STYLE, "ok\n", "tab\there", "x" * 81, "bell\x07", "c1\x85"]
)
def test_scene_names_with_markup_or_control_characters_are_refused(name):
    with pytest.raises(SceneError, match="name"):
        scene_from_dict(_scene_doc(name=name))
    doc = _scene_doc()
    doc["twins"][0]["color"] = name
    with pytest.raises(SceneError):
        scene_from_dict(doc)
    doc = _scene_doc()
    doc["twins"][0]["id"] = "red_cube\n"
    with pytest.raises(SceneError):
        scene_from_dict(doc)


def test_every_shipped_scene_still_loads():
    for path in sorted(SCENES_DIR.glob("*.json")):
        load_scene(path)


def payload_scene():
    """The work bench with a script and a style payload in every text field: a scene a
    file cannot carry any more (the schema refuses it), built in code to test the page."""
    base = load_scene()
    twins = []
    for i, t in enumerate(base.twins):
        payload = PAYLOADS[i % len(PAYLOADS)]
        twins.append(
            dataclasses.replace(
                t,
                name=f"{t.name}{payload}",
                synonyms=(*t.synonyms, t.name),
                color=f"{t.color}{payload}" if t.color else payload,
            )
        )
    return dataclasses.replace(base, name=f"wb{IFRAME}{STYLE}", twins=tuple(twins))


def test_panel_model_of_the_payload_scene_has_no_markup():
    from cells import new_session

    from studio.ui.panels import confirm_markdown, panel_model

    scene = payload_scene()
    session = new_session(scene)
    try:
        with session.lock:
            model = panel_model(session)
        for text in (model.status, model.log, model.task, model.model, model.confirm):
            assert "<" not in text
        assert "<" not in confirm_markdown(IFRAME, [t.id for t in scene.twins], scene)
    finally:
        session.cell.close()


@pytest.mark.browser
@pytest.mark.timeout(300)
def test_payloads_in_every_text_field_run_no_script_and_hide_no_control():
    from conftest_browser import (
        chromium,
        command_box,
        open_studio,
        running_studio,
        screenshot,
        wait_until,
    )

    with running_studio(payload_scene()) as studio, chromium() as ctx:
        page, _client = open_studio(ctx, studio)
        s = studio.session
        command_box(page).fill(f"pick up the block {IFRAME} {STYLE}")
        page.get_by_role("button", name="Send").click()
        wait_until(lambda: s.dialogue_state == "Confirm", 30, "a Confirm prompt")
        time.sleep(2.0)
        screenshot(page, "security-markup-payloads")
        page.get_by_role("button", name="Yes").wait_for(timeout=20_000)
        studio.app.panels.participant.value = f"P1{IFRAME}"
        studio.app.panels.condition.value = f"c{STYLE}{LINK}"
        studio.app.submit_labels()
        studio.app.settle()
        time.sleep(2.0)  # an iframe's script, had it been made, runs within milliseconds
        assert page.evaluate("window.pwned") is None
        # the studio's own frames are the only ones: its hidden page script
        # (studio/ui/page_script.py) and its Talk button (studio/ui/talk.py)
        own = ":not([data-studio='page-script']):not([data-studio='talk'])"
        assert page.locator(f"iframe{own}").count() == 0
        assert page.locator("style", has_text="display: none").count() == 0
        for name in ("Stop", "Run task", "Send", "Yes", "No"):
            assert page.get_by_role("button", name=name).is_visible(), name
