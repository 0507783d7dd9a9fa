"""The report's plots have readable axes: no two x tick labels overlap, in any plot."""

from __future__ import annotations

import dataclasses
import itertools
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg

from studio.study.metrics import summarise
from studio.study.report import distribution_figure, modality_figure, read_folder

RECORDINGS = Path(__file__).parents[1] / "data" / "recordings"
CONDITIONS = ("speech and pointing", "typed only, no pointing", "multimodal with guiding")


def sessions_of_long_conditions():
    sessions, _ = read_folder(RECORDINGS)
    return [
        dataclasses.replace(s, condition=CONDITIONS[i % len(CONDITIONS)])
        for i, s in enumerate(sessions)
    ]


def tick_boxes(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    return [
        t.get_window_extent(renderer)
        for ax in fig.axes
        for t in ax.get_xticklabels()
        if t.get_text()
    ]


def assert_apart(fig):
    boxes = tick_boxes(fig)
    assert len(boxes) >= len(CONDITIONS)
    for a, b in itertools.combinations(boxes, 2):
        assert not a.overlaps(b), (a, b)


def test_the_distribution_plots_x_labels_do_not_overlap():
    assert_apart(distribution_figure(sessions_of_long_conditions()))


def test_the_modality_plots_x_labels_do_not_overlap():
    sessions = sessions_of_long_conditions()
    groups = summarise(sessions, "condition")
    assert_apart(modality_figure(groups))
