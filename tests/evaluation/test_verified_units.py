"""Unit files carry their schema version and a checksum of their content; a unit file
that does not parse, fails its checksum, has the wrong shape or holds NaN statistics is
rejected by path, recomputed, and the study ends with a clean run's table."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from exogen.cli.main import app
from exogen.config.study import build_config, build_run_options
from exogen.experiments.study import run_study
from exogen.store.unit_store import Rejected, UnitStore
from tests.evaluation.study_fakes import FakeRegistry, PairsSource

#: 1 participant x 3 home tasks x 5 folds of ridge; 4 outputs
N_UNITS, N_OUTPUTS = 15, 4


def study(tmp_path: Path):
    raw = {
        "algorithms": ["ridge"],
        "selection": {"kind": "all"},
        "n_jobs": 1,
        "out": tmp_path / "study",
    }
    return run_study(
        build_config(raw), build_run_options(raw), dataset=PairsSource(), registry=FakeRegistry()
    )


def scores(table: pd.DataFrame) -> pd.DataFrame:
    """The rows whose values are numbers of the models (timings vary from run to run)."""
    return table[table["metric"].isin(["r2", "rmse", "mae"])].reset_index(drop=True)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def resealed(body: dict) -> str:
    """``body`` with the checksum the format defines: the sha256 of its canonical JSON
    (sorted keys, no spaces) without the checksum, as a writer would store it."""
    content = {k: v for k, v in body.items() if k != "checksum"}
    text = json.dumps(content, sort_keys=True, separators=(",", ":"))
    return json.dumps({**content, "checksum": hashlib.sha256(text.encode()).hexdigest()})


def first_test_set(body: dict) -> dict:
    return next(iter(body["tests"].values()))


def shortened(body: dict) -> str:
    first_test_set(body)["sse"].pop()
    return resealed(body)


def with_nan(body: dict) -> str:
    first_test_set(body)["sst"][0] = math.nan
    return resealed(body)


def without_outputs(body: dict) -> str:
    del body["outputs"]
    return resealed(body)


def edited(body: dict) -> str:
    first_test_set(body)["sse"][0] *= 0.5  # a better score, without a new checksum
    return json.dumps(body)


#: how each damaged unit is made, and the reason the store gives for it
DAMAGES = {
    "a JSON list": (lambda body: "[]", "not a JSON object (a list)"),
    "a JSON string": (lambda body: '"units"', "not a JSON object (a str)"),
    "truncated JSON": (lambda body: json.dumps(body)[:40], "not valid JSON"),
    "wrong-length statistics": (
        shortened,
        f"'sse' is not a list of {N_OUTPUTS} numbers (one per output)",
    ),
    "NaN statistics": (with_nan, "'sst' holds a value that is not a finite non-negative number"),
    "a missing field": (without_outputs, "field 'outputs' missing"),
    "an edited number": (
        edited,
        "checksum does not match the content (changed after it was written)",
    ),
}


@pytest.fixture(scope="module")
def clean(tmp_path_factory):
    return study(tmp_path_factory.mktemp("clean"))


def test_unit_files_carry_their_schema_and_the_checksum_of_their_content(tmp_path):
    outcome = study(tmp_path)
    store = UnitStore(outcome.out / "units")
    for key in store.finished():
        body = json.loads(store.path(key).read_text())
        assert body["schema"] == 1
        assert json.loads(resealed(body))["checksum"] == body["checksum"]
        assert store.load(key) == {k: v for k, v in body.items() if k not in ("schema", "checksum")}
    assert store.verify() == [] and store.rejected == []
    assert outcome.summary["store"] == {
        "rejected": 0,
        "rejected_first": [],
        "computed_twice": 0,
        "computed_again": 0,
    }


@pytest.mark.parametrize("damage", list(DAMAGES))
def test_a_damaged_unit_is_rejected_by_path_and_recomputed_to_a_clean_table(
    tmp_path, clean, damage
):
    make, reason = DAMAGES[damage]
    first = study(tmp_path)
    store = UnitStore(first.out / "units")
    victim = store.path(sorted(store.finished())[3])
    victim.write_text(make(json.loads(victim.read_text())))
    others = {p: sha256(p) for p in store.directory.glob("*/*.json") if p != victim}

    rerun = study(tmp_path)
    notes = rerun.summary["store"]
    assert notes["rejected"] == 1 and notes["computed_twice"] == 0
    assert notes["rejected_first"][0]["path"] == str(victim)
    assert reason in notes["rejected_first"][0]["reason"]
    assert rerun.summary["units"]["computed"] == 1
    assert rerun.summary["units"]["reused"] == N_UNITS - 1
    assert any(str(victim) in message for message in rerun.summary["warnings"])
    pd.testing.assert_frame_equal(scores(rerun.results), scores(clean.results))
    assert {p: sha256(p) for p in others} == others  # the good units were not touched
    assert UnitStore(store.directory).verify() == []  # the bad file was replaced


def test_verify_lists_every_bad_unit_and_the_cli_exits_4(tmp_path):
    outcome = study(tmp_path)
    store = UnitStore(outcome.out / "units")
    keys = sorted(store.finished())
    damaged = {}
    for key, name in zip(keys, ("a JSON list", "an edited number"), strict=False):
        make, reason = DAMAGES[name]
        store.path(key).write_text(make(json.loads(store.path(key).read_text())))
        damaged[store.path(key)] = reason
    before = {p: sha256(p) for p in store.directory.rglob("*") if p.is_file()}
    assert store.verify() == sorted(Rejected(path, why) for path, why in damaged.items())

    runner = CliRunner()
    result = runner.invoke(app, ["study", "--verify-units", "--unit-store", str(store.directory)])
    assert result.exit_code == 4  # a check failed
    lines = [line for line in result.output.splitlines() if line.strip()]
    assert lines == [f"{path}: {why}" for path, why in sorted(damaged.items())] + [
        f"2 bad unit file(s) in {store.directory}"
    ]
    assert {p: sha256(p) for p in store.directory.rglob("*") if p.is_file()} == before

    study(tmp_path)  # recomputes both
    result = runner.invoke(app, ["study", "--verify-units", "--unit-store", str(store.directory)])
    assert result.exit_code == 0
    assert result.output.strip() == f"0 bad unit file(s) in {store.directory}"


def test_a_unit_computed_twice_keeps_the_first_file_and_is_counted(tmp_path):
    outcome = study(tmp_path)
    directory = outcome.out / "units"
    key = sorted(UnitStore(directory).finished())[0]
    path = UnitStore(directory).path(key)
    record = UnitStore(directory).load(key)
    before = sha256(path)
    second = UnitStore(directory, writer="another-study")
    again = {**record, "fit_seconds": record["fit_seconds"] + 1.0}  # the same unit, rerun
    assert second.save(again) == path
    assert sha256(path) == before
    assert second.computed_twice() == (1, 0)
    assert second.computed_twice() == (0, 0)  # read once
    assert UnitStore(directory, writer="a third").computed_twice() == (0, 0)


def test_a_unit_a_study_computes_twice_itself_is_told_from_another_studys(tmp_path):
    """What a dask worker that dies causes: the results it held are computed again by the
    same study, and the store finds them stored by that study's first attempt. Not
    "another study at the same time" (the warning of issue 37, 23 times, none ran)."""
    directory = tmp_path / "shared-store"
    first = study(tmp_path)
    keys = sorted(UnitStore(first.out / "units").finished())
    stored = {key: UnitStore(first.out / "units").load(key) for key in keys[:3]}
    this_study = UnitStore(directory, writer="this-study")
    other = UnitStore(directory, writer="other-study")
    for key in keys[:2]:
        this_study.save(stored[key])  # its first attempts
    this_study.save(stored[keys[0]])  # computed again after a worker was lost
    this_study.save(stored[keys[1]])
    other.save(stored[keys[2]])
    this_study.save(stored[keys[2]])  # stored meanwhile by the other study
    assert this_study.computed_twice() == (1, 2)
    assert other.computed_twice() == (0, 0)
