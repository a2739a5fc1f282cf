"""Draw docs/images/hazard_spaceport.png, the worked example of docs/range-safety.md's `rtraj hazard`.

Run from the project root:  python docs/images/make_hazard_figure.py  (needs rtraj[fast]). It flies
configs/spaceport.toml with no recovery (`rtraj run --fail recovery.drogue --fail recovery.main`:
the booster has none) at rail inclinations from 0 to 84 deg in calm air, and draws each body's
ballistic range against the inclination, with the maximum `rtraj hazard --json` found.
"""

import json
import math
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import rtraj  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "spaceport.toml"
inclinations = [k * 3.0 for k in range(29)]
vehicle, booster = [], []
for inclination in inclinations:
    overrides = ["failures.recovery.drogue=1", "failures.recovery.main=1",
                 f"initial_conditions.rail_inclination_deg={inclination}"]  # fmt: skip
    summary = rtraj.fly(rtraj.load_config(CONFIG, overrides=overrides), solver="compiled", trajectory=False).summary
    vehicle.append(summary["landing_range_m"] / 1000)
    impact = summary["bodies"][0]["impact_range_m"] if summary["bodies"] else None
    booster.append(math.nan if impact is None else impact / 1000)  # none: the stack landed first
command = [sys.executable, "-m", "rtraj_cli", "hazard", str(CONFIG), "--solver", "compiled", "--json"]
hazard = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)
figure, axes = plt.subplots(figsize=(8, 4.6), layout="constrained")
axes.plot(inclinations, vehicle, "o-", color="#1f4e9c", markersize=3, label="vehicle (stage 2), no recovery")
axes.plot(inclinations, booster, "s-", color="#8c564b", markersize=3, label="spent booster (stage 1)")
for body, colour in zip(hazard["bodies"], ("#1f4e9c", "#8c564b")):
    best = body["max_range_calm"]
    axes.plot(best["inclination_deg"], best["range_m"] / 1000, "*", color=colour, markersize=14,
              markeredgecolor="black", label=f"rtraj hazard: {body['name']} {best['range_m'] / 1000:.1f} km "
              f"at {best['inclination_deg']:.1f} deg")  # fmt: skip
axes.axvline(5.0, color="#3d3d3d", linestyle=":", label="configured rail (5 deg)")
axes.set_xlabel("rail inclination from the vertical [deg]")
axes.set_ylabel("ballistic range, calm air [km]")
axes.set_title("Maximum possible range: the spaceport vehicle flown without recovery")
axes.grid(alpha=0.3)
axes.legend(fontsize=8, loc="upper right")
figure.savefig(Path(__file__).with_name("hazard_spaceport.png"), dpi=100)
