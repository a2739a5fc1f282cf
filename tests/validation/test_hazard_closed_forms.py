"""`rtraj hazard`'s maximum possible range against closed forms (issue 24), on the compiled engine.

The body: a 10 kg point mass whose motor gives 1 MN for 2.2 ms on a 0.5 m rail (220 m/s at
the rail's end), then a 1 mN tail to 0.5 s (rtraj refuses a burnout on the rail), flown from
sea level at 32.99 deg N. Off the rail it is a projectile: the tail's impulse is 5e-4 N s,
5e-5 m/s on 10 kg (2e-7 of the speed).

- **Drag-free** (Cd = 0): the range of a projectile launched at speed v and 45 deg on flat
  ground is the classic maximum v^2 / g. v is the flight's rail-exit speed (the end of the
  push: after it the body is ballistic), g the local gravity at the site: WGS84 normal
  gravity (Somigliana's formula, NIMA TR8350.2 eq. 4-1), independent of rtraj's. What the
  closed form leaves out, each bounded in the test: the launch point (the rail's exit is
  some 0.4 m downrange and 0.4 m up, which at 45 deg adds about x + z to the range), and
  gravity's fall with height (rtraj's frame is flat, its g(z) = g0 R^2 / (R + z)^2: at most
  2 z / R, 4e-4 at the apogee of 1.24 km; a curved Earth, which rtraj does not fly, would
  drop away by d^2 / (2 R) = 2 m over the 5 km). Tolerance 0.1 % of v^2 / g (issue 24); the
  left-out terms sum to under 0.06 %.
- **With drag** (Cd 0.3, constant): the largest range of a projectile in air is found below
  45 deg of elevation (quadratic drag; e.g. Taylor, Classical Mechanics, 2005, sec. 2.4), so
  at an inclination from the vertical above 45 deg, and it is shorter than in vacuum and
  longer than the configured, steep setting's.
- **In a wind**: with no drag, no wind moves the body (the air acts only through drag and
  the tail's direction): the range with the wind behind it is the calm one (1e-6). With
  drag, a uniform wind's worst direction is the tailwind (the problem is symmetric about the
  flight's vertical plane): the turned wind blows toward the rail's heading (within 1 deg)
  and the range grows.
"""

from __future__ import annotations

import math

import pytest
import tomli_w

pytest.importorskip("numba")

from rtraj_cli.analysis.hazard import hazard
from rtraj_cli.flight.kernel import ensure_compiled
from rtraj_cli.flight.simulate import simulate
from rtraj_cli.io.model_inputs import load_model
from rtraj_cli.vehicle.config_files import load_config

LATITUDE = 32.99  # [deg]
EARTH_RADIUS = 6.371e6  # [m] mean, for the bound of gravity's fall with height
UNIFORM_WIND = {"model": "constant", "speed_m_s": 5.0, "from_deg": 270.0}  # toward +x, the rail's azimuth 0


def _body(directory, cd: float, wind: dict | None = None, inclination: float = 5.0):
    (directory / "thrust.csv").write_text("time_s,thrust_N\n0,1000000\n0.0022,1000000\n0.00221,0.001\n0.5,0.001\n")
    (directory / "drag.csv").write_text(f"mach,cd\n0,{cd}\n10,{cd}\n")
    raw = {
        "launch_site": {"latitude_deg": LATITUDE, "elevation_m": 0.0, "rail_length_m": 0.5},
        "stages": [{"length_m": 1.0, "fin_count": 0, "fin_width_m": 0.0, "fin_thickness_m": 0.0,
                    "outer_diameter_m": 0.1, "propellant_mass_kg": 0.01, "initial_mass_kg": 10.0,
                    "thrust_curve": "thrust.csv", "drag_curve": "drag.csv"}],
        "recovery": {"drogue_diameter_m": 1.0},  # removed by the search: it flies ballistic
        "initial_conditions": {"mass_center_height_m": 0.05, "rail_inclination_deg": inclination},
    }  # fmt: skip
    if wind:
        raw["wind"] = wind
    path = directory / "body.toml"
    path.write_text(tomli_w.dumps(raw))
    return path


