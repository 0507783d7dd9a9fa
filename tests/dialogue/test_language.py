"""Understanding one utterance: intents, slots, corrections, typos, bad input."""

from __future__ import annotations

import json

import pytest
from command import studio

from studio.cli.parse import frame
from studio.dialogue.language import LanguageModel, Understanding
from studio.dialogue.tokens import MAX_TOKENS, tokenize
from studio.paths import SCENES_DIR


def best(ref) -> str | None:  # noqa: ANN001
    return ref.best if ref is not None else None


def test_the_papers_sentence(bench: LanguageModel) -> None:
    u = bench.understand("robot, could you pick this and place it inside the box")
    assert u.intent == "teach"
    assert u.object is not None and u.object.deictic and u.object.candidates == ()
    assert best(u.destination) == "box" and not u.destination.deictic


@pytest.mark.parametrize(
    ("text", "intent"),
    [
        ("put the red cube in the box", "teach"),
        ("yes", "confirm"),
        ("yeah", "confirm"),
        ("correct", "confirm"),
        ("right", "confirm"),
        ("exactly", "confirm"),
        ("that's it", "confirm"),
        ("no", "reject"),
        ("wrong", "reject"),
        ("not that one", "reject"),
        ("go", "execute"),
        ("do it", "execute"),
        ("go ahead", "execute"),
        ("start", "execute"),
        ("run the task", "execute"),
        ("stop", "stop"),
        ("hold on!", "stop"),
        ("undo", "undo"),
        ("forget that", "undo"),
        ("start over", "reset"),
        ("what do you know?", "status"),
        ("help", "help"),
        ("what can I say?", "help"),
        ("the weather is nice", "unknown"),
    ],
)
def test_intents(bench: LanguageModel, text: str, intent: str) -> None:
    assert bench.understand(text).intent == intent


def test_politeness_and_fillers_are_ignored(bench: LanguageModel) -> None:
    plain = bench.understand("put the duck in the tray")
    polite = bench.understand("Hey robot, um, could you please put the duck in the tray? Thanks")
    assert (best(polite.object), best(polite.destination)) == (
        best(plain.object),
        best(plain.destination),
    )
    assert best(polite.object) == "yellow_duck" and best(polite.destination) == "tray"


def test_it_after_a_named_object_is_that_object(bench: LanguageModel) -> None:
    u = bench.understand("pick the red cube and put it in the tray")
    assert best(u.object) == "red_cube" and not u.object.deictic
    assert best(u.destination) == "tray"


def test_object_by_name_synonym_colour_size_shape(bench: LanguageModel) -> None:
    assert best(bench.understand("grab the block that is blue").object) in (None, "blue_cube")
    assert best(bench.understand("the blue block").object) == "blue_cube"
    assert best(bench.understand("take the cup").object) == "mug"
    assert best(bench.understand("the yellow one").object) == "yellow_duck"
    assert best(bench.understand("the big one").object) == "mug"
    assert best(bench.understand("the round one").object) == "red_ball"


def test_ambiguous_never_guesses(bench: LanguageModel) -> None:
    u = bench.understand("pick up the cube")
    assert u.object.ambiguous and set(u.object.candidates) == {"red_cube", "blue_cube"}
    assert u.object.best is None
    small = bench.understand("the small one").object  # the two cubes are the same size
    assert small.ambiguous and set(small.candidates[:2]) == {"red_cube", "blue_cube"}


def test_ungroundable_gives_no_candidates(bench: LanguageModel) -> None:
    u = bench.understand("put the purple elephant in the box")
    assert u.intent == "teach" and u.object.candidates == () and best(u.destination) == "box"


def test_destination_roles_and_deixis(bench: LanguageModel) -> None:
    assert best(bench.understand("the box").destination) == "box"
    for text in ("put it there", "put it here", "drop it in there", "put it on that"):
        u = bench.understand(text)
        assert (
            u.destination is not None and u.destination.deictic and u.destination.candidates == ()
        ), text
        assert (
            u.object is not None
            and u.object.deictic
            and u.object.anaphoric == (text.split()[1] == "it")
        )


