"""docs/notebook.md runs as written, its blocks in order, from a fresh folder, and does
what it says: answers from pandas (the frame), scikit-learn (R^2 of the model's own
``predict``), the recorded states (the rollout's first step) and the file read back."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from sklearn.metrics import r2_score

PAGE = Path(__file__).resolve().parents[1] / "docs" / "notebook.md"


def blocks(info: str = "") -> str:
    """The page's Python blocks, in order: those fenced ``python`` (``info`` empty), or
    those fenced ``python <info>`` (the ones an optional extra runs)."""
    text = PAGE.read_text(encoding="utf-8")
    fence = "```python" + (f" {info}" if info else "")
    found = re.findall(re.escape(fence) + r"\n(.*?)```", text, flags=re.DOTALL)
    assert found and (info or len(found) >= 6), "docs/notebook.md lost its Python blocks"
    return "\n".join(found)


def test_the_notebook_page_runs_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(blocks(), str(PAGE), "exec"), ns)
    frame, data, model, result = ns["frame"], ns["data"], ns["model"], ns["result"]
    # load: every task of both participants, one below the other
    assert len(frame) == sum(len(data.load_task(p, t)) for p in (1, 2) for t in data.tasks())
    assert ns["rows_per_task"].index.tolist()[:2] == [(1, "H"), (1, "V")]
    # score: R^2 of the model's own frame predictions, as a fraction
    parts = [ns["unseen"][ns["unseen"]["task"] == t] for t in ("RL", "E", "P")]
    truth, guess = [], []
    for part in parts:
        part = part.reset_index(drop=True)
        predicted = model.predict(part)
        states = part[list(ns["STATE"])].to_numpy()
        same = (part["recording"].shift(-1) == part["recording"]) & (
            part["block"].shift(-1) == part["block"]
        )
        keep = (predicted["reason"] == "").to_numpy() & same.to_numpy()
        truth.append((np.roll(states, -1, axis=0) - states)[keep])
        guess.append(predicted[list(model.outputs)].to_numpy()[keep])
    assert result.r2 == pytest.approx(
        r2_score(np.concatenate(truth), np.concatenate(guess)), rel=1e-12
    )
    assert 0 < result.skill < 1 and result.percent()["r2"] == 100 * result.r2
    assert ns["ahead"].prediction == "rollout" and ns["ahead"].horizon == 20
    assert "skill" in capsys.readouterr().out
    # predict: the state predicted is the row's plus its change; recorded, the next row's
    predictions, task = ns["predictions"], ns["task"]
    ahead = task.groupby(["recording", "block"])["elbow_angle"].shift(-1)
    predicted = task["elbow_angle"] + predictions["elbow_angle_delta"]
    np.testing.assert_array_equal(predictions["predicted_elbow_angle"], predicted)
    np.testing.assert_array_equal(predictions["recorded_elbow_angle"], ahead)
    np.testing.assert_array_equal(predictions["residual_elbow_angle"], ahead - predicted)
    assert ns["largest"]["residual_elbow_angle"] == predictions["residual_elbow_angle"].abs().max()
    # simulate: the first step of a rollout is the recorded state plus the predicted change
    first = ns["first"]
    start = int(first["row"].iloc[0])
    change = model.predict(task)[list(model.outputs)].to_numpy()[start]
    expected = task[list(ns["STATE"])].to_numpy()[start] + change
    np.testing.assert_allclose(first[list(ns["STATE"])].to_numpy()[0], expected, rtol=1e-12)
    # simulate from a state: x0's rows as given, then 58 simulated steps
    free = ns["free"]
    assert free["step"].tolist() == list(range(61)) and free["simulated"].sum() == 58
    np.testing.assert_array_equal(free[list(ns["STATE"])].to_numpy()[:3], ns["x0"])
    # scikit-learn: R^2 of the feature rows as r2_score gives it; 5 folds of a clone
    X, y = ns["X"], ns["y"]
    assert X.shape == (len(y), 36) == (len(y), len(model.metadata["features"]))  # 12 x (1 + 2)
    assert ns["r2"] == pytest.approx(r2_score(y, model.estimator.predict(X)), rel=1e-12)
    assert ns["is_regressor"](model) and len(ns["folds"]) == 5
    assert ns["copy"].get_params()["estimator__model__alpha"] == 10.0
    # stream: NaN until the history (2 rows) is full, then the frame's predictions
    streamed = ns["streamed"]
    frame_predictions = model.predict(task.iloc[:50])[list(model.outputs)].to_numpy()
    np.testing.assert_allclose(streamed, frame_predictions, rtol=1e-12, atol=1e-12)
    assert np.isnan(streamed[:2]).all() and not np.isnan(streamed[2:]).any()
    # save, load: the same predictions, by exogen and by skops alone
    assert (tmp_path / "runs" / "notebook" / "ridge.skops").is_file()
    again = ns["again"].predict(task)[list(model.outputs)].to_numpy()
    np.testing.assert_array_equal(again, model.predict(task)[list(model.outputs)].to_numpy())
    X = np.zeros((3, len(model.metadata["features"])))
    np.testing.assert_array_equal(ns["pipeline"].predict(X), model.estimator.predict(X))
    # one's own model: registered, tuned over its grid, scored on the same samples
    own, own_result = ns["own"], ns["own_result"]
    assert type(own.estimator[-1]).__name__ == "KernelRidge"
    assert own.metadata["resolved_params"]["alpha"] in (0.1, 1.0)
    assert own_result.n == result.n


@pytest.fixture(autouse=True)
def _forget_registered_models():
    yield
    import exogen

    exogen.unregister_model("kernel_ridge")  # the page's own models: no other test sees them
    exogen.unregister_model("sindy")


def test_the_sindy_block_runs_with_the_sysid_extra(tmp_path, monkeypatch):
    pytest.importorskip("pysindy", reason="the sysid extra (optional)")
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    exec(compile(blocks() + "\n" + blocks("sysid"), str(PAGE), "exec"), ns)
    sindy, terms, kept = ns["sindy"], ns["terms"], ns["kept"]
    assert ns["sindy_result"].skill > 0  # beats constant velocity, as the page says
    # 12 inputs: 1 + 12 + 12 * 13 / 2 polynomial terms of degree at most 2
    assert len(terms) == 1 + 12 + 12 * 13 // 2
    assert (kept < len(terms)).all()  # sparse: STLSQ dropped terms of every state
    assert sindy.metadata["resolved_params"]["threshold"] in (0.001, 0.01)
