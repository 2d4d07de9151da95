"""The data quality report: each check on a crafted frame with exactly one defect, the
cross-task and device-stream checks, the JSON schema, the real recordings and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.data.pearl import PARTICIPANTS, processed_path
from exogen.data.processed import canonical_from_processed
from exogen.data.quality import (
    FINDING_FIELDS,
    QualityLimits,
    Severity,
    Where,
    assess_dataset,
    assess_files,
    assess_frame,
    assess_frames,
    assess_participant,
    assess_stream,
    findings_to_frame,
    findings_to_json,
)
from exogen.data.quality import assess as quality_assess
from exogen.data.quality.once import FindingsMemo
from exogen.data.quality.stream import imu_fields
from exogen.data.schema import PROCESSED_TO_CANONICAL, TASK_CODES
from exogen.errors import ConfigError, DataError

# --- crafted Processed frames -------------------------------------------------------

GRID = [(b, t) for b in range(50, 5, -5) for t in range(50, 5, -5)]  # the sweep order
ROWS = 60  # rows per threshold block (the default short-block limit is 50)
PERIOD = 100  # rows per movement cycle of the crafted elbow
STATES = {
    "psi_gyro_E": "del_psi_gyro_E",
    "filtered_gyro_z_E": "del_gyro_z_deg_E",
    "psi_gyro_H": "del_psi_gyro_H",
    "filtered_gyro_z_H": "del_gyro_z_deg_H",
}


def clean_raw(blocks: list[tuple[int, int, int]] | None = None) -> pd.DataFrame:
    """Published Processed columns (deltas not yet filled) of a defect-free recording:
    the full 9x9 sweep, independent hand thresholds, efforts inside 0..100, cyclic angles."""
    blocks = blocks if blocks is not None else [(b, t, ROWS) for b, t in GRID]
    sizes = [n for _, _, n in blocks]
    k = np.arange(sum(sizes), dtype=np.float64)
    biceps = np.repeat([float(b) for b, _, _ in blocks], sizes)
    triceps = np.repeat([float(t) for _, t, _ in blocks], sizes)
    return pd.DataFrame(
        {
            "psi_gyro_E": 40 * np.sin(2 * np.pi * k / PERIOD),
            "filtered_gyro_z_E": 50 * np.cos(2 * np.pi * k / PERIOD),
            "psi_gyro_H": 30 * np.sin(2 * np.pi * k / 70),
            "filtered_gyro_z_H": 55 * np.cos(2 * np.pi * k / 70),
            "Bi_cl_E_T": biceps,
            "Tr_op_E_T": triceps,
            "Cl_cl_E_T": biceps + 1,
            "Op_op_E_T": triceps + 1,
            "Bi_cl_effort": np.round(50 + 30 * np.sin(2 * np.pi * k / 37)),
            "Tr_op_effort": np.round(50 + 30 * np.cos(2 * np.pi * k / 53)),
            "Cl_cl_effort": np.round(45 + 25 * np.sin(2 * np.pi * k / 41 + 1)),
            "Op_op_effort": np.round(55 + 25 * np.sin(2 * np.pi * k / 29 + 2)),
        }
    )


def loaded(
    raw: pd.DataFrame, starts: tuple[int, ...] = (0,), participant: int = 1, task: str = "H"
) -> pd.DataFrame:
    """Fill the backward deltas (NaN at each ``starts`` row) and load like a real file."""
    raw = raw.copy()
    for state, delta in STATES.items():
        raw[delta] = raw[state].diff()
        raw.loc[list(starts), delta] = np.nan
    return canonical_from_processed(raw, source="crafted.csv", participant=participant, task=task)


def warnings_of(frame: pd.DataFrame, limits: QualityLimits = QualityLimits()) -> dict:
    """check -> findings of severity warning or error."""
    found: dict[str, list] = {}
    for finding in assess_frame(frame, limits):
        if finding.severity is not Severity.INFO:
            found.setdefault(finding.check, []).append(finding)
    return found


def test_clean_crafted_frame_has_no_findings():
    assert assess_frame(loaded(clean_raw())) == []


def test_near_constant_channel_by_std():
    raw = clean_raw()
    raw["Bi_cl_effort"] = 2.0
    raw.loc[::200, "Bi_cl_effort"] = 3.0  # 0.5% of rows: std sqrt(p(1-p)) ~ 0.07
    found = warnings_of(loaded(raw))
    assert set(found) == {"constant_channel"}
    (finding,) = found["constant_channel"]
    p = len(raw.loc[::200]) / len(raw)
    assert finding.column == "biceps_effort"
    assert finding.value == pytest.approx(np.sqrt(p * (1 - p)))
    # the threshold is a parameter: with a tighter std and no mode rule it is fine
    assert warnings_of(loaded(raw), QualityLimits(min_std=0.05, max_mode_fraction=1.01)) == {}


def test_near_constant_channel_by_most_common_value():
    raw = clean_raw()
    raw["Tr_op_effort"] = 30.0
    raw.loc[::200, "Tr_op_effort"] = 90.0  # std ~ 4, but one value on 99.5% of rows
    found = warnings_of(loaded(raw))
    assert set(found) == {"constant_channel"}
    assert found["constant_channel"][0].column == "triceps_effort"
    assert found["constant_channel"][0].value > 4
    assert warnings_of(loaded(raw), QualityLimits(max_mode_fraction=0.999)) == {}


def test_saturated_channel_warning_and_info():
    raw = clean_raw()
    n = len(raw)
    raw.loc[: int(0.7 * n) - 1, "Cl_cl_effort"] = 100.0
    findings = assess_frame(loaded(raw))
    assert [(f.check, f.severity, f.column) for f in findings] == [
        ("saturated_channel", Severity.WARNING, "hand_close_effort")
    ]
    assert findings[0].value == pytest.approx(0.7)

    raw = clean_raw()
    raw.loc[: int(0.2 * n) - 1, "Op_op_effort"] = 0.0  # the lower bound, 20%: info only
    findings = assess_frame(loaded(raw))
    assert [(f.check, f.severity, f.column) for f in findings] == [
        ("saturated_channel", Severity.INFO, "hand_open_effort")
    ]
    assert findings[0].value == pytest.approx(0.2)


def test_duplicate_column_names_the_copy_and_the_original():
    raw = clean_raw()
    raw["Op_op_E_T"] = raw["Tr_op_E_T"]
    found = warnings_of(loaded(raw))
    assert set(found) == {"duplicate_column"}
    (finding,) = found["duplicate_column"]
    assert (finding.column, finding.value) == ("hand_open_threshold", "triceps_threshold")


def test_angle_range_without_net_drift():
    raw = clean_raw()
    raw["psi_gyro_E"] = 150 * np.sin(2 * np.pi * np.arange(len(raw)) / len(raw))
    found = warnings_of(loaded(raw))
    assert set(found) == {"angle_range"}
    (finding,) = found["angle_range"]
    assert finding.column == "elbow_angle" and finding.row == 0
    assert finding.value == pytest.approx(300, abs=0.1)


def test_angle_drift_end_minus_start():
    raw = clean_raw()
    ramp = np.linspace(0, 120, len(raw))
    raw["psi_gyro_H"] = 20 * np.sin(2 * np.pi * np.arange(len(raw)) / PERIOD) + ramp
    found = warnings_of(loaded(raw))
    assert set(found) == {"angle_drift"}
    (finding,) = found["angle_drift"]
    assert finding.column == "wrist_angle"
    expected = raw["psi_gyro_H"].iloc[-1] - raw["psi_gyro_H"].iloc[0]
    assert finding.value == pytest.approx(expected)


def test_recording_join_where_the_angles_restart():
    raw = clean_raw()
    join = 40 * ROWS  # a block boundary, and a whole number of elbow cycles
    k = np.arange(len(raw)) - join
    for column in ("psi_gyro_E", "psi_gyro_H"):
        raw.loc[join:, column] = raw[column].to_numpy()[k[join:]]  # restart from 0
    found = warnings_of(loaded(raw, starts=(0, join)))
    assert set(found) == {"recording_join"}
    (finding,) = found["recording_join"]
    assert finding.row == join
    assert finding.value == pytest.approx(-raw["psi_gyro_E"].iloc[join - 1])


def test_nan_row_inside_a_recording_is_not_a_join():
    raw = clean_raw()
    row = 2 * ROWS  # a block boundary; the elbow is at 40 sin(0.4 pi) = 38 deg there
    found = warnings_of(loaded(raw, starts=(0, row)))
    assert set(found) == {"nan_row"}
    (finding,) = found["nan_row"]
    assert finding.row == row
    assert finding.value == pytest.approx(40 * np.sin(2 * np.pi * row / PERIOD))


def test_short_block():
    blocks = [(b, t, 10 if (b, t) == (30, 25) else ROWS) for b, t in GRID]
    found = warnings_of(loaded(clean_raw(blocks)))
    assert set(found) == {"short_block"}
    (finding,) = found["short_block"]
    assert finding.value == 10
    assert finding.row == GRID.index((30, 25)) * ROWS


def test_threshold_off_grid():
    blocks = [(b, t, ROWS) for b, t in GRID] + [(12, 50, ROWS)]
    found = warnings_of(loaded(clean_raw(blocks)))
    assert set(found) == {"threshold_off_grid"}
    assert found["threshold_off_grid"][0].value == 1
    assert found["threshold_off_grid"][0].row == 81 * ROWS


def test_threshold_missing():
    blocks = [(b, t, ROWS) for b, t in GRID if (b, t) != (30, 30)]
    found = warnings_of(loaded(clean_raw(blocks)))
    assert set(found) == {"threshold_missing"}
    (finding,) = found["threshold_missing"]
    assert finding.value == 1 and "(30, 30)" in finding.message


def test_threshold_repeated():
    blocks = [(b, t, ROWS) for b, t in GRID] + [(50, 50, ROWS)]
    found = warnings_of(loaded(clean_raw(blocks)))
    assert set(found) == {"threshold_repeated"}
    (finding,) = found["threshold_repeated"]
    assert finding.value == 1 and finding.row == 81 * ROWS


# --- cross-task checks ------------------------------------------------------------------


def test_channel_constant_in_home_task_but_not_in_another():
    home = clean_raw()
    home["Bi_cl_effort"] = 2.0  # std 0: a plain scaler divides by 1
    frames = {"H": loaded(clean_raw(), task="H"), "V": loaded(home, task="V")}
    findings = assess_participant(frames)
    assert [(f.check, f.task, f.column) for f in findings] == [
        ("constant_in_home_task", "V", "biceps_effort")
    ]
    expected = np.abs(clean_raw()["Bi_cl_effort"] - 2.0).max()
    assert findings[0].value == pytest.approx(expected)

    home.loc[::200, "Bi_cl_effort"] = 3.0  # now std > 0: distances in standard deviations
    frames["V"] = loaded(home, task="V")
    (finding,) = assess_participant(frames)
    v = home["Bi_cl_effort"]
    expected = np.abs(clean_raw()["Bi_cl_effort"] - v.mean()).max() / v.std(ddof=0)
    assert finding.value == pytest.approx(expected)


def test_channel_constant_for_the_whole_participant():
    raws = {task: clean_raw() for task in ("H", "V")}
    for raw in raws.values():
        raw["Tr_op_effort"] = 5.0
    findings = assess_participant({t: loaded(r, task=t) for t, r in raws.items()})
    assert [(f.check, f.task, f.column, f.value) for f in findings] == [
        ("constant_for_participant", None, "triceps_effort", 0.0)
    ]


# --- each frame assessed once per process ----------------------------------------------


@pytest.fixture
def counted(monkeypatch):
    """A fresh memo, and how many times each frame check and each participant check ran."""
    calls = {"frame": 0, "participant": 0}

    def frame_check(frame, limits):
        calls["frame"] += 1
        return assess_frame(frame, limits)

    def participant_check(frames, limits):
        calls["participant"] += 1
        return assess_participant(frames, limits)

    monkeypatch.setattr(quality_assess, "ASSESSED", FindingsMemo())
    monkeypatch.setattr(quality_assess, "assess_frame", frame_check)
    monkeypatch.setattr(quality_assess, "assess_participant", participant_check)
    return calls


def two_tasks() -> dict[tuple[int, str], pd.DataFrame]:
    """Participant 1's H (clean) and V (biceps effort constant: one finding per file,
    one cross-task), as loaded."""
    dead = clean_raw()
    dead["Bi_cl_effort"] = 2.0
    return {(1, "H"): loaded(clean_raw(), task="H"), (1, "V"): loaded(dead, task="V")}


def test_a_frame_is_assessed_once_and_its_copies_get_its_findings(counted):
    first = assess_frames(two_tasks())
    assert [(f.check, f.task) for f in first] == [
        ("constant_channel", "V"),
        ("constant_in_home_task", "V"),
    ]
    assert counted == {"frame": 2, "participant": 1}
    again = assess_frames({key: frame.copy() for key, frame in two_tasks().items()})
    assert again == first
    assert counted == {"frame": 2, "participant": 1}  # nothing checked twice
    # other limits are another assessment
    assess_frames(two_tasks(), QualityLimits(min_std=0.1))
    assert counted == {"frame": 4, "participant": 2}


def test_a_changed_frame_is_assessed_again(counted):
    frames = two_tasks()
    assess_frames(frames)
    frames[(1, "H")]["hand_open_effort"] = 7.0  # one file changed: near-constant in H too
    findings = assess_frames(frames)
    assert counted == {"frame": 3, "participant": 2}  # H and the participant, not V
    assert sorted((f.check, f.task, f.column) for f in findings) == [
        ("constant_channel", "H", "hand_open_effort"),
        ("constant_channel", "V", "biceps_effort"),
        ("constant_in_home_task", "H", "hand_open_effort"),
        ("constant_in_home_task", "V", "biceps_effort"),
    ]


# --- device streams (Model files) -------------------------------------------------------


def stream(blocks: int = 5, rows: int = 100, pause: float = 0.3) -> pd.DataFrame:
    """A plain device stream: 20 Hz, a pause at each threshold change, noisy IMU."""
    n = blocks * rows
    step = np.full(n, 0.05)
    step[rows::rows] += pause
    rng = np.random.default_rng(1)
    imu = {c: rng.normal(size=n) for c in imu_fields("E") + imu_fields("H")}
    return pd.DataFrame(
        {"time": np.cumsum(step), "Bi_cl_E_T": np.repeat(np.arange(blocks) * 5 + 10, rows), **imu}
    )


def test_clean_stream_reports_only_the_threshold_pauses():
    findings = assess_stream(stream())
    assert [(f.check, f.severity, f.value) for f in findings] == [
        ("threshold_pause", Severity.INFO, 1.0)
    ]
    assert "4 of 4" in findings[0].message


def test_time_gap_away_from_a_threshold_change():
    frame = stream()
    frame.loc[250:, "time"] += 2.0
    (gap,) = [f for f in assess_stream(frame) if f.severity is Severity.WARNING]
    assert (gap.check, gap.row) == ("time_gap", 250)
    assert gap.value == pytest.approx(2.05)
    # without threshold columns the pauses cannot be told apart: all five steps are gaps
    findings = assess_stream(frame.drop(columns=["Bi_cl_E_T"]))
    assert [f.check for f in findings] == ["time_gap"]
    assert findings[0].message.startswith("5 time step(s)")


def test_time_going_backwards_is_a_gap():
    frame = stream()
    frame.loc[120, "time"] = frame.loc[118, "time"]
    (gap,) = [f for f in assess_stream(frame) if f.check == "time_gap"]
    assert gap.row == 120 and gap.value == pytest.approx(-0.05)
    assert gap.message.startswith("1 time step(s)")


def test_interpolated_imu_fraction_per_side():
    frame = stream()
    x = frame[list(imu_fields("E"))].to_numpy(copy=True)
    rows = np.arange(5, len(frame) - 1, 5)
    x[rows] = (x[rows - 1] + x[rows + 1]) / 2
    frame[list(imu_fields("E"))] = x
    (finding,) = [f for f in assess_stream(frame) if f.severity is Severity.WARNING]
    assert (finding.check, finding.column) == ("interpolated_imu", "IMU_E")
    assert finding.value == pytest.approx(len(rows) / (len(frame) - 2))


# --- schema, errors, datasets -----------------------------------------------------------


def test_json_and_frame_schema():
    findings = [
        Where(participant=2, task="V", file="f.csv").finding(
            Severity.WARNING, "example", "one line", column="c", row=np.int64(3), value=np.inf
        )
    ]
    records = json.loads(findings_to_json(findings))
    assert [list(r) for r in records] == [list(FINDING_FIELDS)]
    assert records[0] == {
        "severity": "warning",
        "check": "example",
        "participant": 2,
        "task": "V",
        "file": "f.csv",
        "column": "c",
        "row": 3,
        "value": None,  # not finite: strict JSON has no Infinity
        "message": "one line",
    }
    assert list(findings_to_frame([]).columns) == list(FINDING_FIELDS)


def test_a_finding_value_is_a_plain_number_or_text():
    where = Where(participant=1, task="H", file="f.csv")
    for value, plain in ((np.int64(7), 7), (np.float32(0.5), 0.5), (np.str_("c"), "c")):
        kept = where.finding(Severity.INFO, "example", "one line", value=value).value
        assert kept == plain and type(kept) is type(plain)
    with pytest.raises(TypeError, match="number, a text or None"):
        where.finding(Severity.INFO, "example", "one line", value=np.datetime64("2023-05-01"))


class CraftedSource:
    """A dataset of crafted frames; task V of participant 1 cannot be loaded."""

    name = "crafted"

    def participants(self):
        return (1, 2)

    def tasks(self):
        return ("H", "V")

    def load_task(self, participant, task):
        if (participant, task) == (1, "V"):
            raise DataError("missing column(s)", file="p1/V.csv", column="Tr_op_E_T")
        raw = clean_raw()
        if task == "V":
            raw["Op_op_effort"] = 50.0
        return loaded(raw, participant=participant, task=task)

    def provenance(self):
        return {}


def test_assess_dataset_reports_a_failed_load_and_goes_on():
    findings = assess_dataset(CraftedSource())
    assert [(f.severity, f.check, f.participant, f.task) for f in findings] == [
        (Severity.ERROR, "load_failed", 1, "V"),
        (Severity.WARNING, "constant_channel", 2, "V"),
        (Severity.WARNING, "constant_in_home_task", 2, "V"),
    ]
    failed = findings[0]
    assert (failed.file, failed.column) == ("p1/V.csv", "Tr_op_E_T")
    assert assess_dataset(CraftedSource(), participants=[2], tasks=["H"]) == []
    with pytest.raises(ConfigError, match="participant"):
        assess_dataset(CraftedSource(), participants=[7])


def test_assess_files_turns_unloadable_files_into_errors(tmp_path):
    folder = tmp_path / "participant4"
    folder.mkdir()
    raw = clean_raw()
    for state, delta in STATES.items():
        raw[delta] = raw[state].diff()
    good = folder / "Processed_data_P.csv"
    raw.to_csv(good)
    broken = folder / "Processed_data_E.csv"
    raw.drop(columns=["Bi_cl_effort"]).to_csv(broken)
    unnamed = tmp_path / "recording.csv"
    raw.to_csv(unnamed)
    findings = assess_files([good, broken, unnamed])
    assert [(f.severity, f.check, f.file) for f in findings] == [
        (Severity.ERROR, "load_failed", str(broken)),
        (Severity.ERROR, "load_failed", str(unnamed)),
    ]
    assert findings[0].column == "Bi_cl_effort" and findings[0].participant == 4
    assert "no task" in findings[1].message


# --- the real recordings ----------------------------------------------------------------


@pytest.fixture(scope="module")
def real(pearl) -> pd.DataFrame:
    return findings_to_frame(assess_dataset(pearl))


def _where(real: pd.DataFrame, check: str, **equal) -> pd.DataFrame:
    rows = real[real["check"] == check]
    for key, value in equal.items():
        rows = rows[rows[key] == value]
    return rows


def test_real_files_load_without_errors(real):
    assert not (real["severity"] == "error").any()


#: the 12 model inputs under their published names
PROCESSED_INPUTS = (
    "psi_gyro_E", "filtered_gyro_z_E", "psi_gyro_H", "filtered_gyro_z_H",
    "Bi_cl_E_T", "Tr_op_E_T", "Cl_cl_E_T", "Op_op_E_T",
    "Bi_cl_effort", "Tr_op_effort", "Cl_cl_effort", "Op_op_effort",
)  # fmt: skip


@pytest.fixture(scope="module")
def raw_inputs(pearl_root) -> dict[tuple[int, str], pd.DataFrame]:
    """The input columns of every study file, read with plain pandas (no exogen loader)."""
    return {
        (p, t): pd.read_csv(pearl_root / f"participant{p}/Processed_data_{t}.csv")[
            list(PROCESSED_INPUTS)
        ]
        for p in PARTICIPANTS
        for t in TASK_CODES
    }


def test_real_participant3_biceps_is_dead_in_four_tasks(real, raw_inputs):
    # By hand: a channel is near-constant where its population std is under min_std or one
    # value covers max_mode_fraction of the rows (the documented rule).
    limits = QualityLimits()
    spread = {
        (p, t, column): (values.std(ddof=0), values.value_counts(normalize=True).iloc[0])
        for (p, t), frame in raw_inputs.items()
        for column, values in frame.items()
    }
    dead = {
        key: std
        for key, (std, share) in spread.items()
        if std < limits.min_std or share >= limits.max_mode_fraction
    }
    assert set(dead) == {(3, t, "Bi_cl_effort") for t in ("LR", "RL", "E", "P")}

    constant = _where(real, "constant_channel")
    keys = constant[["participant", "task", "column"]].itertuples(index=False, name=None)
    reported = dict(zip(keys, constant["value"], strict=True))
    assert reported == pytest.approx(
        {(p, t, PROCESSED_TO_CANONICAL[c]): std for (p, t, c), std in dead.items()}, abs=1e-12
    )

    # A scaler fitted on a dead task: how many of its standard deviations (units where the
    # std is 0) the rows of the tasks where the channel varies (H, V) lie from its mean.
    biceps = {t: raw_inputs[(3, t)]["Bi_cl_effort"] for t in TASK_CODES}
    varying = [t for t in TASK_CODES if (3, t, "Bi_cl_effort") not in dead]
    assert varying == ["H", "V"]
    expected = {}
    for home in ("LR", "RL", "E", "P"):
        mean, std = biceps[home].mean(), biceps[home].std(ddof=0)
        expected[home] = max((biceps[t] - mean).abs().max() for t in varying) / (std or 1.0)
    home = _where(real, "constant_in_home_task", participant=3, column="biceps_effort")
    assert dict(zip(home["task"], home["value"], strict=True)) == pytest.approx(expected)
    assert len(_where(real, "constant_in_home_task")) == 4


def test_real_hand_thresholds_copy_the_elbow_ones_in_every_file(real):
    duplicates = _where(real, "duplicate_column")
    pairs = set(duplicates[["participant", "task", "column"]].itertuples(index=False, name=None))
    expected = {
        (p, t, copy)
        for p in PARTICIPANTS
        for t in TASK_CODES
        for copy in ("hand_close_threshold", "hand_open_threshold")
    }
    assert pairs == expected
    assert set(duplicates["value"]) == {"biceps_threshold", "triceps_threshold"}


def test_real_recording_joins(real, pearl):
    joins = _where(real, "recording_join")
    assert 14028 in set(_where(joins, "recording_join", participant=1, task="LR")["row"])
    for (p, t), rows in joins.groupby(["participant", "task"]):
        frame = pearl.load_task(p, t)
        starts = frame.loc[frame["recording"].diff() == 1, "row"]
        assert sorted(rows["row"]) == sorted(starts)
    assert _where(real, "nan_row").empty


def test_real_hand_close_saturation(real, pearl):
    saturated = _where(real, "saturated_channel", column="hand_close_effort")
    warned = saturated[saturated["severity"] == "warning"]
    assert set(warned[["participant", "task"]].itertuples(index=False, name=None)) == {
        (1, "H"), (1, "V"), (1, "RL"), (1, "E"), (1, "P"),
        (3, "H"), (3, "LR"), (3, "RL"), (3, "E"), (3, "P"),
    }  # fmt: skip
    assert warned["value"].between(0.55, 0.95).all()
    frame = pearl.load_task(3, "H")
    reported = _where(warned, "saturated_channel", participant=3, task="H")["value"].item()
    assert reported == pytest.approx((frame["hand_close_effort"] >= 100).mean())


def elbow_lines(path: Path) -> pd.DataFrame:
    """A Model file's elbow-device lines, read with plain pandas (no exogen loader)."""
    raw = pd.read_csv(path, dtype={"device_type": str}, low_memory=False)
    return raw[raw["device_type"] == "E"].reset_index(drop=True)


