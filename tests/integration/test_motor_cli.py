"""`rtraj motor FILE [--motor DESIGNATION] [--json]`: what rtraj reads from a motor file.

Fixtures are real motor files or their real layouts (sources in tests/data/curves/SOURCES.md
and tests/unit/test_motor_files.py): OpenRocket's test2.rse/test3.rse engines
(G115-13A with ``Itot="140.755"``), ThrustCurve.org's K828FJ data file (``Itot="2157.2"``) as
.rse and as its CSV download, and eight motors of OpenRocket's RASAero_Motors.eng.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import invoke

DATA = Path(__file__).parents[1] / "data" / "curves"
TWO_ENGINES = DATA / "openrocket_test2_test3_engines.rse"
RASAERO = DATA / "openrocket_rasaero_motors_excerpt.eng"
K828_RSE = DATA / "thrustcurve_AeroTech_K828FJ.rse"
K828_CSV = DATA / "thrustcurve_AeroTech_K828FJ.csv"


def _one_line_error(result) -> str:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rtraj: error: "), result.stderr
    return lines[0]


def test_json_of_a_real_rse_agrees_with_its_own_itot():
    result = invoke("motor", TWO_ENGINES, "--motor", "G115-13A", "--json")
    assert result.exit_code == 0, result.output
    record = json.loads(result.stdout)  # one JSON object, nothing else
    assert record["designation"] == "G115-13A"
    assert record["manufacturer"] == "Cesaroni Technology Inc."
    assert record["diameter_m"] == pytest.approx(0.038) and record["length_m"] == pytest.approx(
        0.127
    )
    assert record["propellant_mass_kg"] == pytest.approx(0.0618)
    assert record["total_mass_kg"] == pytest.approx(0.195)
    assert record["delays"] == "13"
    assert record["stated_total_impulse_n_s"] == 140.755
    assert record["total_impulse_n_s"] == pytest.approx(140.755, abs=0.0005)  # Itot's last digit
    assert record["burn_time_s"] == 1.24 and record["peak_thrust_n"] == 131.895
    assert record["average_thrust_n"] == pytest.approx(113.512, abs=0.001)  # the file's avgThrust
    assert record["impulse_class"] == "G" and record["points"] == 39


def test_json_of_thrustcurve_files():
    rse = json.loads(invoke("motor", K828_RSE, "--json").stdout)
    assert rse["total_impulse_n_s"] == pytest.approx(2157.2, abs=0.05)  # Itot="2157.2"
    assert rse["impulse_class"] == "K" and rse["delays"] is None
    csv = json.loads(invoke("motor", K828_CSV, "--json").stdout)
    assert (csv["designation"], csv["manufacturer"]) == ("K828FJ", "AeroTech")
    assert csv["total_impulse_n_s"] == rse["total_impulse_n_s"]
    assert csv["diameter_m"] is None and csv["stated_total_impulse_n_s"] is None


def test_table():
    result = invoke("motor", RASAERO, "--motor", "J144_pp")
    assert result.exit_code == 0, result.output
    out = result.stdout
    for text in ("Motor J144_pp", "SRS", "5.800001", "659.6203", "impulse class", " J "):
        assert text in out, text
    assert result.stderr == ""


def test_several_motors_without_motor_lists_them_and_exits_2():
    result = invoke("motor", RASAERO)
    line = _one_line_error(result)
    assert str(RASAERO) in line and "holds 8 motors" in line and "--motor D9W" in line
    for name in ("D9W", "D13W", "C6", "J144_pp", "I315SK", "I230"):
        assert name in result.stdout
    assert result.stdout.count(" C6 ") == 3


def test_several_motors_with_json_lists_them_as_one_object():
    result = invoke("motor", TWO_ENGINES, "--json")
    _one_line_error(result)
    listing = json.loads(result.stdout)
    assert listing["motors"] == [
        {"designation": "G115-13A", "manufacturer": "Cesaroni Technology Inc.", "where": "line 3"},
        {"designation": "W90psi", "manufacturer": "Water", "where": "line 51"},
    ]


def test_a_designation_not_in_the_file():
    line = _one_line_error(invoke("motor", TWO_ENGINES, "--motor", "K550W"))
    assert "no motor 'K550W' in the file; it holds: G115-13A" in line


def test_a_broken_curve_names_the_file_and_line():
    line = _one_line_error(invoke("motor", RASAERO, "--motor", "I315SK"))
    assert line == f"rtraj: error: {RASAERO} line 190: time must increase, got 0.084 after 0.12"


def test_missing_unknown_and_unreadable_files(tmp_path):
    assert _one_line_error(invoke("motor", tmp_path / "none.eng")).endswith(
        "none.eng: file not found"
    )
    other = tmp_path / "curve.txt"
    other.write_text("0 1\n")
    assert "allowed: .csv, .eng, .rse" in _one_line_error(invoke("motor", other))
    binary = tmp_path / "motor.eng"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    assert "not a text file" in _one_line_error(invoke("motor", binary))
    folder = tmp_path / "folder.rse"
    folder.mkdir()
    assert "is a directory" in _one_line_error(invoke("motor", folder))
    bad_xml = tmp_path / "bad.rse"
    bad_xml.write_text("<engine-database><engine-list><engine code='X'>\n<data>\n")
    assert f"{bad_xml} line 3: not valid RockSim XML" in _one_line_error(invoke("motor", bad_xml))


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files whatever their mode")
def test_a_file_without_read_permission(tmp_path):
    locked = tmp_path / "locked.eng"
    locked.write_text("X 1 1 0 1 1 X\n0.1 1\n")
    locked.chmod(0)
    assert "cannot read the file" in _one_line_error(invoke("motor", locked))


def test_the_command_loads_neither_scipy_nor_the_flight_code():
    # (typer itself imports pydantic; rtraj's configuration schema is not loaded)
    code = (
        "import sys\nfrom rtraj_cli.cli.app import app\n"
        f"try:\n    app(['motor', {str(K828_RSE)!r}, '--json'], standalone_mode=False)\n"
        "except SystemExit:\n    pass\n"
        "heavy = sorted(n for n in sys.modules if n.split('.')[0] in ('scipy', 'numba', 'pyarrow',"
        " 'matplotlib') or n.startswith('rtraj_cli.flight') or n.startswith('rtraj_cli.vehicle.c"
        "onfig') or n.startswith('rtraj_cli.vehicle.model'))\n"
        "print(' '.join(heavy) or 'none')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split()[-1] == "none", out.stdout


def test_help_lists_the_command():
    result = invoke("--help")
    assert "motor" in result.output
