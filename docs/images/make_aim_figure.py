"""Draw docs/images/aim_spaceport.png, the worked example of docs/range-safety.md's `rtraj aim`.

Run from the project root:  python docs/images/make_aim_figure.py  (needs rtraj[fast]). It runs
`rtraj aim configs/spaceport.toml` in the table wind of configs/spaceport_wind.csv (--json) and
draws the layers' weighting factors against altitude and the three landing points.
"""

import json
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
command = [sys.executable, "-m", "rtraj_cli", "aim", str(ROOT / "configs" / "spaceport.toml"), "--set", "wind.model=table",
           "--set", f"wind.file={ROOT / 'configs' / 'spaceport_wind.csv'}", "--solver", "compiled", "--json"]  # fmt: skip
result = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)
layers = result["wind_weighting"]["layers"]
figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
for layer in layers:
    bottom, top = max(layer["bottom_m"], 1.0), layer["top_m"]
    left.barh(bottom, layer["factor"], height=top - bottom, align="edge", color="#1f4e9c", alpha=0.75)
left.plot([0] + [layer["cumulative_factor"] for layer in layers], [1.0] + [layer["top_m"] for layer in layers],
          "o-", color="#d1495b", markersize=4, label="cumulative factor, at each layer's top")  # fmt: skip
left.set_yscale("log")
left.set_ylim(1.0, layers[-1]["top_m"])
left.axvline(0.0, color="#3d3d3d", linewidth=0.8)
left.set_xlabel("weighting factor (share of the landing shift of a unit wind in the layer)")
left.set_ylabel("altitude above the site [m]")
left.set_title("Wind weighting: the layers' factors (bars) sum to 1")
left.legend(loc="lower right")
points = {"calm air, configured setting (the target)": result["landing_calm_m"],
          "table wind, configured setting": result["landing_wind_m"],
          "table wind, aimed setting": result["landing_aimed_m"]}  # fmt: skip
for (label, (x, y)), marker, colour in zip(points.items(), ("o", "s", "x"), ("#2a9d55", "#d1495b", "#1f4e9c")):
    right.plot(x / 1000, y / 1000, marker, color=colour, markersize=10, label=label, markeredgewidth=2)
right.plot(0, 0, "^", color="#3d3d3d", markersize=9, label="launch site")
right.set_aspect("equal", adjustable="datalim")
right.set_xlabel("x [km] (east)")
right.set_ylabel("y [km] (north)")
corrected = result["corrected"]
right.set_title(f"Aimed: inclination {corrected['rail_inclination_deg']:.2f} deg, heading "
                f"{corrected['rail_heading_deg']:.1f} deg; miss {result['miss_with_correction_m']:.2f} m")  # fmt: skip
right.legend(loc="upper left", fontsize=8)
right.grid(alpha=0.3)
figure.savefig(Path(__file__).with_name("aim_spaceport.png"), dpi=100)
