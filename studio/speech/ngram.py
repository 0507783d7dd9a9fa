"""A backoff trigram language model counted from sentences, written in ARPA text form.

No language-model toolkit is packaged for this (KenLM's ``lmplz`` is a C++ build), and
the model is small: a few thousand sentences, absolute discounting, backoff weights
that keep each history's probabilities summing to one.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable

DISCOUNT = 0.5
ORDER = 3


def arpa(sentences: Iterable[tuple[str, ...]], vocabulary: Iterable[str] = ()) -> str:
    """A backoff trigram in ARPA form, absolute discounting; every vocabulary word a unigram."""
    counts: list[Counter[tuple[str, ...]]] = [Counter() for _ in range(ORDER)]
    for s in sentences:
        toks = ("<s>", *s, "</s>")
        for k in range(ORDER):
            for i in range(len(toks) - k):
                counts[k][toks[i : i + k + 1]] += 1
    for w in vocabulary:
        counts[0][(w,)] += 1  # every word can be heard, even in an order never generated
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
