"""The logical form: what the words meant, before any twin is chosen (``studio parse --form``)."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import pytest

from studio.cli.parse import _run_batch
from studio.dialogue import logical_form as lf
from studio.dialogue.forms import form_of
from studio.dialogue.language import LanguageModel

REPO = Path(__file__).resolve().parents[2]


def form(model: LanguageModel, text: str) -> lf.Form:
    return form_of(model.understand_moves(text))


def test_a_move_with_a_position_and_a_relation_as_its_place(bench: LanguageModel) -> None:
    got = form(bench, "pick the middle cube and put it to the right of the mug")
    assert got == lf.Move(
        obj=lf.Select(kind="cube", rel=(lf.Rel("middle"),)),
        dest=lf.Place(lf.Rel("right_of", (lf.Select(kind="mug"),))),
    )
    assert lf.render(got) == (
        'Move(obj=Select(kind="cube", rel=[Rel("middle")]), '
        'dest=Place(Rel("right_of", Select(kind="mug"))))'
    )


def test_landmarks_agents_and_words_set_aside(bench: LanguageModel) -> None:
    got = form(bench, "put the acme red cube next to the ball nearest to me")
    assert isinstance(got, lf.Move) and got.obj is not None
    assert got.obj.unknown == ("acme",) and got.obj.colour == ("red",)
    assert form(bench, "the cube nearest to me") == lf.Move(
        obj=lf.Select(kind="cube", rel=(lf.Rel("near_person"),))
    )
    assert form(bench, "give me the duck").dest == lf.Place(lf.Agent("person"))  # type: ignore[union-attr]
    between = form(bench, "the cube between the mug and the box")
    assert between.obj.rel == (  # type: ignore[union-attr]
        lf.Rel("between", (lf.Select(kind="mug"), lf.Select(kind="box"))),
    )


def test_controls_and_programs(bench: LanguageModel) -> None:
    assert form(bench, "stop") == lf.Control("stop")
    assert form(bench, "no, the blue one") == lf.Control(
        "reject", lf.Move(obj=lf.Select(colour=("blue",)))
    )
    got = form(bench, "put the red cube in the box and the blue cube in the tray")
    assert isinstance(got, lf.Program) and [m.dest for m in got.moves] == [
        lf.Place(lf.Select(kind="box")),
        lf.Place(lf.Select(kind="tray")),
    ]


def test_an_absent_head_is_marked_so_a_miss_shows_where_it_is(bench: LanguageModel) -> None:
    got = form(bench, "pick up the pineapple")
    assert isinstance(got, lf.Move) and got.obj == lf.Select(kind="pineapple", absent=True)


def test_parse_form_prints_the_form(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "parse", "--form", "put the red cube in the box"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"},
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == (
        'Move(obj=Select(kind="cube", colour=["red"]), dest=Place(Select(kind="box")))'
    )


@pytest.mark.parametrize("with_form", [True, False])
def test_batch_adds_the_form_only_when_asked(tmp_path: Path, with_form: bool) -> None:
    batch = tmp_path / "b.jsonl"
    batch.write_text('{"text": "take the duck"}\n', encoding="utf-8")
    out = io.StringIO()
    assert _run_batch(batch, None, out, with_form) == 0
    assert ('"form": "Move(obj=Select(kind=\\"duck\\"))"' in out.getvalue()) is with_form
