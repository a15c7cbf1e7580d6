"""The .par importer checks every value it reads: a number it cannot read, or a value
outside the keyword's range, exits 2 naming the file, line, keyword and range (issue 13,
item 2)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from vehicle_roll_sim.carsim.par_file import parse_par_text
from vehicle_roll_sim.errors import CarsimError

CARSIM = Path(__file__).resolve().parents[2] / "shared" / "carsim"
RUN = CARSIM / "export_csv_dlc120_cclass"
REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("line, expected", [
    ("IXX_SU 5x3y6.6 ; kg-m2", "IXX_SU = '5x3y6.6' is not a number; allowed: a number in "
                               "[0.001, 1e+07] kg m^2"),
    ("M_SU -1270 ; kg", "M_SU = -1270 kg is outside [1, 100000] kg"),
    ("H_CG_SU 55000 ; mm", "H_CG_SU = 55000 mm (= 55 m) is outside [0.01, 10] m"),
    ("FD_COEFFICIENT(1,1) fast ; N-s/mm", "FD_COEFFICIENT(1,1) = 'fast' is not a number"),
])
def test_bad_values_are_refused_with_line_and_range(line: str, expected: str) -> None:
    text = f"TITLE probe\nM_SU 1270 ; kg\n{line}\n"
    with pytest.raises(CarsimError) as caught:
        parse_par_text(text, path="probe.par")
    assert str(caught.value) == f"probe.par: line 3: {expected}"


def test_good_values_and_text_keywords_pass() -> None:
    par = parse_par_text("M_SU 1270 ; kg\nIXX_SU 44.12*12 ; kg-m2\nOPT_RACK MULTIPLY\n"
                         "FS_COMBINE(1,1) MULTIPLY\nKA_ROLL(1) 0 ; N-m/deg\n")
    entry = par.get("IXX_SU")
    assert par.get("M_SU") is not None and entry is not None
    assert entry.value == pytest.approx(529.44)


@pytest.mark.skipif(not RUN.is_dir(), reason="../shared/carsim not present")
@pytest.mark.parametrize("keyword, value, message", [
    ("IXX_SU", "5x3y6.6", "IXX_SU = '5x3y6.6' is not a number"),
    ("M_SU", "-1270", "M_SU = -1270 kg is outside [1, 100000] kg"),
])
def test_import_carsim_exits_2_naming_file_line_keyword(tmp_path: Path, keyword: str,
                                                        value: str, message: str) -> None:
    run = tmp_path / "run"
    shutil.copytree(RUN, run)
    par = run / "LastRun_echo.par"
    lines = par.read_text(encoding="latin-1").splitlines(keepends=True)
    number = next(i for i, line in enumerate(lines) if line.split()[:1] == [keyword])
    lines[number] = lines[number].replace(lines[number].split()[1], value, 1)
    par.write_text("".join(lines), encoding="latin-1")
    result = subprocess.run(
        [sys.executable, "-m", "vehicle_roll_sim.cli", "import-carsim", str(run), "--out",
         str(tmp_path / "bag")], cwd=REPO, capture_output=True, text=True, timeout=300,
        check=False)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert f"{par}: line {number + 1}: {message}" in result.stderr
    assert not (tmp_path / "bag").exists()
