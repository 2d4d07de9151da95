"""A fitted model with ``intervals``: its cross-conformal calibration against a known
noise, the same intervals after save and load, and ``exogen predict --intervals`` (the
columns it writes; a model without calibration, or a bad level, is one line, exit 2,
nothing written)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy.stats import norm
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config
from exogen.datasets import resolve_dataset
from exogen.errors import ConfigError
from exogen.experiments.fitted import fit_model, load_model
from tests.evaluation.study_fakes import NOISE, FakeRegistry, PairsSource, true_samples

runner = CliRunner()
#: 2 threshold blocks of 250 rows per task: half a held-out fold holds the 19 samples the
#: OOD flag's 0.95 level needs
SMALL = {"participants": 1, "blocks": 2, "block_rows": 250}
OUTPUTS = ["elbow_angle_delta", "elbow_velocity_delta", "wrist_angle_delta"]
OUTPUTS.append("wrist_velocity_delta")


def linear_model(levels: list[float]):
    config = build_config({"selection": {"kind": "all"}, "intervals": levels})
    return fit_model(
        "ridge",
        participant=1,
        tasks=["A"],
        config=config,
        dataset=PairsSource(n_pairs=20_000),
        registry=FakeRegistry(),
    )


def test_the_fitted_linear_models_intervals_cover_new_samples_at_the_noise_width():
    """Trained on 20000 samples of task A (calibrated on 5 x 2000), applied to 20000
    new samples of A (another seed): 90% +- 1.5 points, width 2 z_0.95 sigma +- 5%."""
    model = linear_model([0.9])
    source = PairsSource(n_pairs=20_000, seed=1)
    table = model.predict_interval(source.load_task(1, "A"), [0.9])
    predicted = table.iloc[0::2]  # the first row of each pair: its forward delta is known
    _, truth = true_samples(source, 1, "A")
    assert len(predicted) == len(truth) == 20_000 and (predicted["reason"] == "").all()
    lower = predicted[[f"lower_0.9_{o}" for o in OUTPUTS]].to_numpy()
    upper = predicted[[f"upper_0.9_{o}" for o in OUTPUTS]].to_numpy()
    coverage = np.mean((truth >= lower) & (truth <= upper), axis=0)
    assert np.all(np.abs(coverage - 0.9) <= 0.015), coverage
    width = np.mean(upper - lower, axis=0) / (2 * norm.ppf(0.95) * NOISE)
    assert np.all(np.abs(width - 1) <= 0.05), width
    assert predicted["ood"].mean() <= 0.05 + 0.015


def test_save_and_load_give_the_intervals_of_the_model_in_memory(tmp_path):
    model = linear_model([0.5, 0.9])
    frame = PairsSource(n_pairs=300, seed=2).load_task(1, "C")
    in_memory = model.predict_interval(frame, [0.5, 0.9])
    loaded = load_model(model.save(tmp_path / "ridge.skops"))
    pd.testing.assert_frame_equal(loaded.predict_interval(frame, [0.5, 0.9]), in_memory)
    flags = in_memory.loc[in_memory["reason"] == "", "ood"]
    assert flags.dtype == "boolean" and flags.all()  # C is far from A


def test_a_level_the_model_was_not_calibrated_at_is_refused():
    with pytest.raises(ConfigError, match=r"calibrated at 0.9, not at 0.8; valid: those levels"):
        linear_model([0.9]).predict_interval(PairsSource(n_pairs=10).load_task(1, "A"), [0.8])


@pytest.fixture
def recording(tmp_path) -> Path:
    path = tmp_path / "Processed_data_E.csv"
    resolve_dataset("synthetic", SMALL).processed_frame(1, "E").to_csv(path)
    return path


def fitted_file(tmp_path: Path, *extra: str) -> Path:
    config = tmp_path / "fit.yaml"
    raw = {"dataset": {"name": "synthetic", "params": SMALL}, "selection": {"kind": "all"}}
    config.write_text(yaml.safe_dump(raw))
    out = tmp_path / "ridge.skops"
    args = ["fit", "-a", "ridge", "-p", "1", "-t", "H,V", "-c", str(config), "-o", str(out)]
    result = runner.invoke(app, [*args, *extra])
    assert result.exit_code == 0, result.output
    return out


def test_predict_with_intervals_writes_the_bounds_and_the_flag(tmp_path, recording):
    model = fitted_file(tmp_path, "--intervals", "0.9")
    out = tmp_path / "predictions.csv"
    args = ["predict", str(model), str(recording), "--out", str(out), "--intervals", "0.9"]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    written = pd.read_csv(out, keep_default_na=False, na_values=[""])
    expected = load_model(model).predict_file(recording, [0.9])
    assert list(written.columns) == list(expected.columns)
    assert {f"lower_0.9_{o}" for o in OUTPUTS} <= set(written.columns)
    assert {"ood", "ood_score"} <= set(written.columns)
    numbers = [c for c in expected.columns if c not in ("reason", "ood")]
    np.testing.assert_allclose(written[numbers].to_numpy(), expected[numbers].to_numpy())
    # the flag is written as a boolean: True, False, or empty where no row was predicted
    text = pd.read_csv(out, dtype=str, keep_default_na=False)
    assert set(text["ood"]) <= {"True", "False", ""}
    assert (text["ood"] == "").tolist() == (text["reason"] != "").tolist()
    assert (text["ood"] == "True").tolist() == expected["ood"].fillna(False).tolist()


@pytest.mark.parametrize(
    ("fit_flags", "levels", "expected"),
    [
        ((), "0.9", "the model was fitted without calibration, so it has no intervals"),
        (("--intervals", "0.9"), "1.2", "option '--intervals': '1.2' is not a coverage level"),
    ],
)
def test_predict_intervals_the_model_cannot_give_is_one_line_and_writes_nothing(
    tmp_path, recording, fit_flags, levels, expected
):
    model = fitted_file(tmp_path, *fit_flags)
    out = tmp_path / "predictions.csv"
    args = ["predict", str(model), str(recording), "--out", str(out), "--intervals", levels]
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and result.stderr.count("\n") == 1
    assert expected in result.stderr
    assert not out.exists()
