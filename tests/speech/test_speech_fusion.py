"""Fusion by the word: each spoken pointing word takes the gesture made nearest when it was said.

Pure engine tests: the recogniser's output (:class:`Heard`, words timed from the start of
the audio) is written out by hand, so they run without audio. A doubtful reading is asked
back, one outside the language is said back, and neither moves anything.
"""

from __future__ import annotations

import pytest
from cells import new_session, robot_lines, settle

from studio.speech.heard import Heard, Word, heard_from_json
from studio.speech.listening import pointing_times
from studio.task.model import Param


@pytest.fixture()
def session(scene):
    s = new_session(scene)
    yield s
    s.cell.close()


def heard(timed: str, duration: float, confidence: float = 0.9) -> Heard:
    """'pick@0.2 this@3.0 ...': each word at its start time (each lasting 0.3 s)."""
    words = []
    for item in timed.split():
        w, _, t = item.partition("@")
        words.append(Word(w, float(t), float(t) + 0.3, confidence))
    return Heard(tuple(words), confidence, duration)


PICK_THIS_LATE = "robot@0.1 could@0.5 you@0.8 please@1.2 pick@2.0 up@2.4 this@2.85 cube@3.5"


def test_a_gesture_two_seconds_before_this_fuses_with_this_not_with_the_start(session):
    """A 4 s utterance with "this" at 3 s: a gesture at the utterance's start (the blue
    cube) and one 2 s before "this" (the red cube); the one near the word is taken."""
    session.advance(1.0)
    session.point("blue_cube")  # the utterance starts now (t = 1.0)
    session.advance(1.0)
    session.point("red_cube")  # t = 2.0: 2 s before "this" (said at 1.0 + 3.0)
    session.advance(3.0)  # the audio ends at t = 5.0
    session.hear(heard(PICK_THIS_LATE, 4.0))
    settle(session)
    assert session.highlighted == "red_cube", robot_lines(session)


def test_the_same_words_typed_fuse_by_the_utterance(session):
    """Typed, the words only have the moment they arrive: the gesture nearest it wins."""
    session.advance(1.0)
    session.point("red_cube")
    session.advance(2.5)
    session.point("blue_cube")
    session.advance(0.5)
    session.say("robot could you please pick up this cube")
    settle(session)
    assert session.highlighted == "blue_cube"


def test_a_reading_heard_late_counts_its_words_back_from_when_the_audio_ended(session):
    """The browser decodes a recording after it stopped: ``late`` places the words from the
    end of the audio, not from when the reading arrived. A 4 s utterance with "this" 3 s in,
    arriving at t = 7.5 but 2.5 s late: "this" was said at t = 4.0, not 6.5."""
    reading = heard(PICK_THIS_LATE, 4.0)
    u = session.language.understand_moves(reading.text, session.where.positions())[0]
    late = Heard(reading.words, reading.confidence, reading.duration, late=2.5)
    assert pointing_times(u, reading, 7.5) == pytest.approx([6.5])
    assert pointing_times(u, late, 7.5) == pytest.approx([4.0])
    assert heard_from_json(late.to_json()).late == 2.5  # a recording replays it as heard


def test_a_gesture_far_from_the_end_but_near_this_is_still_fused(session):
    """ "this" said early in a long utterance: its gesture is 4.5 s before the audio ends,
    outside a per-utterance window of 3 s, yet 0.5 s from the word."""
    session.point("red_cube")
    session.advance(5.0)
    session.hear(heard("pick@0.3 this@0.8 and@1.5 put@2.0 it@2.3 in@3.0 the@3.5 box@4.2", 5.0))
    settle(session)
    assert session.highlighted == "red_cube", robot_lines(session)


def test_put_this_there_takes_two_gestures_in_order(session):
    session.point("red_cube")  # on "this"
    session.advance(1.0)
    session.point("tray")  # on "there"
    session.advance(0.5)
    session.hear(heard("put@0.0 this@0.3 there@1.2", 1.5))
    settle(session)
    assert session.highlighted == "red_cube"
    session.confirm(True)
    settle(session)
    assert session.state.memory[Param.O] == "red_cube"
    assert session.highlighted == "tray", robot_lines(session)


def test_a_doubtful_reading_is_asked_back_and_moves_nothing_until_yes(session):
    session.hear(heard("pick@0.1 up@0.4 the@0.6 red@0.8 cube@1.1", 1.5, confidence=0.2))
    assert robot_lines(session)[-1] == "Did you say 'pick up the red cube'?"
    assert session.state.candidate is None and not session.state.memory
    session.confirm(True)
    settle(session)
    assert session.highlighted == "red_cube"


def test_no_to_a_doubtful_reading_asks_again(session):
    session.hear(heard("pick@0.1 the@0.6 mug@0.8", 1.2, confidence=0.2))
    session.say("no")
    assert robot_lines(session)[-1] == "Sorry. Please say it again."
    assert session.state.candidate is None and not session.state.memory


def test_out_of_grammar_is_said_back_and_nothing_happens(session):
    session.hear(heard("das@0.1 fenster@0.5 bitte@0.9", 1.2))
    session.hear(Heard((), 0.0, 1.0))
    lines = robot_lines(session)
    assert lines[-2] == "I didn't catch that; I heard 'das fenster bitte'. Could you say it again?"
    assert lines[-1] == "I didn't catch that. Could you say it again?"
    assert session.state.candidate is None and not session.state.memory


def test_a_spoken_turn_keeps_its_words_timings_and_confidence(session):
    session.hear(heard("pick@0.1 the@0.6 mug@0.8", 1.2))
    turn = next(t for t in session.transcript if t.who == "user")
    spoken = turn.to_json()["spoken"]
    assert spoken["text"] == "pick the mug" and spoken["duration"] == 1.2
    assert [w["w"] for w in spoken["words"]] == ["pick", "the", "mug"]
    assert spoken["words"][2]["start"] == 0.8 and spoken["confidence"] == 0.9


def test_asked_back_the_gesture_made_on_this_is_kept_until_yes(session):
    session.point("red_cube")
    session.advance(0.5)
    session.hear(heard("pick@0.2 this@0.6 up@1.0", 1.3, confidence=0.2))
    session.advance(5.0)  # the window passes while the person answers
    session.confirm(True)
    settle(session)
    assert session.highlighted == "red_cube", robot_lines(session)
