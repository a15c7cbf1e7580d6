"""vrs report: every figure and table is there, and the numbers match the result files."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import pytest

from vehicle_roll_sim.cli import main

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def tuned(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("tune")
    assert main(["tune", "--config", str(ROOT / "config" / "tuning_paper.yaml"),
                 "--generations", "3", "--population", "8", "--out", str(out)]) == 0
    return out


def _png_ok(path: Path) -> bool:
    data = path.read_bytes()
    return data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 5000


def test_report_holds_every_figure_and_table(tuned: Path, tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "report"
    assert main(["report", "--results", str(tuned), "--out", str(out), "--json"]) == 0
    numbers = json.loads(capsys.readouterr().out)
    page = (out / "report.html").read_text()
    for figure in ("pareto.png", "overlay_handling.png", "overlay_ride.png",
                   "models_roll_bump.png", "models_slc.png", "hypervolume.png"):
        assert f'src="{figure}"' in page
        assert _png_ok(out / figure), figure
    for src in re.findall(r'src="([^"]+)"', page):
        assert _png_ok(out / src), src
    for title in ("Pareto front (Figure 5)", "Parameters (Table 3)",
                  "Benchmark against tuned model (Figures 7 and 8)",
                  "4-DOF against 14-DOF (Figures 9 and 10)", "Hypervolume history",
                  "Run facts", "A real CarSim run"):
        assert title in page

    summary = json.loads((tuned / "summary.json").read_text())
    assert numbers["f1_selected"] == summary["f1_selected"]
    assert numbers["f2_selected"] == summary["f2_selected"]
    # the report's recomputed RMS errors of the tuned model are the tuner's objectives
    f1_deg = numbers["tests"]["handling"]["designs"]["tuned"]["rms_roll_error_deg"]
    f2_deg = numbers["tests"]["ride"]["designs"]["tuned"]["rms_roll_error_deg"]
    assert math.radians(f1_deg) == pytest.approx(summary["f1_selected"], rel=0.02)
    assert math.radians(f2_deg) == pytest.approx(summary["f2_selected"], rel=0.02)
    assert f"{math.degrees(summary['f1_selected']):.4g}" in page
    # parameter table: selected values are the selected.yaml / summary values
    by_name = {row["name"]: row for row in numbers["parameters"]}
    assert set(by_name) == set(summary["selected"])
    for name, value in summary["selected"].items():
        assert by_name[name]["selected"] == value
        assert f"{value:.6g}" in page
    assert by_name["roll_stiffness"]["paper_table3"] == 57240.0
    with (tuned / "history.csv").open() as handle:
        assert numbers["history_rows"] == len(list(csv.DictReader(handle))) == 3
    assert numbers["facts"]["evaluations"] == summary["evaluations"]


def test_report_without_carsim_data_says_how_to_add_it(tuned: Path, tmp_path: Path) -> None:
    from vehicle_roll_sim.reporting.report import build_report

    numbers = build_report(tuned, tmp_path / "r", carsim=[])
    page = (tmp_path / "r" / "report.html").read_text()
    assert numbers["carsim"] == {"present": False}
    assert "vrs import-carsim" in page


def test_report_with_the_cclass_run(tuned: Path, tmp_path: Path) -> None:
    from vehicle_roll_sim.reporting.report import build_report, find_carsim_runs

    runs = find_carsim_runs()
    if not runs:
        pytest.skip("../shared/carsim is not present")
    numbers = build_report(tuned, tmp_path / "r", carsim=runs)
    entry = numbers["carsim"]["runs"]["export_csv_dlc120_cclass"]
    assert 0.0 < entry["model, .par parameters"]["f1_percent_of_rms"] < 40.0
    assert _png_ok(tmp_path / "r" / "carsim_export_csv_dlc120_cclass.png")


def test_report_on_a_directory_without_results_exits_2(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    assert main(["report", "--results", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "summary.json missing" in err[0]