def test_multi_word_names(kitchen: LanguageModel, workshop: LanguageModel) -> None:
    assert best(kitchen.understand("grab the remote control").object) == "remote"
    assert best(kitchen.understand("put the soda can in the dish rack").destination) == "rack"
    assert best(kitchen.understand("the remote").object) == "remote"
    u = workshop.understand("put the safety glasses in the tool chest")
    assert (best(u.object), best(u.destination)) == ("glasses", "toolbox")


def test_corrections_carry_the_new_reference(bench: LanguageModel) -> None:
    u = bench.understand("no, the blue one")
    assert u.intent == "reject" and best(u.object) == "blue_cube"
    u = bench.understand("not the red one, the blue one")
    assert u.intent == "reject" and best(u.object) == "blue_cube"
    assert u.rejected is not None and "red_cube" in u.rejected.candidates
    u = bench.understand("no, put it in the tray instead")
    assert u.intent == "reject" and best(u.destination) == "tray"
    assert bench.understand("no, not that one").object is None


def test_typos_are_tolerated_but_nonsense_is_not_matched(bench: LanguageModel) -> None:
    assert set(bench.understand("pick up the cubbe").object.candidates) == {"red_cube", "blue_cube"}
    assert best(bench.understand("bxo").destination) == "box"
    u = bench.understand("put the blu cube in teh tary")
    assert (best(u.object), best(u.destination)) == ("blue_cube", "tray")
    for text in ("asdkjh qwe", "xyzzy", "mets le cube dans la boîte", "nimm den roten würfel"):
        u = bench.understand(text)
        assert u.intent == "unknown" and u.object is None and u.destination is None, text


@pytest.mark.parametrize(
    ("text", "force"),
    [
        ("with 20 N", 20.0),
        ("grip it with 30 newtons", 30.0),
        ("use a force of 12", 12.0),
        ("twenty five newtons", 25.0),
        ("gently", 8.0),
        ("hold it firmly", 40.0),
        ("pick it up gently", 8.0),
    ],
)
def test_force(bench: LanguageModel, text: str, force: float) -> None:
    assert bench.understand(text).force == force


@pytest.mark.parametrize(
    ("text", "release", "destination"),
    [
        ("drop it in the box", "drop", "box"),
        ("drop it in", "drop", None),
        ("put it down carefully", "place", None),
        ("place it gently", "place", None),
        ("don't drop it", "place", None),
        ("put it in the box", None, "box"),
        ("place it inside the box", None, "box"),
    ],
)
def test_release(
    bench: LanguageModel, text: str, release: str | None, destination: str | None
) -> None:
    u = bench.understand(text)
    assert u.release == release and best(u.destination) == destination
    assert u.force is None  # a gentle placement is not a soft grip


@pytest.mark.parametrize(
    ("text", "lift"),
    [
        ("lift it 30 cm", 0.30),
        ("raise it by 0.3 m", 0.30),
        ("lift it 10 centimetres", 0.10),
        ("lift it half a metre", 0.5),
        ("pick it up", None),
    ],
)
def test_lift(bench: LanguageModel, text: str, lift: float | None) -> None:
    assert bench.understand(text).lift == lift


def test_approach_and_pose_labels(bench: LanguageModel) -> None:
    assert bench.understand("grab it from above").approach == "above"
    assert bench.understand("take the mug from the side").approach == "side"
    assert bench.understand("this is the pregrasp").pose_label == "pregrasp"
    u = bench.understand("remember this as the grasp")
    assert u.pose_label == "grasp" and u.object is None
    assert bench.understand("save this position as the postgrasp").pose_label == "postgrasp"


def test_hand_over(bench: LanguageModel) -> None:
    for text in (
        "give it to me",
        "bring it to me",
        "hand it over",
        "give me the duck",
        "can I have the duck?",
    ):
        u = bench.understand(text)
        assert u.destination is not None and u.destination.candidates == ("person",), text
    assert best(bench.understand("bring me the duck").object) == "yellow_duck"


