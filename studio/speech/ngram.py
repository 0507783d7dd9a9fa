"""The scene grammar as a trigram language model: sentences sampled from it, then counted.

pocketsphinx turns a JSGF grammar into a finite-state graph by copying every rule into
every place it is used; the scene grammar (hundreds of command phrases, every noun
phrase) became 300 000 arcs and decoded far slower than real time. The same grammar,
sampled into sentences and counted as a backoff trigram, decodes in a tenth of real
time and keeps the grammar's word order where it matters (within a few words).
"""

from __future__ import annotations

import math
import random
import re
from collections import Counter
from collections.abc import Iterable

#: A parsed rule body: ("alt", [seqs]), ("seq", [items]), ("opt", node), ("ref", name), ("word", w)
Node = tuple[str, object]
DISCOUNT = 0.7
ORDER = 3
_TOKEN = re.compile(r"<\w+>|[()\[\]|]|[a-z]+")


def parse(body: str) -> Node:
    """A rule body in the JSGF subset :mod:`studio.speech.grammar` writes."""
    tokens = _TOKEN.findall(body)
    node, i = _alternatives(tokens, 0)
    if i != len(tokens):
        raise ValueError(f"unbalanced rule body near {tokens[i]!r}")
    return node


def _alternatives(tokens: list[str], i: int) -> tuple[Node, int]:
    seqs: list[Node] = []
    items: list[Node] = []
    while i < len(tokens) and tokens[i] not in (")", "]"):
        t = tokens[i]
        if t == "|":
            seqs.append(("seq", items))
            items, i = [], i + 1
        elif t in ("(", "["):
            inner, i = _alternatives(tokens, i + 1)
            items.append(inner if t == "(" else ("opt", inner))
            i += 1  # the closing bracket
        else:
            items.append(("ref", t[1:-1]) if t.startswith("<") else ("word", t))
            i += 1
    seqs.append(("seq", items))
    return ("alt", seqs), i


def sample(rules: dict[str, Node], start: str, rng: random.Random, depth: int = 0) -> list[str]:
    """One sentence of the grammar, alternatives taken evenly, optional parts half the time."""
    return _expand(("ref", start), rules, rng, depth)


def _expand(node: Node, rules: dict[str, Node], rng: random.Random, depth: int) -> list[str]:
    kind, value = node
    if depth > 40:
        return []
    if kind == "word":
        return [str(value)]
    if kind == "ref":
        return _expand(rules[str(value)], rules, rng, depth + 1) if value in rules else []
    if kind == "opt":
        return _expand(value, rules, rng, depth + 1) if rng.random() < 0.5 else []  # type: ignore[arg-type]
    if kind == "alt":
        options: list[Node] = value  # type: ignore[assignment]
        return _expand(options[rng.randrange(len(options))], rules, rng, depth + 1)
    out: list[str] = []
    for item in value:  # type: ignore[attr-defined]
        out.extend(_expand(item, rules, rng, depth + 1))
    return out


def arpa(sentences: Iterable[tuple[str, ...]]) -> str:
    """A backoff trigram in ARPA form (absolute discounting)."""
    counts: list[Counter[tuple[str, ...]]] = [Counter() for _ in range(ORDER)]
    for s in sentences:
        toks = ("<s>", *s, "</s>")
        for k in range(ORDER):
            for i in range(len(toks) - k):
                counts[k][toks[i : i + k + 1]] += 1
    logp = [_probabilities(counts, k) for k in range(ORDER)]
    backoff = [_backoffs(counts, logp, k) for k in range(ORDER - 1)]
    lines = ["\\data\\", *(f"ngram {k + 1}={len(logp[k])}" for k in range(ORDER)), ""]
    for k in range(ORDER):
        lines.append(f"\\{k + 1}-grams:")
        for gram, lp in sorted(logp[k].items()):
            bo = f" {backoff[k].get(gram, 0.0):.4f}" if k < ORDER - 1 else ""
            lines.append(f"{lp:.4f} {' '.join(gram)}{bo}")
        lines.append("")
    lines.append("\\end\\")
    return "\n".join(lines) + "\n"


def _probabilities(counts: list[Counter[tuple[str, ...]]], k: int) -> dict[tuple[str, ...], float]:
    """log10 P(w | history) for every seen (k+1)-gram."""
    if k == 0:
        total = sum(c for g, c in counts[0].items() if g != ("<s>",))
        out = {g: math.log10(c / total) for g, c in counts[0].items()}
        out[("<s>",)] = -99.0
        return out
    history: Counter[tuple[str, ...]] = Counter()
    for g, c in counts[k].items():
        history[g[:-1]] += c
    return {g: math.log10((c - DISCOUNT) / history[g[:-1]]) for g, c in counts[k].items()}


def _backoffs(
    counts: list[Counter[tuple[str, ...]]], logp: list[dict[tuple[str, ...], float]], k: int
) -> dict[tuple[str, ...], float]:
    """log10 backoff weight of each history: the discounted mass over what it never preceded."""
    seen: dict[tuple[str, ...], list[tuple[str, ...]]] = {}
    for g in counts[k + 1]:
        seen.setdefault(g[:-1], []).append(g)
    out: dict[tuple[str, ...], float] = {}
    for h, grams in seen.items():
        left = 1.0 - sum(10 ** logp[k + 1][g] for g in grams)
        lower = 1.0 - sum(10 ** logp[k].get(g[1:], -99.0) for g in grams)
        out[h] = math.log10(max(left, 1e-9) / max(lower, 1e-9))
    return out
