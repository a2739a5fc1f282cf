"""`rtraj compare` against OpenRocket exports as OpenRocket writes them (issue 10).

The exports tests/data/references/openrocket_export_*.csv (written by
tests/data/references/generate_openrocket.py, a port of OpenRocket's CSVExport.java; see
tests/unit/test_openrocket_exports.py) hold the spaceport flight with OpenRocket's quirks:
zero-width spaces as the unit of Mach number and drag coefficient, a space as separator
with ``Vertical orientation (zenith) (°)`` in the header, ``%`` and ``;`` comments, German
field names. Before, rtraj refused the first ("unit '\\u200b' not understood") and read the
second with the wrong number of fields. Here each must compare with the flight rtraj computes
itself, the file's three decimals being the only difference.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import invoke

DATA = Path(__file__).parents[1] / "data" / "references"
EXPORTS = sorted(DATA.glob("openrocket_export_*.csv"))


def test_there_are_exports():
    assert len(EXPORTS) == 5


@pytest.mark.parametrize("export", EXPORTS, ids=lambda p: p.stem)
def test_compare_reads_each_export(run_dir, tmp_path, export):
    result = invoke("compare", run_dir, export, "--quantities", "z,v,Ma,FT", "--json", "-o", tmp_path)
    assert result.exit_code == 0, result.output
    assert "Traceback" not in result.output and "not understood" not in result.stderr
    scalars = json.loads(result.stdout)["scalars"]
    assert scalars["apogee_m"]["d"] < 1e-3  # 72286.6 m against the file's '7.228e4'
    assert scalars["max_mach"]["d"] < 2e-3  # the file's Mach has three decimals
    # the columns rtraj does not compare are named in one warning, invisible characters removed
    assert "Vertical orientation (zenith) (°)" in result.stderr
    assert "\u200b" not in result.stderr