def test_real_model_files(pearl_root):
    models = {
        (3, "H"): pearl_root / "participant3/Model_data_20231212-132722_H.csv",
        (1, "V"): pearl_root / "participant1/Model_data_20231212-104544_V.csv",
    }
    not_a_study_file = pearl_root / "participant2/Processed_data_H_new.csv"
    found = findings_to_frame(assess_files([*models.values(), not_a_study_file]))
    limit = QualityLimits().max_time_step
    gap_counts = {}
    for (participant, task), path in models.items():
        lines = elbow_lines(path)
        at = {"participant": participant, "task": task}
        # time steps over the limit (or not increasing), at a threshold change or not
        step = np.diff(lines["time"].to_numpy())
        thresholds = lines[["Bi_cl_E_T", "Tr_op_E_T", "Cl_cl_E_T", "Op_op_E_T"]].to_numpy()
        change = (thresholds[1:] != thresholds[:-1]).any(axis=1)
        long = (step > limit) | (step <= 0)
        pause = _where(found, "threshold_pause", **at)
        assert pause["value"].item() == pytest.approx((change & long).sum() / change.sum())
        gaps = np.flatnonzero(long & ~change)
        gap_counts[(participant, task)] = len(gaps)
        reported = _where(found, "time_gap", **at)
        if len(gaps):
            worst = gaps[np.argmax(np.abs(step[gaps]))]
            assert (reported["row"].item(), reported["value"].item()) == pytest.approx(
                (worst + 1, step[worst])
            )
        else:
            assert reported.empty
        # IMU lines that are the midpoint of their neighbours, per side
        for side in "EH":
            imu = lines[[f"{s}_{a}_{side}" for s in ("accl", "gyro", "mag") for a in "xyz"]]
            x = imu.to_numpy()
            midpoint = np.isclose(x[1:-1], (x[:-2] + x[2:]) / 2, rtol=1e-9, atol=1e-9)
            fraction = midpoint.all(axis=1).mean()
            reported = _where(found, "interpolated_imu", column=f"IMU_{side}", **at)
            if fraction >= QualityLimits().max_interpolated_fraction:
                assert reported["value"].item() == pytest.approx(fraction)
            else:
                assert reported.empty
    # the hand computation finds what docs/data-quality.md says: one gap, in 1 V
    assert gap_counts == {(3, "H"): 0, (1, "V"): 1}
    failed = _where(found, "load_failed")
    assert failed["file"].item().endswith("Processed_data_H_new.csv")


