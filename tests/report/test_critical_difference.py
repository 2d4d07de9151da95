"""The critical-difference diagram draws a small table: a name per algorithm with its
mean rank, the CD bar, one thick line per clique, and alt text naming them all."""

from __future__ import annotations

import numpy as np
import pytest

from exogen.analysis.ranking_tests import algorithm_rank_test
from exogen.report.figures.critical_difference import critical_difference_diagram
from exogen.report.figures.files import save_figure
from exogen.report.labels import label
from tests.analysis.synthetic_study import results_table

ALGORITHMS = ("lwpr", "knn", "svr", "xgboost")


@pytest.fixture(scope="module")
def noisy():
    """Four algorithms whose cell scores overlap, so that some are not told apart."""
    results = results_table(ALGORITHMS)
    r2 = results["metric"] == "r2"
    noise = np.random.default_rng(2).normal(0.0, 20.0, r2.sum())
    results.loc[r2, "value"] = results.loc[r2, "value"] + noise
    return results


def test_the_diagram_names_every_algorithm_with_its_mean_rank(noisy, tmp_path):
    test = algorithm_rank_test(noisy)
    assert test.cliques(), "the noise should leave some algorithms not told apart"
    figure, alt = critical_difference_diagram(noisy)
    (axis,) = figure.axes
    texts = [t.get_text() for t in axis.texts]
    for name, rank in test.mean_ranks.items():
        assert f"{label(name)} ({rank:.2f})" in texts
        assert f"{label(name)} {rank:.2f}" in alt
    assert f"CD = {test.critical_difference:.2f}" in texts
    thick = [line for line in axis.lines if line.get_linewidth() == 3]
    assert len(thick) == len(test.cliques())
    assert f"critical difference {test.critical_difference:.2f}" in alt
    files = save_figure(figure, tmp_path, "critical_difference")
    assert (tmp_path / files.png).stat().st_size > 0


def test_alt_text_says_none_when_every_algorithm_differs():
    figure, alt = critical_difference_diagram(results_table(ALGORITHMS))
    assert alt.endswith("Groups not significantly different: none.")
    thick = [line for line in figure.axes[0].lines if line.get_linewidth() == 3]
    assert thick == []