def test_bad_input_never_raises(bench: LanguageModel) -> None:
    huge = "pick the red cube and put it in the box " * 300  # ~12 kB
    for text in (
        "",
        " ",
        "\x00\x07\x1b",
        "🙂🙂🙂",
        "¿qué?",
        "\u202e\u200b",
        huge,
        "ä" * 10_000,
        "1e309 N",
    ):
        u = bench.understand(text)
        assert isinstance(u, Understanding)
        assert len(tokenize(text if isinstance(text, str) else "")) <= MAX_TOKENS
    assert bench.understand("").intent == "unknown"
    assert bench.understand(None).intent == "unknown"  # type: ignore[arg-type]


def test_parse_frame_and_poses(bench: LanguageModel) -> None:
    f = frame(
        bench.understand("pick the red cube from above and lift it 30 cm, then drop it in the box"),
        bench,
    )
    assert f["intent"] == "teach"
    assert f["params"]["object"] == "red_cube" and f["params"]["destination"] == "box"
    assert f["params"]["release"] == "drop"
    assert f["params"]["grasp"] is not None and f["params"]["pregrasp"] is not None
    assert f["params"]["postgrasp"]["position"][2] == pytest.approx(
        f["params"]["grasp"]["position"][2] + 0.30
    )
    f = frame(bench.understand("pick this"), bench)
    assert f["params"]["object"] is None and f["deixis"]["object"] is True


def test_studio_parse_cli(tmp_path) -> None:  # noqa: ANN001
    out = studio("parse", "put the duck in the tray").stdout
    f = json.loads(out)
    assert f["params"]["object"] == "yellow_duck" and f["candidates"]["destination"][0] == "tray"
    batch = tmp_path / "b.jsonl"
    batch.write_text(
        "\n".join(
            json.dumps({"text": t, "scene": str(SCENES_DIR / s)})
            for t, s in [
                ("grab the remote", "kitchen.json"),
                ("the hammer", "workshop.json"),
                ("yes", "kitchen.json"),
            ]
        )
    )
    lines = studio("parse", "--batch", str(batch)).stdout.splitlines()
    assert [json.loads(x)["params"]["object"] for x in lines] == ["remote", "hammer", None]
    bad = studio("parse", "hi", "--scene", str(tmp_path / "no.json"))
    assert bad.returncode == 2 and "no such scene file" in bad.stderr


@pytest.mark.parametrize(
    ("text", "obj", "force"),
    [
        ("apply 10 newtons", None, 10.0),
        ("can u grab the duck", "yellow_duck", None),
        ("don't crush the ball", "red_ball", 8.0),
        ("not too hard", None, 8.0),
        ("don't squeeze too hard", None, 8.0),
        ("without squashing the mug", "mug", 8.0),
        ("gimme the duck", "yellow_duck", None),
    ],
)
def test_real_words_and_shorthand_are_not_repaired(
    bench: LanguageModel, text: str, obj: str | None, force: float | None
) -> None:
    """'apply' is not 'apple', 'can' in 'can u' is no can; a negated harm asks for a soft grip."""
    u = bench.understand(text)
    assert u.intent == "teach" and best(u.object) == obj and u.force == force, text


def test_a_bit_is_not_a_bin(bench: LanguageModel) -> None:
    assert bench.understand("lift it a bit").destination is None


@pytest.mark.parametrize(
    ("text", "intent"),
    [
        ("undo the last one", "undo"),
        ("undo that last step", "undo"),
        ("oops, undo that", "undo"),
        ("remove the last parameter", "undo"),
        ("let's start again", "reset"),
        ("clear", "reset"),
        ("hold on a second", "stop"),
        ("wait a moment", "stop"),
        ("let's do this", "execute"),
        ("perform the pick and place", "execute"),
        ("i don't know what to say", "help"),
        ("how do I use you", "help"),
        ("so what do you still need?", "status"),
        ("what did I tell you?", "status"),
        ("tell me a joke", "unknown"),
        ("hola", "unknown"),
        ("prends l'orange", "unknown"),
    ],
)
def test_more_intents(bench: LanguageModel, text: str, intent: str) -> None:
    assert bench.understand(text).intent == intent


def test_from_the_top_is_an_approach_not_a_reset(bench: LanguageModel) -> None:
    u = bench.understand("from the top")
    assert u.intent == "teach" and u.approach == "above"


