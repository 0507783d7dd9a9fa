"""Frames understood from speech against the same sentences typed, over a corpus made here.

Every scripted session's utterances and every 24th line of each NLU set, spoken by
espeak-ng in four voices and speeds, with sox pink noise at 20 and 10 dB SNR. Lines
that cannot be said (typos, digits, other languages) are left out.
"""

from __future__ import annotations

import pytest
from speech_corpus import ToolMissing, measure, nlu_sample, require_tools, session_utterances

pytestmark = pytest.mark.speech


@pytest.fixture(scope="session")
def corpus(tmp_path_factory):
    try:
        require_tools()
    except ToolMissing as exc:
        pytest.fail(str(exc))
    return tmp_path_factory.mktemp("speech_corpus")


_MEASURED: dict[float, dict] = {}


def measured(snr: float, corpus) -> dict:
    """The corpus decoded at one SNR, once per test session (both tests below read it)."""
    if snr not in _MEASURED:
        _MEASURED[snr] = measure(session_utterances() + nlu_sample(24), snr, corpus)
    return _MEASURED[snr]


@pytest.mark.parametrize("snr", [20.0, 10.0])
def test_no_reading_of_speech_is_a_wrong_move(corpus, snr):
    """What the recogniser gets wrong is asked back or said not understood, never acted on."""
    m = measured(snr, corpus)
    assert m["n"] >= 60
    assert m["wrong"] == 0, m["wrong_lines"]


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="not reached yet: on espeak-ng speech pocketsphinx's en-us model gives frames that "
    "agree with typed ones on 48 % of the corpus at 20 dB and 43 % at 10 dB (docs/speech.md, "
    "bench/speech.py)",
)
@pytest.mark.parametrize("snr, agreement", [(20.0, 0.95), (10.0, 0.85)])
def test_speech_frames_match_typed_as_often_as_the_issue_asks(corpus, snr, agreement):
    assert measured(snr, corpus)["agree"] >= agreement
