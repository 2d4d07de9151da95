"""The 8 available Model files and the rows of its published Processed file each one
became (first row, row count), measured once on the files; the tests check them."""

from __future__ import annotations

#: Model file -> (Processed file, first row, rows): measured once by hand on the files
SLICES: dict[str, tuple[str, int, int]] = {
    "participant1/Model_data_20231212-104544_V.csv": ("participant1/Processed_data_V.csv", 0, 5223),
    "participant1/Model_data_20231212-114813_LeftFootRightEye.csv": (
        "participant1/Processed_data_LR.csv",
        14028,
        770,
    ),
    "participant1/Model_data_20231212-115301_RightFootLeftEye.csv": (
        "participant1/Processed_data_RL.csv",
        0,
        4176,
    ),
    "participant1/Model_data_20231212-115853_RightFootLeftEye.csv": (
        "participant1/Processed_data_RL.csv",
        4176,
        9437,
    ),
    "participant1/Model_data_20231212-125253_Push.csv": (
        "participant1/Processed_data_P.csv",
        13202,
        1109,
    ),
    "participant2/Model_data_20231210-163441_Push.csv": (
        "participant2/Processed_data_P.csv",
        12016,
        5188,
    ),
    "participant3/Model_data_20231212-132722_H.csv": (
        "participant3/Processed_data_H.csv",
        14183,
        1713,
    ),
    "participant3/Model_data_20231212-153311_LeftFootRightEye.csv": (
        "participant3/Processed_data_LR.csv",
        10767,
        4681,
    ),
}
MODEL_FILES = tuple(sorted(SLICES))