# --- the command ------------------------------------------------------------------------

runner = CliRunner()


def test_cli_json_lists_the_findings_and_exits_0(pearl):
    result = runner.invoke(app, ["data", "quality", "--json", "-p", "1", "-p", "3"])
    assert result.exit_code == 0, result.output
    records = json.loads(result.stdout)
    assert all(list(r) == list(FINDING_FIELDS) for r in records)
    keys = {(r["check"], r["participant"], r["task"], r["column"], r["row"]) for r in records}
    assert ("recording_join", 1, "LR", None, 14028) in keys
    for task in ("LR", "RL", "E", "P"):
        assert ("constant_channel", 3, task, "biceps_effort", None) in keys
        assert ("constant_in_home_task", 3, task, "biceps_effort", None) in keys
    assert ("duplicate_column", 1, "H", "hand_close_threshold", None) in keys
    assert ("saturated_channel", 3, "H", "hand_close_effort", None) in keys
    assert {r["participant"] for r in records} == {1, 3}


def test_cli_table_and_severity_filter(pearl):
    result = runner.invoke(app, ["data", "quality", "-p", "3", "-t", "E", "-t", "H"])
    assert result.exit_code == 0, result.output
    assert "constant_in_home_task" in result.stdout and "saturated_channel" in result.stdout
    result = runner.invoke(
        app, ["data", "quality", "--json", "-p", "2", "--min-severity", "warning"]
    )
    assert result.exit_code == 0
    severities = {r["severity"] for r in json.loads(result.stdout)}
    assert severities == {"warning"}


