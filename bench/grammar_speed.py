"""What a real grammar over token categories would cost a turn: lark's Earley and LALR parsers.

Issue 20 asks for noun phrases, relations and moves from a grammar, not index walks, with
``understand()`` p95 <= 1 ms. Before building one, this measures the two parsers lark offers on
the same small command grammar over token categories (what the scene's vocabulary and the
lexicon would give each token: VERB, DET, COLOUR, NOUN, PREP, REL, ...), on category sequences
of the commands the sets hold (a move, a relation, two moves, "between"). Every sequence must
parse with both, or the run stops. Prints p50/p95 per parser and, last, the ratio.

    python bench/grammar_speed.py
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Iterator

from lark import Lark, Token
from lark.lexer import Lexer

GRAMMAR = r"""
start: clause (JOIN clause)*
clause: VERB np place? | VERB place np | VERB np DIR
place: PREP np | REL np | REL2 np AND np
np: DET? mod* NOUN rel? | PRON | DET? mod* ONE
mod: COLOUR | SIZE | POS | UNK
rel: REL np | PREP np | POSP
%declare VERB JOIN PREP REL REL2 AND DET COLOUR SIZE POS UNK NOUN PRON ONE DIR POSP
"""

#: category sequences of commands like those in tests/data/nlu
SEQUENCES = [
    "VERB DET COLOUR NOUN PREP DET NOUN",  # put the red cube in the box
    "VERB DET UNK COLOUR NOUN REL DET NOUN PREP DET SIZE NOUN",  # the acme red cube next to...
    "VERB DET NOUN PREP DET NOUN JOIN VERB DET COLOUR NOUN PREP DET NOUN",  # two moves
    "VERB DET NOUN REL2 DET NOUN AND DET NOUN PREP DET POS NOUN",  # between
    "VERB PRON REL DET NOUN",  # put it next to the mug
    "VERB DET POS NOUN POSP",  # take the left cup on the shelf
    "VERB DET COLOUR NOUN DIR",  # slide the blue block to the right
]


class Categories(Lexer):
    """The tokens are already categories: one lark token each."""

    def __init__(self, lexer_conf: object) -> None:
        pass

    def lex(self, data: list[str]) -> Iterator[Token]:  # type: ignore[override]
        for category in data:
            yield Token(category, category)


def timings(parser: str, rounds: int = 200) -> list[float]:
    grammar = Lark(GRAMMAR, parser=parser, lexer=Categories)
    sequences = [s.split() for s in SEQUENCES]
    for s in sequences:
        grammar.parse(s)  # raises if the grammar does not read it
    out = []
    for _ in range(rounds):
        for s in sequences:
            t0 = time.perf_counter()
            grammar.parse(s)
            out.append((time.perf_counter() - t0) * 1000)
    return sorted(out)


def main() -> int:
    results = {}
    for parser in ("earley", "lalr"):
        t = timings(parser)
        results[parser] = (statistics.median(t), t[int(0.95 * (len(t) - 1))])
        print(f"{parser:7} p50 {results[parser][0]:.3f} ms  p95 {results[parser][1]:.3f} ms")
    (e50, e95), (l50, l95) = results["earley"], results["lalr"]
    print(f"ratios: earley/lalr p50 {e50 / l50:.0f}x, p95 {e95 / l95:.0f}x; earley p50 / 1 ms "
          f"budget {e50:.2f}, lalr p50 / 1 ms budget {l50:.3f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
