"""``exogen plot``: the files it writes (PNG and SVG named for what they hold, from a
model and a recording or from a predictions CSV), and the one-line errors (exit 2 for
usage, 3 for an unusable file) that leave every file as it was."""

from __future__ import annotations

import xml.etree.ElementTree as ElementTree
from pathlib import Path

import pandas as pd
import pytest
import yaml
from PIL import Image
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.schema import STATE
from exogen.datasets import resolve_dataset
from tests.cli.fit_helpers import digest, one_error_line

runner = CliRunner()
#: 2 threshold blocks of 250 rows per task (calibration at 0.5 and 0.9 needs them)
SMALL = {"participants": 1, "blocks": 2, "block_rows": 250}
OUTPUTS = [f"{state}_delta" for state in STATE]
ALL_FILES = {
    f"{name}.{kind}"
    for name in ("trajectories", "rollout", "reliability")
    for kind in ("png", "svg")
}


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """A ridge model with intervals at 0.5 and 0.9, one without, task E as a CSV."""
    folder = tmp_path_factory.mktemp("plot")
    config = folder / "fit.yaml"
    raw = {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    config.write_text(yaml.safe_dump({**raw, "history": 1}))
    recording = folder / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(recording)
    found = {"config": config, "recording": recording}
    for name, extra in (("calibrated", ["--intervals", "0.5,0.9"]), ("plain", [])):
        found[name] = folder / f"{name}.skops"
        args = ["fit", "-a", "ridge", "-p", "1", "-t", "H,V", "-c", str(config)]
        result = runner.invoke(app, [*args, "-o", str(found[name]), *extra])
        assert result.exit_code == 0, result.output
    return found


def written(folder: Path) -> set[str]:
    return {p.name for p in folder.iterdir() if not p.name.startswith(".")}


def test_a_model_and_a_recording_give_every_figure_as_png_and_svg(tmp_path, files):
    out = tmp_path / "figures"
    args = ["plot", str(files["calibrated"]), str(files["recording"]), "--out", str(out)]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert written(out) == ALL_FILES
    for name in ("trajectories", "rollout", "reliability"):
        assert f"{out / name}.png (and {name}.svg)" in result.stdout
        with Image.open(out / f"{name}.png") as image:
            assert image.format == "PNG" and min(image.size) > 300
        root = ElementTree.parse(out / f"{name}.svg").getroot()
        assert root.tag.endswith("svg")
    again = runner.invoke(app, [*args, "--start", "100", "--steps", "20"])  # its own: replaced
    assert again.exit_code == 0, again.output


def test_a_predictions_csv_gives_trajectories_and_reliability(tmp_path, files):
    predictions = tmp_path / "predictions.csv"
    args = ["predict", str(files["calibrated"]), str(files["recording"]), "-o", str(predictions)]
    assert runner.invoke(app, [*args, "--intervals", "0.5,0.9"]).exit_code == 0
    out = tmp_path / "figures"
    result = runner.invoke(app, ["plot", str(predictions), "--out", str(out)])
    assert result.exit_code == 0, result.output
    assert written(out) == ALL_FILES - {"rollout.png", "rollout.svg"}
    assert "no rollout: it needs the model (exogen plot MODEL RECORDING --out DIR)" in result.stdout
    table = pd.read_csv(predictions)
    shares = []
    for state, output in zip(STATE, OUTPUTS, strict=True):
        half = (table[f"upper_0.9_{output}"] - table[f"lower_0.9_{output}"]) / 2
        miss = (table[f"recorded_{state}"] - table[f"predicted_{state}"]).abs()
        counted = miss.notna() & half.notna()
        shares.append(f"{state} {(miss[counted] <= half[counted]).mean():.1%}")
    said = f"coverage of the 0.9 intervals ({counted.sum():,} rows): {', '.join(shares)}"
    assert said in " ".join(result.stdout.split())


def test_a_model_without_intervals_removes_the_earlier_reliability_diagram(tmp_path, files):
    out = tmp_path / "figures"
    for model in ("calibrated", "plain"):
        args = ["plot", str(files[model]), str(files["recording"]), "--out", str(out)]
        result = runner.invoke(app, args)
        assert result.exit_code == 0, result.output
    assert written(out) == ALL_FILES - {"reliability.png", "reliability.svg"}
    assert "no reliability diagram: the model carries no intervals" in result.stdout


def test_a_users_file_in_the_folder_is_never_replaced(tmp_path, files):
    out = tmp_path / "figures"
    out.mkdir()
    (out / "rollout.svg").write_text("<svg>my own drawing</svg>")
    before = digest(out / "rollout.svg")
    args = ["plot", str(files["calibrated"]), str(files["recording"]), "--out", str(out)]
    line = one_error_line(result := runner.invoke(app, args))
    assert result.exit_code == 2
    assert "--out: " in line and "rollout.svg exists and is not an exogen figure" in line
    assert digest(out / "rollout.svg") == before and written(out) == {"rollout.svg"}


def test_an_input_is_never_replaced(tmp_path, files):
    out = tmp_path / "figures"
    out.mkdir()
    recording = out / "trajectories.png"  # a recording under a figure's name
    recording.write_bytes(files["recording"].read_bytes())
    result = runner.invoke(app, ["plot", str(files["calibrated"]), str(recording), "-o", str(out)])
    assert result.exit_code == 2
    assert "is an input of the command" in one_error_line(result)
    assert digest(recording) == digest(files["recording"]) and written(out) == {"trajectories.png"}


@pytest.mark.parametrize(
    ("arguments", "status", "words"),
    [
        (["calibrated"], 2, "is a model file: give the recording to predict after it"),
        (["calibrated", "recording", "config"], 2, "takes a model file and a recording, or a"),
        (["recording"], 3, "no 'row' column: not a predictions CSV of exogen predict"),
        (["calibrated", "recording", "--start", "5000"], 2, "--start: row 5000 is not in the"),
        (["calibrated", "recording", "--steps", "0"], 2, "--steps: a rollout takes at least 1"),
        (["recording", "--steps", "5"], 2, "--start, --steps: a rollout needs the model"),
        (["calibrated", "config"], 3, "missing column(s)"),  # not a Processed file
    ],
)
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, files, arguments, status, words):
    given = [str(files[a]) if a in files else a for a in arguments]
    out = tmp_path / "figures"
    result = runner.invoke(app, ["plot", *given, "--out", str(out)])
    assert result.exit_code == status, result.output
    assert words in one_error_line(result)
    assert not out.exists() or written(out) == set()


def test_a_cell_that_is_not_a_number_names_its_column_and_row(tmp_path, files):
    predictions = tmp_path / "predictions.csv"
    args = ["predict", str(files["plain"]), str(files["recording"]), "-o", str(predictions)]
    assert runner.invoke(app, args).exit_code == 0
    lines = predictions.read_text().splitlines()
    header = lines[0].split(",")
    cells = lines[4].split(",")
    cells[header.index("recorded_wrist_angle")] = "n/a?"
    lines[4] = ",".join(cells)
    predictions.write_text("\n".join(lines) + "\n")
    result = runner.invoke(app, ["plot", str(predictions), "--out", str(tmp_path / "f")])
    assert result.exit_code == 3
    line = one_error_line(result)
    assert "column 'recorded_wrist_angle', row 3: 'n/a?' is not a number" in line
