"""The synthetic MyoPro: determinism, the schema of the real files, the filter of the real
pipeline, the ground-truth dynamics, and the designed order of cross-task transfer."""

from __future__ import annotations

import json
import socket

import numpy as np
import pandas as pd
import pytest
from sklearn.ensemble import ExtraTreesRegressor
from sklearn.metrics import r2_score
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data import pearl
from exogen.data.processed import load_processed
from exogen.data.registry import DatasetSource
from exogen.data.schema import (
    BACKWARD_DELTAS,
    BLOCK,
    INPUTS,
    PROCESSED_COLUMNS,
    RECORDING,
    ROBOT_ACTION,
    SIGNALS,
    STATE,
    TASK_CODES,
    USER_ACTION,
)
from exogen.data.synthetic import (
    BLOCK_ROWS,
    SyntheticDataset,
    delta_noise,
    true_dynamics,
)
from exogen.data.synthetic.model import WARMUP, steady_state_gain
from exogen.data.synthetic.tasks import SWEEP_BLOCKS
from exogen.datasets import dataset_names, get_dataset
from exogen.errors import ConfigError, UnknownNameError
from exogen.kalman import linear_kalman
from exogen.kalman_params import KalmanParams
from exogen.samples import build_samples

BLOCKS = 18  # two rows of the sweep: fast, and every triceps level


@pytest.fixture(scope="module")
def small() -> SyntheticDataset:
    return SyntheticDataset(participants=2, blocks=BLOCKS)


def test_registered_selectable_and_a_dataset_source():
    assert "synthetic" in dataset_names()
    source = get_dataset("synthetic", participants=1, blocks=2, tasks=["H", "P"])
    assert isinstance(source, SyntheticDataset)
    assert isinstance(source, DatasetSource)
    assert source.name == "synthetic"
    assert source.participants() == (1,)
    assert source.tasks() == ("H", "P")
    default = get_dataset("synthetic")
    assert default.participants() == (1, 2, 3)
    assert default.tasks() == TASK_CODES
    assert (default.blocks, default.block_rows) == (SWEEP_BLOCKS, BLOCK_ROWS) == (81, 196)


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"participants": 0}, "participants"),
        ({"blocks": 82}, "blocks"),
        ({"blocks": 2.5}, "blocks"),
        ({"block_rows": 1}, "block_rows"),
        ({"noise": -0.1}, "noise"),
        ({"noise": float("inf")}, "noise"),
        ({"seed": -1}, "seed"),
        ({"tasks": []}, "tasks"),
    ],
)
def test_bad_parameters_name_the_field(params, field):
    with pytest.raises(ConfigError, match=field):
        get_dataset("synthetic", **params)


def test_unknown_names_list_the_valid_ones(small):
    with pytest.raises(UnknownNameError, match="valid: H, V, LR, RL, E, P"):
        SyntheticDataset(tasks=["H", "X"])
    with pytest.raises(UnknownNameError, match="valid: 1, 2"):
        small.load_task(3, "H")
    with pytest.raises(UnknownNameError, match="valid: H"):
        SyntheticDataset(tasks="H", blocks=1).load_task(1, "V")
    with pytest.raises(ConfigError, match="colour"):
        get_dataset("synthetic", colour="red")


