"""Canonical column names, their roles and units, and the tasks of the study.

Everything downstream of the loaders speaks these names only: the published file names
(``psi_gyro_E``, ``Bi_cl_E_T``, ...) are mapped once, here, so that a reader of a results
table or a figure never has to decode them.

The model of the study is ``x[t+1] = x[t] + f(x[t], u[t], v[t])`` with
``x`` the state (4), ``u`` the robot action (the device's 4 sEMG thresholds) and ``v`` the
user action (the 4 sEMG efforts); see ``docs/protocol.md`` section 1.
"""

from __future__ import annotations

from dataclasses import dataclass

from exogen.errors import ConfigError, UnknownNameError

#: state x: elbow and wrist angle (degrees, integrated gyro) and angular velocity (deg/s)
STATE: tuple[str, ...] = ("elbow_angle", "elbow_velocity", "wrist_angle", "wrist_velocity")
#: robot action u: the device's sEMG thresholds (effort units 0..100)
ROBOT_ACTION: tuple[str, ...] = (
    "biceps_threshold",
    "triceps_threshold",
    "hand_close_threshold",
    "hand_open_threshold",
)
#: user action v: the wearer's sEMG efforts (0..100, device units)
USER_ACTION: tuple[str, ...] = (
    "biceps_effort",
    "triceps_effort",
    "hand_close_effort",
    "hand_open_effort",
)
#: the paper's 12 model inputs [x, u, v], in this order
INPUTS: tuple[str, ...] = STATE + ROBOT_ACTION + USER_ACTION
#: the two angles integrated open-loop from the gyro, which drift by hundreds of degrees
INTEGRATED_ANGLES: tuple[str, ...] = ("elbow_angle", "wrist_angle")
#: backward differences x[t] - x[t-1] as the published files carry them (NaN at a
#: recording's first row)
BACKWARD_DELTAS: tuple[str, ...] = tuple(f"{name}_backward_delta" for name in STATE)

#: bookkeeping columns added by the loaders
PARTICIPANT = "participant"
TASK = "task"
RECORDING = "recording"
BLOCK = "block"
ROW = "row"

#: published Processed-file column -> canonical name
PROCESSED_TO_CANONICAL: dict[str, str] = {
    "psi_gyro_E": "elbow_angle",
    "filtered_gyro_z_E": "elbow_velocity",
    "Bi_cl_effort": "biceps_effort",
    "Tr_op_effort": "triceps_effort",
    "Bi_cl_E_T": "biceps_threshold",
    "Tr_op_E_T": "triceps_threshold",
    "del_psi_gyro_E": "elbow_angle_backward_delta",
    "del_gyro_z_deg_E": "elbow_velocity_backward_delta",
    "psi_gyro_H": "wrist_angle",
    "filtered_gyro_z_H": "wrist_velocity",
    "Cl_cl_effort": "hand_close_effort",
    "Op_op_effort": "hand_open_effort",
    "Cl_cl_E_T": "hand_close_threshold",
    "Op_op_E_T": "hand_open_threshold",
    "del_psi_gyro_H": "wrist_angle_backward_delta",
    "del_gyro_z_deg_H": "wrist_velocity_backward_delta",
}
#: the published Processed columns in file order (after the unnamed row index)
PROCESSED_COLUMNS: tuple[str, ...] = tuple(PROCESSED_TO_CANONICAL)
CANONICAL_TO_PROCESSED: dict[str, str] = {v: k for k, v in PROCESSED_TO_CANONICAL.items()}

#: canonical signal columns of a loaded task frame, in a stable order
SIGNALS: tuple[str, ...] = INPUTS + BACKWARD_DELTAS

UNITS: dict[str, str] = {
    "elbow_angle": "deg",
    "elbow_velocity": "deg/s",
    "wrist_angle": "deg",
    "wrist_velocity": "deg/s",
    **{name: "effort units (0..100)" for name in ROBOT_ACTION + USER_ACTION},
    "elbow_angle_backward_delta": "deg per sample",
    "elbow_velocity_backward_delta": "deg/s per sample",
    "wrist_angle_backward_delta": "deg per sample",
    "wrist_velocity_backward_delta": "deg/s per sample",
}

#: the 4 input subsets a config can name (see ``resolve_inputs``)
INPUT_SETS: dict[str, tuple[str, ...]] = {
    "paper": INPUTS,
    "no_integrated_angles": tuple(c for c in INPUTS if c not in INTEGRATED_ANGLES),
}


@dataclass(frozen=True)
class Task:
    """A motion task: short code used everywhere, and the word in the published file names."""

    code: str
    name: str
    file_word: str


TASKS: tuple[Task, ...] = (
    Task("H", "Horizontal", "H"),
    Task("V", "Vertical", "V"),
    Task("LR", "Left foot to right eye", "LeftFootRightEye"),
    Task("RL", "Right foot to left eye", "RightFootLeftEye"),
    Task("E", "Eating", "Eating"),
    Task("P", "Pushing", "Push"),
)
TASK_CODES: tuple[str, ...] = tuple(t.code for t in TASKS)
_TASK_BY_CODE = {t.code: t for t in TASKS}
_TASK_BY_WORD = {t.file_word: t for t in TASKS}


def task(code: str) -> Task:
    """The task with this code; an ``UnknownNameError`` lists the valid codes."""
    try:
        return _TASK_BY_CODE[code]
    except KeyError:
        raise UnknownNameError("task", code, TASK_CODES) from None


def task_from_file_word(word: str) -> Task:
    """The task whose file-name word (``Push``, ``LeftFootRightEye``, ...) this is."""
    try:
        return _TASK_BY_WORD[word]
    except KeyError:
        raise UnknownNameError("task file word", word, tuple(_TASK_BY_WORD)) from None


def resolve_inputs(name_or_columns: str | tuple[str, ...] | list[str]) -> tuple[str, ...]:
    """Input columns from a named set (``paper``, ``no_integrated_angles``) or a column list."""
    if isinstance(name_or_columns, str):
        try:
            return INPUT_SETS[name_or_columns]
        except KeyError:
            raise UnknownNameError("input set", name_or_columns, tuple(INPUT_SETS)) from None
    columns = tuple(name_or_columns)
    if not columns:
        raise ConfigError(
            f"no input columns: name at least one, or a set ({', '.join(INPUT_SETS)})"
        )
    for column in columns:
        if column not in INPUTS:
            raise UnknownNameError("input column", column, INPUTS)
    return columns
