"""`exogen data info` and error handling of the CLI."""

from __future__ import annotations

from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()


def test_data_info_lists_participants_and_tasks(pearl):
    result = runner.invoke(app, ["data", "info"], env={"COLUMNS": "200"})
    assert result.exit_code == 0, result.output
    assert "3 participants x 6 tasks" in result.output
    lines = [line for line in result.output.splitlines() if "│" in line]
    p1_lr = [
        line
        for line in lines
        if line.split("│")[1].strip() == "1" and line.split("│")[2].strip() == "LR"
    ]
    cells = [c.strip() for c in p1_lr[0].split("│")[1:-1]]
    assert cells == ["1", "LR", "14798", "2", "76", "2"]
    assert len([line for line in lines if line.split("│")[1].strip().isdigit()]) == 18


def test_unknown_dataset_is_one_clear_line_and_status_2():
    result = runner.invoke(app, ["data", "info", "--dataset", "nope"])
    assert result.exit_code == 2
    assert "unknown dataset 'nope'" in result.output
    assert "Traceback" not in result.output