def test_unknown_modifiers_partitives_and_far_positions(
    kitchen: LanguageModel, workshop: LanguageModel
) -> None:
    assert best(workshop.understand("pick up the claw hammer").object) == "hammer"
    assert (
        best(kitchen.understand("put the remote on the kitchen counter").destination) == "counter"
    )
    assert best(kitchen.understand("the bigger of the two sponges").object) == "sponge"
    assert (
        best(workshop.understand("the smaller of the two screwdrivers").object)
        == "small_screwdriver"
    )
    assert best(workshop.understand("the nut furthest to the left").object) == "nut_a"
    assert best(workshop.understand("the nut on the far right").object) == "nut_c"
    assert best(workshop.understand("the far left nut").object) == "nut_a"


def test_subject_verbs_and_located_deixis(bench: LanguageModel, office: LanguageModel) -> None:
    u = office.understand("this goes in the drawer")
    assert u.object is not None and u.object.deictic and best(u.destination) == "drawer"
    u = bench.understand("the cube over there")  # where the object is, not where it goes
    assert u.object is not None and u.object.deictic and u.destination is None
    u = bench.understand("put the duck over there")
    assert best(u.object) == "yellow_duck" and u.destination is not None and u.destination.deictic


@pytest.mark.parametrize(
    ("text", "obj", "dest"),
    [
        ("put the ball in the box. no wait, in the tray", "red_ball", "tray"),
        ("grab the red cube, no, the blue one", "blue_cube", None),
        ("put the cube in the box, I mean the tray", None, "tray"),
        ("put the duck in the box, no, put it in the tray", "yellow_duck", "tray"),
        ("pick up the duck, sorry, the ball", "red_ball", None),
    ],
)
def test_corrections_inside_one_utterance(
    bench: LanguageModel, text: str, obj: str | None, dest: str | None
) -> None:
    u = bench.understand(text)
    assert u.intent == "teach" and best(u.object) == obj and best(u.destination) == dest, text


def test_an_unseen_office_scene(office: LanguageModel) -> None:
    u = office.understand("pop the memory stick into the desk drawer")
    assert (best(u.object), best(u.destination)) == ("usb_stick", "drawer")
    u = office.understand("chuck the rubber in the bin")
    assert (best(u.object), best(u.destination), u.release) == ("eraser", "waste_bin", "drop")
    assert office.understand("the red one").object.ambiguous  # the red pen and the red USB stick
    assert best(office.understand("the pen closest to me").object) == "blue_pen"


@pytest.mark.parametrize(
    ("text", "obj", "dest"),
    [
        ("I'd like the apple in the basket", "apple", "basket"),
        ("I'd like the apple", "apple", "person"),
        ("can the apple go in the basket", "apple", "basket"),
        ("can you put the can in the basket", "soda_can", "basket"),
        ("pick the orange up off the plate", "orange", None),
        ("take the apple off", "apple", None),
    ],
)
def test_wishes_modals_and_sources(
    kitchen: LanguageModel, text: str, obj: str, dest: str | None
) -> None:
    """A wish with a place is a placement, a modal "can" is no can, "off the plate" is no Destination."""
    u = kitchen.understand(text)
    assert u.intent == "teach" and best(u.object) == obj and best(u.destination) == dest, text


def test_phrase_matching_by_first_word_finds_what_a_scan_finds() -> None:
    """match_at indexes a tuple of phrases by first word; it must agree with a plain scan,
    longest first, and with a list (which is scanned), at every position and past the end."""
    from studio.dialogue.lexicon import phrases
    from studio.dialogue.tokens import match_at

    options = phrases("next to", "next", "to the left of", "to", "left of", "by")
    tokens = "put it next to the mug to the left of the box by".split()
    for i in range(len(tokens) + 2):
        assert match_at(tokens, i, options) == match_at(tokens, i, list(options))
    assert match_at(tokens, 2, options) == ("next", "to")
    assert match_at(tokens, 6, options) == ("to", "the", "left", "of")
    assert match_at(tokens, 99, options) is None