def test_cli_exits_4_on_an_unusable_file(tmp_path):
    folder = tmp_path / "participant1"
    folder.mkdir()
    broken = folder / "Processed_data_H.csv"
    broken.write_text("a,b\n1,2\n")
    result = runner.invoke(app, ["data", "quality", "--json", str(broken)])
    assert result.exit_code == 4  # the check failed
    (record,) = json.loads(result.stdout)
    assert (record["severity"], record["check"], record["file"]) == (
        "error",
        "load_failed",
        str(broken),
    )


def test_cli_rejects_files_with_dataset(tmp_path):
    result = runner.invoke(app, ["data", "quality", "-d", "x", str(tmp_path / "f.csv")])
    assert result.exit_code == 2
    assert "not both" in result.stderr


def test_processed_path_is_what_the_loader_names(pearl, real):
    # the file of each finding is the verified path of that participant's task
    row = _where(real, "recording_join", participant=1, task="LR").iloc[0]
    assert Path(row["file"]).as_posix().endswith(processed_path(1, "LR"))


def test_a_path_that_is_no_file_is_named_as_such(tmp_path):
    """A missing ``nope.csv`` was blamed on its name ("no task in the file name")."""
    missing, folder = tmp_path / "nope.csv", tmp_path / "participant1" / "Processed_data_H.csv"
    folder.mkdir(parents=True)
    result = runner.invoke(app, ["data", "quality", "--json", str(missing), str(folder)])
    assert result.exit_code == 4
    messages = [(f["check"], f["file"], f["message"]) for f in json.loads(result.stdout)]
    assert messages == [
        ("load_failed", str(missing), "unusable: no such file"),
        ("load_failed", str(folder), "unusable: is a folder, not a file"),
    ]