def test_frame_has_the_sweep_the_schema_and_backward_deltas(small):
    frame = small.load_task(2, "E")
    assert len(frame) == BLOCKS * BLOCK_ROWS
    assert set(SIGNALS) <= set(frame.columns)
    assert (frame["participant"] == 2).all() and (frame["task"] == "E").all()
    assert (frame[RECORDING] == 0).all()
    assert np.array_equal(frame[BLOCK].to_numpy(), np.repeat(np.arange(BLOCKS), BLOCK_ROWS))
    # the 9 x 9 sweep: biceps 50 -> 10 outer, triceps 50 -> 10 inner, hand copies elbow
    per_block = frame.groupby(BLOCK)[list(ROBOT_ACTION)].agg(["min", "max"])
    for k in range(BLOCKS):
        row = per_block.loc[k]
        assert row.xs("min", level=1).equals(row.xs("max", level=1))  # constant in a block
        assert row[("biceps_threshold", "min")] == 50 - 5 * (k // 9)
        assert row[("triceps_threshold", "min")] == 50 - 5 * (k % 9)
    assert frame["hand_close_threshold"].equals(frame["biceps_threshold"])
    assert frame["hand_open_threshold"].equals(frame["triceps_threshold"])
    efforts = frame[list(USER_ACTION)].to_numpy()
    assert np.array_equal(efforts, np.round(efforts))
    assert efforts.min() >= 0 and efforts.max() <= 100
    assert efforts.std(axis=0).min() > 1  # the wearer works both muscles of both joints
    deltas = frame[list(BACKWARD_DELTAS)].to_numpy()
    assert np.isnan(deltas[0]).all() and np.isfinite(deltas[1:]).all()
    states = frame[list(STATE)].to_numpy()
    np.testing.assert_allclose(deltas[1:], np.diff(states, axis=0), rtol=0, atol=1e-12)


def test_same_seed_same_data_other_seed_other_noise_same_statistics():
    first = SyntheticDataset(participants=1, blocks=BLOCKS, seed=7).load_task(1, "RL")
    again = SyntheticDataset(participants=1, blocks=BLOCKS, seed=7).load_task(1, "RL")
    other = SyntheticDataset(participants=1, blocks=BLOCKS, seed=8).load_task(1, "RL")
    pd.testing.assert_frame_equal(first, again, check_exact=True)
    signals = list(STATE + USER_ACTION)
    a, b = first[signals].to_numpy(), other[signals].to_numpy()
    assert (np.abs(a - b).max(axis=0) > 0).all()  # every signal carries its own noise
    np.testing.assert_allclose(b.std(axis=0), a.std(axis=0), rtol=0.05)
    assert (np.abs(b.mean(axis=0) - a.mean(axis=0)) < 0.05 * a.std(axis=0) + 0.5).all()


def test_frames_are_cached_and_handed_out_as_copies(small):
    frame = small.load_task(1, "V")
    frame.loc[:, "elbow_angle"] = 0.0
    assert small._frames[(1, "V")]["elbow_angle"].abs().max() > 1.0
    pd.testing.assert_frame_equal(small.load_task(1, "V"), small.load_task(1, "V"))


def test_provenance_names_generator_parameters_and_seed():
    source = SyntheticDataset(participants=2, tasks="H,LR", blocks=3, block_rows=10, seed=5)
    provenance = source.provenance()
    assert provenance["dataset"] == "synthetic"
    assert provenance["generator_version"]
    assert provenance["seed"] == 5
    assert provenance["participants"] == [1, 2] and provenance["tasks"] == ["H", "LR"]
    assert (provenance["blocks"], provenance["block_rows"], provenance["noise"]) == (3, 10, 1.0)
    assert provenance["kalman"]["dt"] == KalmanParams().dt
    json.dumps(provenance)  # a results table can store it
    assert SyntheticDataset(seed=6).provenance()["seed"] == 6


def test_published_columns_survive_a_csv_round_trip_through_the_real_loader(small, tmp_path):
    raw = small.processed_frame(1, "P")
    assert list(raw.columns) == list(PROCESSED_COLUMNS)
    path = tmp_path / "Processed_data_P.csv"
    raw.to_csv(path)  # with the unnamed row-index column, as published
    assert path.read_text().splitlines()[0].startswith(",psi_gyro_E,filtered_gyro_z_E,")
    loaded = load_processed(path, participant=1, task="P")
    pd.testing.assert_frame_equal(loaded, small.load_task(1, "P"), check_exact=False, rtol=1e-12)


def test_logged_state_is_the_real_filter_applied_to_a_gyro_stream(small):
    """Steady-state filter: the angle integrates the gyro at dt_kf, so the reading is
    ``del_psi / dt_kf``; the real filter run on those readings gives back the states."""
    frame = small.load_task(1, "H")
    kalman = KalmanParams()
    for angle, rate in (("elbow_angle", "elbow_velocity"), ("wrist_angle", "wrist_velocity")):
        psi = frame[angle].to_numpy()
        readings = np.diff(psi, prepend=0.0) / kalman.dt
        filtered_angle, filtered_rate = linear_kalman(np.r_[np.zeros(WARMUP), readings], kalman)
        np.testing.assert_allclose(filtered_angle[WARMUP:], psi, rtol=0, atol=1e-9)
        np.testing.assert_allclose(filtered_rate[WARMUP:], frame[rate], rtol=0, atol=1e-9)
    assert 0.09 < steady_state_gain(kalman) < 0.1


def test_true_dynamics_is_exact_without_noise():
    source = SyntheticDataset(participants=1, blocks=4, noise=0.0)
    truth = true_dynamics(source, 1)
    for task in source.tasks():
        samples = build_samples(source.load_task(1, task))
        assert samples.input_names == INPUTS
        np.testing.assert_allclose(truth(samples.X), samples.Y, rtol=0, atol=1e-9)
    assert (delta_noise(source, 1) == 0).all()


@pytest.mark.parametrize("noise", [1.0, 2.0])
def test_true_dynamics_predicts_the_deltas_to_the_configured_noise(noise):
    source = SyntheticDataset(participants=2, tasks="H,LR", blocks=27, noise=noise, seed=3)
    for participant in source.participants():
        truth, sigma = true_dynamics(source, participant), delta_noise(source, participant)
        np.testing.assert_allclose(sigma, noise * delta_noise(SyntheticDataset(), participant))
        for task in source.tasks():
            samples = build_samples(source.load_task(participant, task))
            residual = samples.Y - truth(samples.X)
            np.testing.assert_allclose(residual.std(axis=0), sigma, rtol=0.03)
            assert (np.abs(residual.mean(axis=0)) < 0.05 * sigma).all()
            # the noise is new at every step: nothing in the inputs predicts it
            correlation = np.corrcoef(np.c_[samples.X[:, :4], samples.X[:, 8:], residual].T)
            assert np.abs(correlation[-4:, :-4]).max() < 0.05
            # what the truth leaves unexplained is the noise's share of the variance
            noise_share = sigma**2 / samples.Y.var(axis=0)
            r2 = r2_score(samples.Y, truth(samples.X), multioutput="raw_values")
            np.testing.assert_allclose(1.0 - r2, noise_share, rtol=0.07)


def test_participants_differ_in_limbs_and_noise_not_by_seed():
    one, two = SyntheticDataset(seed=0), SyntheticDataset(seed=1)
    assert one.participant(1) == two.participant(1)
    assert one.participant(1) != one.participant(2)
    assert len({float(delta_noise(one, p)[1]) for p in one.participants()}) == 3
    X = build_samples(one.load_task(1, "LR")).X[:500]
    assert np.abs(true_dynamics(one, 1)(X) - true_dynamics(one, 2)(X)).max() > 0.1


def test_broad_task_transfers_better_than_narrow_task():
    """H is designed to contain every task's region of the state space, LR to be small:
    trees trained on H score well on the other tasks, trees trained on LR do not, and H
    is the best home task of all six."""
    source = SyntheticDataset(participants=1)
    samples = {task: build_samples(source.load_task(1, task)) for task in source.tasks()}
    transfer = {}
    for home in source.tasks():
        model = ExtraTreesRegressor(n_estimators=20, min_samples_leaf=5, random_state=0)
        model.fit(samples[home].X, samples[home].Y)
        transfer[home] = {
            dest: r2_score(samples[dest].Y, model.predict(samples[dest].X))
            for dest in source.tasks()
            if dest != home
        }
    between = ("V", "RL", "E", "P")
    from_h = np.mean([transfer["H"][dest] for dest in between])
    from_lr = np.mean([transfer["LR"][dest] for dest in between])
    assert from_h > 0.75
    assert from_h > from_lr + 0.2
    assert all(transfer["H"][dest] > transfer["LR"][dest] for dest in between)
    score = {home: np.mean(list(scores.values())) for home, scores in transfer.items()}
    assert max(score, key=score.get) == "H"


def test_offline_download_error_names_both_ways_out(tmp_path, monkeypatch):
    with socket.socket() as probe:  # a port that nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    monkeypatch.delenv(pearl.DATA_DIR_ENV, raising=False)
    monkeypatch.setenv(pearl.CACHE_DIR_ENV, str(tmp_path / "cache" / "pearl"))
    monkeypatch.setenv(pearl.BASE_URL_ENV, f"http://127.0.0.1:{port}/")
    with pytest.raises(pearl.DownloadError) as info:
        pearl.fetch_file("participant1/Processed_data_H.csv")
    assert list(tmp_path.iterdir()) == []  # no empty cache folder left behind
    message = str(info.value)
    assert "\n" not in message
    assert "participant1/Processed_data_H.csv" in message
    assert "--dataset synthetic" in message
    assert pearl.DATA_DIR_ENV in message


def test_data_info_cli_describes_the_synthetic_dataset():
    result = CliRunner().invoke(app, ["data", "info", "--dataset", "synthetic"])
    assert result.exit_code == 0, result.output
    assert "synthetic: 3 participants x 6 tasks" in result.output
    assert result.output.count(str(SWEEP_BLOCKS * BLOCK_ROWS)) == 18
