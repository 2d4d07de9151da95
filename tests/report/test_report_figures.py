"""Every figure from a synthetic results table: panels, marks and labels that can be counted."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from matplotlib.patches import FancyArrowPatch, Rectangle

from exogen.analysis.comparison import compare_fit_times
from exogen.analysis.graphs import generalizability_graphs
from exogen.analysis.matrices import algorithms, transfer_matrix
from exogen.analysis.scores import task_generalizability, task_ranking, timings
from exogen.analysis.threshold_sweep import reach_sweep
from exogen.report.figures.bars import task_ranking_figure, threshold_figure
from exogen.report.figures.files import save_figure
from exogen.report.figures.fit_times import paper_fit_times_figure, timing_figure
from exogen.report.figures.graphs import graphs_figure
from exogen.report.figures.headline import headline_figure
from exogen.report.figures.matrices import heatmaps_figure
from exogen.report.figures.style import compact_r2_text, task_styles
from exogen.report.figures.threshold_sweep import threshold_sweep_figure
from exogen.report.figures.trials import trials_figure
from tests.analysis.synthetic_study import FIT_SECONDS, TASKS, results_table, trials_table

#: the six algorithms of the synthetic study as the figures name them, in the study's order
DISPLAY_NAMES = ["LWPR", "KNN", "SVR", "XGBoost", "MLP", "GPR"]


@pytest.fixture(scope="module")
def results() -> pd.DataFrame:
    return results_table()


def panels(figure) -> list:
    """The data panels (a colour bar is an axes too, with a label on its y axis only)."""
    return [axis for axis in figure.axes if axis.get_label() != "<colorbar>"]


def texts(axis) -> list[str]:
    return [t.get_text() for t in axis.texts]


def test_graphs_one_panel_per_algorithm_edges_labelled_negative_dashed(results) -> None:
    graphs = generalizability_graphs(results)
    figure = graphs_figure(graphs, dict.fromkeys(graphs, 50.0))
    axes = panels(figure)
    assert len(axes) == 6
    assert len(figure.axes) == 7  # the shared colour bar
    assert [a.get_title().split(" ")[0] for a in axes] == DISPLAY_NAMES
    for axis in axes:
        arrows = [p for p in axis.patches if isinstance(p, FancyArrowPatch)]
        assert len(arrows) == 30
    gpr = [p for p in axes[5].patches if isinstance(p, FancyArrowPatch)]
    dashed = [p for p in gpr if p.get_linestyle() not in ("-", "solid")]
    assert len(dashed) == 1
    assert "-150.0" in texts(axes[5])  # the true value, though the colour is clipped
    assert not any(
        p.get_linestyle() not in ("-", "solid")
        for p in axes[0].patches
        if isinstance(p, FancyArrowPatch)
    )


def test_missing_algorithm_is_simply_absent(results) -> None:
    without = results[results["algorithm"] != "lwpr"]
    graphs = generalizability_graphs(without)
    assert len(panels(graphs_figure(graphs, dict.fromkeys(graphs, 0.0)))) == 5
    matrices = {a: transfer_matrix(without, a) for a in algorithms(without)}
    assert len(panels(heatmaps_figure(matrices))) == 5


def test_heatmaps_annotate_every_cell_and_hatch_negative_ones(results) -> None:
    matrices = {a: transfer_matrix(results, a) for a in algorithms(results)}
    axes = panels(heatmaps_figure(matrices))
    assert len(axes) == 6
    for axis in axes:
        assert len(axis.texts) == 36
    assert "-150.0" in texts(axes[5])
    hatched = [p for p in axes[5].patches if isinstance(p, Rectangle) and p.get_hatch()]
    assert len(hatched) == 1
    assert texts(axes[0]).count("95.0") == 6


def test_threshold_and_ranking_bars(results) -> None:
    g = task_generalizability(results)
    axes = panels(threshold_figure(g, 80.0))
    assert len(axes) == 6
    for axis in axes:
        assert len(axis.patches) == len(TASKS)
    assert [round(p.get_height(), 6) for p in axes[1].patches] == [82, 80, 0, 0, 0, 0]
    hatches = {p.get_hatch() for p in axes[0].patches}
    assert len(hatches) == len(TASKS)  # tasks differ without colour
    ranking = task_ranking(g)
    (axis,) = task_ranking_figure(ranking, 80.0).axes
    assert len(axis.patches) == 6
    assert [t.get_text() for t in axis.get_xticklabels()] == ranking["task"].tolist()


def test_trials_panel_per_participant_and_signal() -> None:
    figure = trials_figure(trials_table())
    axes = figure.axes
    assert len(axes) == 2 * 3
    for axis in axes:
        assert len(axis.lines) == len(TASKS)  # a mean line per task
        assert len(axis.collections) == len(TASKS)  # its 99% band
    styles = {(line.get_linestyle(), line.get_marker()) for line in axes[0].lines}
    assert len(styles) == len(TASKS)


def test_task_styles_distinct_without_colour() -> None:
    styles = task_styles(list(TASKS))
    assert len({s.hatch for s in styles.values()}) == 6
    assert len({str(s.linestyle) for s in styles.values()}) == 6
    assert len({s.marker for s in styles.values()}) == 6


def test_save_figure_writes_png_and_svg(tmp_path, results) -> None:
    g = task_generalizability(results)
    files = save_figure(task_ranking_figure(task_ranking(g), 80.0), tmp_path, "r")
    assert (tmp_path / files.png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = (tmp_path / files.svg).read_text()
    assert "<svg" in svg and len(svg) > 10_000


def test_headline_bars_told_apart_in_greyscale_and_clipped_with_true_labels() -> None:
    table = pd.DataFrame(
        {"algorithm": ["KNN", "MLP"], "cross_task_r2": [-13.7, -91057.46], "paper": [76.79, 55.65]}
    )
    (axis,) = headline_figure(table).axes
    bars = [p for p in axis.patches if isinstance(p, Rectangle)]
    ours, paper = bars[:2], bars[2:]
    assert [round(b.get_width(), 6) for b in ours] == [-13.7, -100.0]  # clipped at -100
    assert [t.get_text() for t in axis.texts] == ["-13.7", "-91057"]  # the true values
    assert all(b.get_hatch() for b in ours) and not any(b.get_hatch() for b in paper)

    def grey(bar: Rectangle) -> float:  # Rec. 709 luma of the fill
        r, g, b, _ = bar.get_facecolor()
        return 0.2126 * r + 0.7152 * g + 0.0722 * b

    assert grey(paper[0]) - grey(ours[0]) > 0.2


@pytest.mark.parametrize(
    ("value", "text"),
    [
        (83.71, "83.7"),
        (-999.94, "-999.9"),
        (-1500.0, "-1.5k"),
        (-91057.46, "-91k"),
        (-390000.0, "-390k"),
        (-999600.0, "-1.0M"),
        (-2.54e6, "-2.5M"),
        (-7e12, "-7.0T"),
    ],
)
def test_cell_labels_are_compact(value, text) -> None:
    assert compact_r2_text(value) == text


def test_no_cell_label_is_longer_than_six_characters() -> None:
    """Neighbouring cells of a transfer matrix never run into each other ("-3.90e+05-2.54e+05")."""
    values = np.logspace(-3, 15, 100_001)
    assert max(len(compact_r2_text(v)) for v in np.r_[values, -values]) <= 6


def test_threshold_sweep_two_panels_a_step_line_per_algorithm(results) -> None:
    matrices = {a: transfer_matrix(results, a) for a in algorithms(results)}
    figure = threshold_sweep_figure(reach_sweep(matrices), 80.0)
    axes = figure.axes
    assert [axis.get_title() for axis in axes] == [
        "task transfers (home task → another task)",
        "held-out folds of the home task",
    ]
    names = DISPLAY_NAMES
    assert [t.get_text() for t in figure.legends[0].get_texts()] == names
    for axis in axes:
        steps = [line for line in axis.lines if line.get_label() in names]
        assert len(steps) == 6 and len(axis.lines) == 7  # and the threshold's line
        assert list(axis.lines[-1].get_xdata()) == [80.0, 80.0]
        assert axis.get_xlabel() == "R² threshold (%)"
    # LWPR's transfers are 90 - 2 i for home task i: all 30 reach 80, 25 reach 81
    lwpr = axes[0].lines[0]
    x, y = np.asarray(lwpr.get_xdata()), np.asarray(lwpr.get_ydata())
    assert y[x == 80.0] == pytest.approx(100.0) and y[x == 81.0] == pytest.approx(100 * 25 / 30)
    held_out = np.asarray(axes[1].lines[0].get_ydata())  # every held-out score is 95
    assert held_out[np.asarray(axes[1].lines[0].get_xdata()) == 96.0] == 0.0


def test_timing_figure_one_panel_per_measure_the_medians_marked(results) -> None:
    fit, predict = timings(results), timings(results, "predict_seconds")
    figure = timing_figure({"fit": fit, "predict": predict})
    axes = figure.axes
    assert [axis.get_title() for axis in axes] == [
        "Seconds per fit",
        "Seconds per prediction (model x test task)",
    ]
    for axis in axes:
        assert [t.get_text() for t in axis.get_yticklabels()] == DISPLAY_NAMES
        assert axis.get_xscale() == "log"
    medians = axes[0].lines[0].get_xdata()  # the fold offsets cancel: the mean seconds
    assert list(medians) == pytest.approx(list(FIT_SECONDS.values()))
    assert [t.get_text() for t in axes[0].texts] == [format(s, ".3g") for s in FIT_SECONDS.values()]
    (ranges,) = axes[0].collections
    assert len(ranges.get_segments()) == 6


def test_paper_fit_times_paired_bars_on_a_log_axis(results) -> None:
    table = compare_fit_times(timings(results)).table
    (axis,) = paper_fit_times_figure(table).axes
    assert axis.get_yscale() == "log"
    assert len(axis.patches) == 2 * len(table)
    assert [t.get_text() for t in axis.get_xticklabels()] == table["algorithm"].tolist()
