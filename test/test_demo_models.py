"""The model part of the demo writes its CSVs and valid PNG plots."""

from __future__ import annotations

import csv
from pathlib import Path

from vehicle_roll_sim.demo_models import main


def test_demo_models_writes_csvs_and_plots(tmp_path: Path) -> None:
    assert main(["--out", str(tmp_path)]) == 0
    for model in ("14dof", "4dof"):
        for scenario in ("dlc", "roll_bump"):
            with (tmp_path / f"{model}_{scenario}.csv").open() as handle:
                rows = list(csv.reader(handle))
            assert rows[0][:2] == ["time", "roll_angle"] and len(rows) == 2002
    for scenario in ("dlc", "roll_bump"):
        png = (tmp_path / f"models_{scenario}.png").read_bytes()
        assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 20000
