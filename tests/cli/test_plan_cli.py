"""``exogen plan``: bad values are one-line errors with exit status 2, and nothing is
written."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()


@pytest.mark.parametrize(
    ("flags", "field"),
    [
        (["--metric", "mse"], "field 'metric'"),
        (["--budget", "0"], "field 'budget.0'"),
        (["--budget", "1,6", "-t", "H,V,LR,RL,E,P"], "field 'budget'"),
        (["--search", "random"], "field 'search'"),
        (["--budget", "two"], "--budget"),
        (["--budget", "6", "-d", "synthetic"], "field 'budget': [6] out of range for 6 tasks"),
    ],
)
def test_bad_values_exit_2_with_one_line_and_write_nothing(tmp_path, flags, field):
    out = tmp_path / "plan"
    result = runner.invoke(app, ["plan", "--out", str(out), "--no-progress", *flags])
    assert result.exit_code == 2, result.output
    assert field in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_bootstrap_count_below_one_in_the_config_file_exits_2(tmp_path):
    config = tmp_path / "plan.yaml"
    config.write_text("statistics: {bootstrap: 0}\n", encoding="utf-8")
    result = runner.invoke(app, ["plan", "--config", str(config), "--out", str(tmp_path / "o")])
    assert result.exit_code == 2
    assert f"config file {config}: field 'statistics.bootstrap'" in result.stderr
