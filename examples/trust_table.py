"""What a fitted model's intervals and flags did on recordings it never saw: one line per
predictions CSV of ``exogen predict --intervals LEVEL``.

Per file: the coverage of each output's interval (``exogen plot`` prints the same), the
mean width per output, the share of rows flagged ``ood`` and, for a model whose widths
follow a learned difficulty, flagged ``difficult``, with the AUROC of each output's
``difficulty_<output>`` for its large errors (absolute residual above the file's 90th
percentile, ``exogen.evaluation.cross_task.difficulty_auroc``) and their median. Run::

    python examples/trust_table.py runs/p1-RL.csv runs/p1-P.csv ...
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd

from exogen.evaluation.cross_task import difficulty_auroc
from exogen.report.prediction_data import PredictionColumns, coverage


def trust_line(path: Path) -> str:
    """The table line of one predictions CSV (see the module)."""
    table = pd.read_csv(path)
    columns = PredictionColumns.of(table, str(path))
    level = columns.levels[0]
    shares = coverage(table, columns)
    covered = ", ".join(f"{share:.1%}" for share in shares["coverage"])
    widths = ", ".join(
        f"{np.nanmean(table[f'upper_{level}_{o}'] - table[f'lower_{level}_{o}']):.3g}"
        for o in columns.outputs
    )
    ood = table["ood"].dropna().astype(bool).mean()
    line = f"| {path.stem} | {covered} | {widths} | {ood:.1%}"
    if "difficult" not in table:
        return line + " | | |"
    residuals = table[[f"residual_{q}" for q in columns.quantities]].to_numpy(float)
    sigma = table[[f"difficulty_{o}" for o in columns.outputs]].to_numpy(float)
    known = np.isfinite(residuals).all(axis=1) & np.isfinite(sigma).all(axis=1)
    auroc = difficulty_auroc(sigma[known], residuals[known])
    flagged = table["difficult"].dropna().astype(bool).mean()
    values = ", ".join(f"{v:.2f}" for v in auroc)
    return line + f" | {flagged:.1%} | {values} (median {np.median(auroc):.2f}) |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("predictions", nargs="+", type=Path)
    args = parser.parse_args()
    print("| file | coverage per output | mean width per output | ood | difficult | AUROC |")
    print("|---|---|---|---:|---:|---|")
    for path in args.predictions:
        print(trust_line(path))


if __name__ == "__main__":
    main()
