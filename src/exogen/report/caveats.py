"""What a reader must know about the recordings before trusting any number of the study.

Written for the report from our own measurements of the PeARL files (docs/protocol.md section 2.8);
each caveat is a short title and a paragraph.
"""

from __future__ import annotations

CAVEATS: tuple[tuple[str, str], ...] = (
    (
        "Angles drift",
        "The elbow and wrist angles are the open-loop integral of the gyroscope rate: a "
        "two-state linear Kalman filter on the gyro alone, with no accelerometer or "
        "magnetometer correction and no bias removal. They drift, to several hundred "
        "degrees in some files (742 degrees in one), so an angle is not an absolute "
        "posture and models that use it can learn the drift.",
    ),
    (
        "A Processed file joins recordings",
        "Each task's Processed file concatenates one or two device recordings. Every "
        "recording restarts its filters, so the angle restarts at 0 at every join; a NaN "
        "row in the backward differences marks the start of a recording. Differences are "
        "taken within a recording and within a threshold block, never across a seam.",
    ),
    (
        "Threshold blocks are separated by pauses",
        "Each task sweeps a 9 x 9 grid of sEMG thresholds (biceps 50 to 10, triceps 50 to "
        "10; the hand pair copies the elbow pair), each held for about 196 rows (about "
        "10 s at 20 Hz). In the 8 available Model files every one of the 161 threshold "
        "changes carries a pause: a time step of 0.21 to 0.41 s where rows are otherwise "
        "about 0.05 s (at most 0.13 s) apart. The one longer gap, 11.3 s, is not at a "
        "threshold change but before the last row of participant 1's V recording, where "
        "one sample spans it (a Processed file has no time column to show it). So a block "
        "is a contiguous segment; split recordings repeat or skip some combinations. "
        "(Measured on the elbow device's time column: `exogen data quality` on the Model "
        "files reports these as threshold_pause and time_gap.)",
    ),
    (
        "The filter's time step is not the sampling step",
        "The filter integrates with a constant 1/128 s while rows are about 0.049 s apart "
        "(20 Hz, quantised); the time column is not used. An integrated angle is therefore "
        "about (1/128) / 0.049 = 0.16 times the integral of the logged rate over real "
        "time: a consistent scale across files, not degrees of elbow motion.",
    ),
    (
        "The IMU stream may be misaligned with the efforts",
        "The IMU columns behave like a buffered stream of about 125 Hz logged one sample "
        "per 50 ms row, and 15 to 56% of IMU rows in some files are exact linear "
        "interpolations. The IMU-derived state may lag or lead the efforts and thresholds; "
        "the study still uses the Processed columns, as the paper did.",
    ),
    (
        "The paper's four trials are our interpretation",
        "The files show no structure of four trials per task: one threshold sweep per task "
        "and participant, sometimes split in two recordings, with about two movement "
        "cycles per threshold block. The averaged-trials selection (cut into four equal "
        "consecutive parts, interpolated to a common length, averaged point by point) is "
        "exogen's reading of the paper, and every result made with it inherits that.",
    ),
    (
        "Files not available",
        "Files of 4 MiB or more upstream (three all-task Processed files and 17 Model "
        "recordings) were not available; nothing in the study depends on them. "
        "participant2/Processed_data_H_new.csv has an extra column and is not part of the "
        "study.",
    ),
)