def _hazard(path, overrides=()):
    config = load_config(path, list(overrides))
    return hazard(config, load_model(config), "compiled").as_dict()


def somigliana(latitude_deg: float) -> float:
    """WGS84 normal gravity on the ellipsoid [m/s^2] (NIMA TR8350.2 eq. 4-1)."""
    s2 = math.sin(math.radians(latitude_deg)) ** 2
    return 9.7803253359 * (1 + 0.00193185265241 * s2) / math.sqrt(1 - 0.00669437999013 * s2)


@pytest.fixture(scope="module", autouse=True)
def compiled():
    ensure_compiled()


def test_a_drag_free_body_reaches_v_squared_over_g_at_45_degrees(tmp_path):
    path = _body(tmp_path, 0.0)
    found = _hazard(path)["bodies"][0]["max_range_calm"]
    # the closed form's v: the rail-exit speed of the no-recovery flight at 45 deg
    flight = simulate(load_model(load_config(path, ["recovery.drogue_diameter_m=0",
                                                    "initial_conditions.rail_inclination_deg=45"])),
                      "compiled", trajectory=False)  # fmt: skip
    v, g = flight.summary["rail_exit_speed_m_s"], somigliana(LATITUDE)
    closed = v * v / g
    # the left-out terms are small against the 0.1 % asked: the launch point, gravity's fall
    exit_row = flight.events["name"].index("rail exit")
    launch_point = flight.events["x"][exit_row] + flight.events["z"][exit_row]
    assert launch_point / closed < 2e-4
    assert 2.0 * found["apogee_m"] / EARTH_RADIUS < 4e-4
    assert found["range_m"] == pytest.approx(closed, rel=1e-3)
    assert found["inclination_deg"] == pytest.approx(45.0, abs=0.1) and not found["on_search_limit"]
    # the apogee at 45 deg is a quarter of the range (v^2 / (4 g)), to the same terms
    assert found["apogee_m"] == pytest.approx(closed / 4.0, rel=1e-3)


def test_with_drag_the_largest_range_is_below_45_degrees_of_elevation(tmp_path):
    vacuum = _hazard(_body(tmp_path, 0.0))["bodies"][0]
    body = _hazard(_body(tmp_path, 0.3))["bodies"][0]
    found = body["max_range_calm"]
    # the convention: inclination from the vertical (the seed's delphi), elevation = 90 - it
    assert found["inclination_deg"] > 45.5 and found["elevation_deg"] < 44.5
    assert found["elevation_deg"] == pytest.approx(90.0 - found["inclination_deg"], abs=1e-12)
    assert body["ballistic_range_m"] < found["range_m"] < vacuum["max_range_calm"]["range_m"]


def test_no_wind_moves_a_drag_free_body(tmp_path):
    body = _hazard(_body(tmp_path, 0.0, UNIFORM_WIND))["bodies"][0]
    assert body["max_range_wind"]["range_m"] == pytest.approx(body["max_range_calm"]["range_m"], rel=1e-6)


def test_a_uniform_winds_worst_direction_is_behind_the_flight(tmp_path):
    data = _hazard(_body(tmp_path, 0.3, UNIFORM_WIND), ["initial_conditions.rail_azimuth_deg=40"])
    body = data["bodies"][0]
    heading = data["configured"]["rail_heading_deg"]  # 90 - 40 = 50 deg: the wind must blow from 230
    behind = (heading + 180.0) % 360.0
    assert abs((body["turned_ground_wind_from_deg"] - behind + 180.0) % 360.0 - 180.0) < 1.0
    assert body["max_range_wind"]["range_m"] > body["max_range_calm"]["range_m"] + 10.0
