"""`exogen report DIR`: the report on success, one clear line and status 2 on a user error."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from exogen.cli.main import app

runner = CliRunner()


def test_report_command_writes_the_report(small_study: Path) -> None:
    result = runner.invoke(app, ["report", str(small_study), "--threshold", "75"])
    assert result.exit_code == 0, result.output
    index = small_study / "report" / "index.html"
    assert "report written" in result.output
    assert "Threshold of the threshold analysis: 75% R²." in index.read_text(encoding="utf-8")
    assert (small_study / "report" / "report.md").is_file()


def test_directory_without_results_is_one_line_and_status_2(tmp_path: Path) -> None:
    result = runner.invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 2  # a folder that is not a study's, as `exogen --help` says
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert len(lines) == 1
    assert "no results.parquet here" in lines[0] and str(tmp_path) in lines[0]
    assert "Traceback" not in result.output


def test_a_folder_that_does_not_exist_is_status_2_as_the_help_says(tmp_path: Path) -> None:
    result = runner.invoke(app, ["report", str(tmp_path / "nonexistent")])
    assert result.exit_code == 2
    assert result.output.strip().endswith(
        "not a directory; pass the --out directory of `exogen study`"
    )
    statuses = runner.invoke(app, ["--help"], env={"COLUMNS": "200"}).stdout
    usage = " ".join(statuses.split()).split("2 usage or config error")[1].split("; 3 ")[0]
    assert "a folder that is not a study's" in usage


def test_a_damaged_results_table_is_status_3(tmp_path: Path) -> None:
    (tmp_path / "results.parquet").write_bytes(b"not a parquet file")
    result = runner.invoke(app, ["report", str(tmp_path)])
    assert result.exit_code == 3, result.output
    assert "results.parquet" in result.output and "Traceback" not in result.output
