"""The batch path of a campaign gives the rows of the per-sample path, bit for bit (issue 14).

The per-sample path (`per_sample_chunk`) validates, builds and flies every sample as a
whole configuration, as `rtraj run` does; it is the reference here. The batch path
(`rtraj_cli.campaign.batch`) sets only the numbers the dispersed keys change and flies the
chunk in one compiled loop. Rows are compared value by value, exactly (no tolerance):
floats bit for bit, None where None, the same status and error message.
"""

from __future__ import annotations

import copy
import math
import subprocess
import sys
import time
import tomllib

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from rtraj_cli.campaign import batch
from rtraj_cli.campaign.chunks import run_chunk
from rtraj_cli.campaign.prepare import prepare_campaign
from rtraj_cli.campaign.run import run_campaign
from rtraj_cli.campaign.samples import per_sample_chunk, samples_schema
from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.dispersion import dispersible_keys
from tests.conftest import CONFIGS, write_config

pytest.importorskip("numba")

# Every key the batch path sets, dispersed about the nominal flight; spreads that keep the
# samples valid and ordinary.
ORDINARY = {
    "stage1.thrust_scale": {"normal": 0.02},
    "stage1.burn_time_scale": {"normal": 0.01},
    "stage1.drag_scale": {"normal": 0.05},
    "stage1.initial_mass_kg": {"normal": 0.5},
    "stage1.propellant_mass_kg": {"normal": 0.2},
    "launch_site.ground_temperature_K": {"uniform": [285.0, 305.0]},
    "launch_site.rail_length_m": {"normal": 0.3},
    "initial_conditions.rail_inclination_deg": {"uniform": [1.0, 6.0]},
    "initial_conditions.rail_azimuth_deg": {"uniform": [0.0, 360.0]},
    "initial_conditions.mass_center_height_m": {"normal": 0.05},
    "initial_conditions.rail_offset_m": {"uniform": [0.0, 0.05]},
    "initial_conditions.initial_speed_m_s": {"uniform": [0.0, 1e-6]},
}
UPPER_STAGE = {
    "stage2.thrust_scale": {"normal": 0.02},
    "stage2.burn_time_scale": {"normal": 0.01},
    "stage2.drag_scale": {"normal": 0.05},
    "stage2.initial_mass_kg": {"normal": 0.3},
    "stage2.propellant_mass_kg": {"normal": 0.1},
}


def config_raw(name: str) -> dict:
    """Return a shipped configuration as a dict, its file paths made absolute."""
    raw = tomllib.loads((CONFIGS / name).read_text())
    tables = raw.get("stages") or [raw[key] for key in ("stage1", "stage2")]
    for table in tables:
        for key in ("thrust_curve", "drag_curve", "spent_drag_curve"):
            if key in table:
                table[key] = str((CONFIGS / table[key]).resolve())
    return raw


def dispersion_for(raw: dict) -> dict:
    dispersion = dict(ORDINARY)
    stages = raw.get("stages")
    if stages is None:
        dispersion.update(UPPER_STAGE)
        dispersion["staging.delay_s"] = {"uniform": [0.5, 2.0]}
    elif len(stages) > 1:
        dispersion.update(UPPER_STAGE)
        if "ignition_delay_s" in stages[1]:
            dispersion["stage2.ignition_delay_s"] = {"uniform": [0.0, 1.0]}
    if raw["recovery"].get("main_deploy_altitude_m") is not None:
        dispersion["recovery.main_deploy_altitude_m"] = {"normal": 30.0}
    return dispersion


def same_value(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or a == b
    return type(a) is type(b) and a == b


def assert_same_rows(batch_rows, reference_rows):
    assert len(batch_rows) == len(reference_rows)
    for got, want in zip(batch_rows, reference_rows):
        assert got.row.keys() == want.row.keys(), want.row["sample"]
        for key in want.row:
            assert same_value(got.row[key], want.row[key]), (want.row["sample"], key, got.row[key], want.row[key])


def campaign_of(tmp_path, raw, dispersion, seed=11):
    raw = dict(raw, dispersion=dispersion)
    return prepare_campaign(write_config(tmp_path, raw, "campaign.toml"), seed=seed, solver="compiled")


@pytest.mark.parametrize("name", ["spaceport.toml", "black_rock.toml", "one_stage.toml", "three_stage.toml"])
def test_the_batch_path_gives_the_per_sample_rows(tmp_path, name, count_per_sample):
    raw = config_raw(name)
    campaign = campaign_of(tmp_path, raw, dispersion_for(raw))
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(3, 43))
    rows = batch.run_chunk(campaign, indices)
    flown_by_batch = len(indices) - len(count_per_sample)
    reference = per_sample_chunk(campaign, indices)
    assert_same_rows(rows, reference)
    assert all(result.row["status"] == "ok" for result in reference)
    # ordinary samples are the batch path's own: none went the per-sample way
    assert flown_by_batch == len(indices), count_per_sample


@pytest.mark.parametrize(
    "wind",
    [
        {"model": "constant", "speed_m_s": 6.0, "from_deg": 250.0},
        {"model": "power_law", "speed_m_s": 5.0, "from_deg": 300.0, "reference_height_m": 10.0, "exponent": 0.14},
    ],
    ids=["constant", "power_law"],
)
def test_in_a_wind_the_batch_path_gives_the_per_sample_rows(tmp_path, wind, count_per_sample):
    """The nominal flight's wind serves every sample (no dispersed key changes it)."""
    raw = dict(config_raw("spaceport.toml"), wind=wind)
    campaign = campaign_of(tmp_path, raw, dispersion_for(raw))
    indices = list(range(25))
    rows = batch.run_chunk(campaign, indices)
    assert count_per_sample == []
    assert_same_rows(rows, per_sample_chunk(campaign, indices))
    assert len({row.row["landing_y_m"] for row in rows}) == len(indices)


WIND_DISPERSIONS = {
    "wind.speed_m_s": {"normal": 1.5},
    "wind.from_deg": {"uniform": [200.0, 400.0]},  # past 360: the schema takes it modulo 360
    "wind.scale": {"uniform": [0.5, 1.5]},
}


WINDS = {
    "constant": {"model": "constant", "speed_m_s": 6.0, "from_deg": 250.0},
    "power_law": {"model": "power_law", "speed_m_s": 5.0, "from_deg": 300.0, "reference_height_m": 10.0,
                  "exponent": 0.14},
    "table": {"model": "table", "file": "WIND_TABLE"},  # a table's wind has only a scale to disperse
}
POWER_LAW = {"wind.reference_height_m": {"uniform": [5.0, 20.0]}, "wind.exponent": {"uniform": [0.1, 0.3]}}
HEADING = {"launch_site.x_heading_deg": {"uniform": [0.0, 359.0]}}  # the wind's components turn with it
WIND_CASES = [(model, [key]) for model in ("constant", "power_law", "table") for key in HEADING] + [
    (model, [key]) for model in ("constant", "power_law") for key in WIND_DISPERSIONS] + [
    ("power_law", [key]) for key in POWER_LAW] + [("constant", list(WIND_DISPERSIONS)),
    ("power_law", [*WIND_DISPERSIONS, *POWER_LAW, *HEADING]), ("table", ["wind.scale"])]


@pytest.mark.parametrize(("model", "keys"), WIND_CASES, ids=[f"{m}-{'+'.join(k)}" for m, k in WIND_CASES])
def test_the_winds_keys_take_the_batch_path_and_give_the_per_sample_rows(tmp_path, model, keys, count_per_sample):
    """Issue 27: each of the wind's dispersible keys (and all of them, with the documented
    keys) flies on the batch path, each sample's wind made by the flight's own function
    from the schema's own Wind: the per-sample rows, bit for bit."""
    wind = WINDS[model]
    if model == "table":
        table = tmp_path / "wind.csv"
        table.write_text("altitude_m,speed_m_s,from_deg\n0,3,250\n800,7,260\n3000,14,275\n20000,30,280\n")
        wind = {"model": "table", "file": str(table)}
    raw = dict(config_raw("spaceport.toml"), wind=wind)
    dispersion = {**dispersion_for(raw), **{key: {**WIND_DISPERSIONS, **POWER_LAW, **HEADING}[key] for key in keys}}
    campaign = campaign_of(tmp_path, raw, dispersion)
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(30))
    rows = batch.run_chunk(campaign, indices)
    assert count_per_sample == []
    assert_same_rows(rows, per_sample_chunk(campaign, indices))
    assert len({row.row["landing_y_m"] for row in rows}) == len(indices)


CANOPY_DISPERSIONS = {
    "recovery.drogue_diameter_m": {"normal": 0.05},
    "recovery.main_diameter_m": {"normal": 0.1},
    "recovery.parachute_cd": {"uniform": [0.8, 1.1]},
    "recovery.drogue_inflation_time_s": {"uniform": [1.0, 3.0]},
    "recovery.main_inflation_time_s": {"uniform": [2.0, 5.0]},
    "recovery.drogue_lag_s": {"uniform": [0.0, 1.0]},
    "recovery.main_lag_s": {"uniform": [0.0, 1.0]},
}
CANOPY_CASES = [[key] for key in CANOPY_DISPERSIONS] + [list(CANOPY_DISPERSIONS)]


@pytest.mark.parametrize("keys", CANOPY_CASES, ids=[*CANOPY_DISPERSIONS, "all"])
def test_the_canopies_keys_take_the_batch_path_and_give_the_per_sample_rows(tmp_path, keys, count_per_sample):
    """Issue 27: each canopy key of [recovery] (and all of them, with the documented keys and
    a wind) flies on the batch path, each sample's canopies made by the flight's own
    recovery_model from the schema's own Recovery: the per-sample rows, bit for bit."""
    raw = dict(config_raw("spaceport.toml"), wind={"model": "constant", "speed_m_s": 4.0, "from_deg": 250.0})
    dispersion = {**dispersion_for(raw), **{key: CANOPY_DISPERSIONS[key] for key in keys}}
    if keys == list(CANOPY_DISPERSIONS):
        dispersion.update(WIND_DISPERSIONS)
    campaign = campaign_of(tmp_path, raw, dispersion)
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(30))
    rows = batch.run_chunk(campaign, indices)
    reference = per_sample_chunk(campaign, indices)
    assert_same_rows(rows, reference)
    # every sample on the batch path but those the per-sample path must word (an unusual
    # flight: with every key dispersed, a lag can open the main on the ground)
    unusual = [row.row["sample"] for row in reference if row.row["status"] != "ok" or row.row["skipped_sequences"]]
    assert sorted(count_per_sample) == unusual, [reference[i].row for i in count_per_sample]


DIMENSIONS = {"length_m": {"normal": 0.05}, "outer_diameter_m": {"normal": 0.002},
              "fin_width_m": {"normal": 0.005}, "fin_thickness_m": {"uniform": [0.004, 0.008]}}  # fmt: skip
DIMENSION_CASES = [(name, [f"stage{k}.{key}"]) for name in ("spaceport.toml", "three_stage.toml")
                   for k in (1, 2) for key in DIMENSIONS] + [
    ("spaceport.toml", [f"stage{k}.{key}" for k in (1, 2) for key in DIMENSIONS])]  # fmt: skip


@pytest.mark.parametrize(("name", "keys"), DIMENSION_CASES, ids=[f"{n[:-5]}-{'+'.join(k)}" for n, k in DIMENSION_CASES])
def test_a_stages_dimensions_take_the_batch_path_and_give_the_per_sample_rows(tmp_path, name, keys, count_per_sample):
    """Issue 27: a point-mass stage's length, diameter and fins (its reference area, its
    Reynolds length, the spent stage's length alone) on the batch path, each sample's stage
    validated by the schema's Stage and its numbers the model's: the per-sample rows."""
    raw = config_raw(name)
    for table in raw.get("stages") or []:
        table.pop("aerodynamics", None)  # a point mass: the dimensions do not make its aerodynamics
    dispersion = {**dispersion_for(raw), **{key: DIMENSIONS[key.split(".", 1)[1]] for key in keys}}
    campaign = campaign_of(tmp_path, raw, dispersion)
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(25))
    rows = batch.run_chunk(campaign, indices)
    reference = per_sample_chunk(campaign, indices)
    assert_same_rows(rows, reference)
    unusual = [row.row["sample"] for row in reference if row.row["status"] != "ok" or row.row["skipped_sequences"]]
    assert sorted(count_per_sample) == unusual


def test_the_stochastic_keys_of_a_force_switched_off_take_the_batch_path(tmp_path, count_per_sample):
    """With [stochastics] enabled = false its keys change no flight: the batch path, the
    per-sample rows; switched on, even from zero bounds, the force flies sample by sample."""
    raw = config_raw("spaceport.toml")
    keys = {"stochastics.bound": {"uniform": [0.0, 0.02]}, "stochastics.max_bound": {"uniform": [0.0, 0.02]},
            "stochastics.interval_s": {"uniform": [0.01, 0.1]}}  # fmt: skip
    campaign = campaign_of(tmp_path, raw, {**ORDINARY, **keys})
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(15))
    rows = batch.run_chunk(campaign, indices)
    assert count_per_sample == []
    assert_same_rows(rows, per_sample_chunk(campaign, indices))
    on = campaign_of(tmp_path, dict(raw, stochastics={"enabled": True}), {"stochastics.bound": {"uniform": [0.0, 0.02]}})
    assert batch.batch_unsupported(on) == "the stochastic force"


SITE = {"launch_site.elevation_m": {"normal": 150.0}, "launch_site.latitude_deg": {"uniform": [-60.0, 60.0]},
        "launch_site.longitude_deg": {"uniform": [-100.0, 100.0]},
        "launch_site.ground_temperature_K": {"uniform": [280.0, 310.0]}}  # fmt: skip
SITE_CASES = [[key] for key in SITE] + [list(SITE)]


@pytest.mark.parametrize("keys", SITE_CASES, ids=[*SITE, "all"])
def test_the_sites_keys_take_the_batch_path_and_give_the_per_sample_rows(tmp_path, keys, count_per_sample):
    """Issue 27: the site's elevation, latitude and longitude (its Earth radius, gravity,
    temperature offset and ground density from the model's own site_numbers, per sample),
    in a constant wind: the per-sample rows, bit for bit."""
    raw = dict(config_raw("spaceport.toml"), wind={"model": "constant", "speed_m_s": 4.0, "from_deg": 250.0})
    dispersion = {**{k: v for k, v in dispersion_for(raw).items() if k not in SITE}, **{key: SITE[key] for key in keys}}
    campaign = campaign_of(tmp_path, raw, dispersion)
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(25))
    rows = batch.run_chunk(campaign, indices)
    assert count_per_sample == []
    assert_same_rows(rows, per_sample_chunk(campaign, indices))


def test_the_sites_position_with_a_wind_file_flies_sample_by_sample(tmp_path):
    """A table's altitudes are above the site, a reanalysis is read at the site: a profile
    that the site's position changes keeps its campaign on the per-sample path, and says so."""
    table = tmp_path / "wind.csv"
    table.write_text("altitude_m,speed_m_s,from_deg\n0,3,250\n3000,14,275\n")
    raw = dict(config_raw("spaceport.toml"), wind={"model": "table", "file": str(table)})
    campaign = campaign_of(tmp_path, raw, {"launch_site.elevation_m": {"normal": 10.0}})
    assert batch.batch_unsupported(campaign) == (
        "the dispersed key launch_site.elevation_m with the [wind] file's profile"
    )
    campaign = campaign_of(tmp_path, raw, {"launch_site.latitude_deg": {"normal": 0.1}})
    assert batch.batch_unsupported(campaign) is None  # a table is not read at the site


def test_the_dimensions_of_a_stage_with_aerodynamics_fly_sample_by_sample(tmp_path):
    """Its Barrowman normal force comes from its dimensions: not on the batch path, and said."""
    raw = config_raw("one_stage.toml")
    campaign = campaign_of(tmp_path, raw, {"stage1.outer_diameter_m": {"normal": 0.001}})
    assert batch.batch_unsupported(campaign) == (
        "the dispersed key stage1.outer_diameter_m of a stage with aerodynamics"
    )


def test_a_canopy_given_by_its_drag_area_takes_the_batch_path(tmp_path, count_per_sample):
    """A main given as Cd*S: its area follows parachute_cd (recovery_model's rule)."""
    raw = config_raw("spaceport.toml")
    raw["recovery"] = {**{k: v for k, v in raw["recovery"].items() if not k.startswith("main_diameter")},
                       "main_cd_area_m2": 5.0}  # fmt: skip
    campaign = campaign_of(tmp_path, raw, {"recovery.main_cd_area_m2": {"normal": 0.5},
                                           "recovery.parachute_cd": {"uniform": [0.8, 1.1]}})  # fmt: skip
    indices = list(range(20))
    rows = batch.run_chunk(campaign, indices)
    assert count_per_sample == []
    assert_same_rows(rows, per_sample_chunk(campaign, indices))


def test_a_wind_drawn_outside_its_range_is_the_per_sample_paths_invalid_sample(tmp_path, count_per_sample):
    """A negative wind speed: the schema refuses it, the per-sample path words it."""
    raw = dict(config_raw("spaceport.toml"), wind={"model": "constant", "speed_m_s": 1.0, "from_deg": 250.0})
    campaign = campaign_of(tmp_path, raw, {"wind.speed_m_s": {"normal": 2.0}})
    indices = list(range(20))
    rows = batch.run_chunk(campaign, indices)
    invalid = [row.row["sample"] for row in rows if row.row["status"] == "invalid"]
    assert invalid and sorted(count_per_sample) == invalid
    assert_same_rows(rows, per_sample_chunk(campaign, indices))


def test_invalid_and_failed_samples_keep_their_status_and_message(tmp_path, count_per_sample):
    """Draws far outside the keys' ranges: every rule of the schema and the model gets its
    invalid samples (a negative mass or angle, propellant above the stage, an upper stage
    heavier than the stack below, a start below the ground), and the rows stay the
    per-sample path's."""
    raw = config_raw("spaceport.toml")
    dispersion = {
        "stage1.thrust_scale": {"normal": 0.4},  # some never leave the rail, or exceed 0
        "stage1.propellant_mass_kg": {"normal": 8.0},
        "stage2.initial_mass_kg": {"normal": 6.0},
        "initial_conditions.rail_inclination_deg": {"normal": 5.0, "mean": 5.0},
        "initial_conditions.rail_offset_m": {"uniform": [0.0, 10.0]},
        "launch_site.rail_length_m": {"normal": 2.0},
        "recovery.main_deploy_altitude_m": {"normal": 100.0},
    }
    campaign = campaign_of(tmp_path, raw, dispersion, seed=5)
    indices = list(range(80))
    rows = batch.run_chunk(campaign, indices)
    reference = per_sample_chunk(campaign, indices)
    assert_same_rows(rows, reference)
    statuses = [result.row["status"] for result in reference]
    assert statuses.count("invalid") >= 8 and statuses.count("ok") >= 20, statuses
    # the table a worker sends back, made column by column
    schema = samples_schema(campaign.dispersion.paths, campaign.result_columns)
    table = batch.chunk_table(campaign, indices, schema)
    assert table.equals(pa.Table.from_pylist([result.row for result in reference], schema=schema))
    # the screen sent the invalid samples (and only the doubtful) to the per-sample path
    assert set(count_per_sample) >= {r.row["sample"] for r in reference if r.row["status"] != "ok"}


def test_a_campaign_the_batch_path_does_not_cover_flies_sample_by_sample(tmp_path):
    raw = config_raw("spaceport.toml")
    table = tmp_path / "wind.csv"
    table.write_text("altitude_m,speed_m_s,from_deg\n0,3,250\n3000,14,275\n")
    reasons = {
        "reference": (raw, {"stage1.thrust_scale": {"normal": 0.02}}, "reference"),
        "key": (dict(raw, wind={"model": "table", "file": str(table)}), {"launch_site.elevation_m": {"normal": 1.0}},
                "compiled"),
        "stochastic": (dict(raw, stochastics={"enabled": True, "bound": 0.01}),
                       {"stage1.thrust_scale": {"normal": 0.02}}, "compiled"),
    }
    found = {}
    for name, (config, dispersion, solver) in reasons.items():
        path = write_config(tmp_path, dict(config, dispersion=dispersion), f"{name}.toml")
        found[name] = batch.batch_unsupported(prepare_campaign(path, solver=solver))
    assert found == {
        "reference": "the reference solver",
        "key": "the dispersed key launch_site.elevation_m with the [wind] file's profile",
        "stochastic": "the stochastic force",
    }
    campaign = prepare_campaign(write_config(tmp_path, dict(raw, dispersion=ORDINARY), "c.toml"), solver="compiled")
    assert batch.batch_unsupported(campaign) is None
    assert batch.batch_unsupported(campaign.__class__(**{**campaign.__dict__, "trajectories": True})) == "--trajectories"
    assert batch.batch_unsupported(campaign.__class__(**{**campaign.__dict__, "flight_timeout": 2.0})) == (
        "a --flight-timeout under 10 s"
    )


def test_rtraj_montecarlo_says_once_why_a_campaign_flies_sample_by_sample(tmp_path):
    """Issue 27: a campaign that cannot take the batch path is 2-3x slower; the user is told
    why, once, on stderr. A campaign on the batch path prints no such line."""
    from tests.conftest import invoke

    raw = config_raw("spaceport.toml")
    table = tmp_path / "wind.csv"
    table.write_text("altitude_m,speed_m_s,from_deg\n0,3,250\n3000,14,275\n")
    site = dict(raw, wind={"model": "table", "file": str(table)}, dispersion={"launch_site.elevation_m": {"normal": 5.0}})
    slow = invoke("montecarlo", write_config(tmp_path, site, "site.toml"), "-n", 3, "--solver", "compiled",
                  "--workers", 1, "-o", tmp_path / "slow")  # fmt: skip
    assert slow.exit_code == 0, slow.output
    assert slow.stderr.count("flies sample by sample") == 1
    assert "because of the dispersed key launch_site.elevation_m with the [wind] file's profile" in slow.stderr
    fast = invoke("montecarlo", write_config(tmp_path, dict(raw, dispersion=ORDINARY), "fast.toml"), "-n", 3,
                  "--solver", "compiled", "--workers", 1, "-o", tmp_path / "fast")  # fmt: skip
    assert fast.exit_code == 0, fast.output
    assert "sample by sample" not in fast.stderr


def test_samples_parquet_is_the_same_on_either_path(tmp_path, monkeypatch):
    """The whole campaign (part files, merge): samples.parquet of the batch path and of the
    per-sample path hold the same table."""
    raw = config_raw("spaceport.toml")
    campaign = campaign_of(tmp_path, raw, dispersion_for(raw), seed=3)
    run_campaign(campaign, tmp_path / "batch", 120, workers=1)
    monkeypatch.setattr(batch, "batch_unsupported", lambda campaign: "forced")
    assert run_chunk(campaign, [0]).table.to_pylist() == [per_sample_chunk(campaign, [0])[0].row]
    run_campaign(campaign, tmp_path / "per-sample", 120, workers=1)
    got = pq.read_table(tmp_path / "batch" / "samples.parquet")
    want = pq.read_table(tmp_path / "per-sample" / "samples.parquet")
    assert got.schema == want.schema
    assert got.equals(want)


def test_a_sampled_key_equal_to_its_bound_is_screened_as_the_schema_does(tmp_path, count_per_sample):
    """Bounds are the schema's own (pydantic field constraints): inclusive and exclusive
    ends (rail_inclination_deg ge 0, le 90; rail_length_m gt 0) decide as validation does."""
    raw = config_raw("spaceport.toml")
    assert batch._field_bounds_hold("launch_site", "rail_length_m", np.array([0.0, 1e-300])).tolist() == [False, True]
    assert batch._field_bounds_hold("initial_conditions", "rail_inclination_deg",
                                    np.array([0.0, 90.0, 90.0000001, -0.0, np.nan])).tolist() == [
        True, True, False, True, False]  # fmt: skip
    # a vertical rail, at the inclusive bound: flown by the batch path
    campaign = campaign_of(tmp_path, raw, {"initial_conditions.rail_inclination_deg": {"uniform": [0.0, 0.0]}})
    rows = batch.run_chunk(campaign, [0, 1])
    assert [r.row["status"] for r in rows] == ["ok", "ok"] and count_per_sample == []
    assert_same_rows(rows, per_sample_chunk(campaign, [0, 1]))


def _montecarlo(config, out, n, workers, *extra):
    """Return the command line of a compiled campaign; workers None: on a --scheduler in extra."""
    parallel = ("--workers", str(workers)) if workers else ()
    return [sys.executable, "-m", "rtraj_cli", "montecarlo", str(config), "-n", str(n), "--seed", "3",
            *parallel, "-o", str(out), "-q", "--solver", "compiled", *extra]  # fmt: skip


@pytest.mark.slow  # some 10 s: the slow tier (README, "Run the tests"), CI runs it
def test_a_batch_campaign_killed_and_resumed_gives_the_files_of_one_run(tmp_path):
    """kill -9 half-way through a batch-path campaign on one process, then --resume on two:
    samples.parquet and dispersion.json byte for byte those of an uninterrupted run on two
    (and of the per-sample path: the other tests)."""
    raw = config_raw("spaceport.toml")
    config = write_config(tmp_path, dict(raw, dispersion=dispersion_for(raw)), "campaign.toml")
    kill_resume_and_compare(config, tmp_path)


def kill_resume_and_compare(config, tmp_path, n: int = 4000) -> None:
    """Fly a campaign whole on two workers; fly it again on one, kill -9 it after two part files,
    --resume it on two; assert samples.parquet and dispersion.json byte for byte the whole run's.
    n = 4000: eight chunks of 500, a part file every quarter of a second or so."""
    subprocess.run(_montecarlo(config, tmp_path / "whole", n, 2), check=True, timeout=300)
    out = tmp_path / "killed"
    process = subprocess.Popen(_montecarlo(config, out, n, 1), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while len(list((out / ".parts").glob("part-*.parquet"))) < 2:
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()
        time.sleep(0.01)
    process.kill()
    process.communicate(timeout=60)
    kept = sum(pq.read_metadata(part).num_rows for part in (out / ".parts").glob("part-*.parquet"))
    assert 0 < kept < n
    resumed = subprocess.run(_montecarlo(config, out, n, 2, "--resume"), capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    for name in ("samples.parquet", "dispersion.json"):
        assert (out / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


@pytest.mark.slow
def test_the_dask_path_flies_batch_chunks_to_the_files_of_one_process(tmp_path):
    distributed = pytest.importorskip("distributed", reason="dask.distributed is an optional dependency")
    raw = config_raw("spaceport.toml")
    config = write_config(tmp_path, dict(raw, dispersion=dispersion_for(raw)), "campaign.toml")
    n = 600
    subprocess.run(_montecarlo(config, tmp_path / "one", n, 1), check=True, timeout=300)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        done = subprocess.run(_montecarlo(config, tmp_path / "dask", n, None, "--scheduler", cluster.scheduler_address),
                              capture_output=True, text=True, timeout=300)  # fmt: skip
    assert done.returncode == 0, done.stderr
    for name in ("samples.parquet", "dispersion.json"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "one" / name).read_bytes(), name


def _variants(tmp_path) -> list[dict]:
    """Configurations in which every dispersible key of stages 1 and 2 has a nominal value:
    the seed's vehicle in a power-law wind, the three-stage rocket (its aerodynamics and
    ignition delays), the seed's vehicle with its canopies given by their drag areas."""
    wind = {"model": "power_law", "speed_m_s": 4.0, "from_deg": 250.0, "reference_height_m": 10.0, "exponent": 0.14}
    seed = dict(config_raw("spaceport.toml"), wind=wind)
    three = config_raw("three_stage.toml")
    for table in three["stages"]:
        aero = table.get("aerodynamics") or {}
        if isinstance(aero.get("aero_curve"), str):
            aero["aero_curve"] = str((CONFIGS / aero["aero_curve"]).resolve())
    areas = copy.deepcopy(seed)
    areas["recovery"] = {"drogue_cd_area_m2": 0.6, "main_cd_area_m2": 5.5, "main_deploy_altitude_m": 609.0}
    return [seed, three, areas]


# stage1.ignition_delay_s is a key of the schema, but the first stage ignites at launch: no
# configuration has it, and dispersing it is refused (the test below)
EVERY_KEY = [key for key in dispersible_keys()
             if not key.startswith(("stage3.", "stage4.", "stage5.")) and key != "stage1.ignition_delay_s"]  # fmt: skip


@pytest.mark.parametrize("key", EVERY_KEY)
def test_every_dispersible_key_takes_the_batch_path_and_gives_the_per_sample_rows(tmp_path, key, count_per_sample):
    """Issue 27, a test per key: each dispersible key alone, about its nominal value, in the
    first configuration that has one, flies on the batch path (or, for the documented
    cases, says why not) and gives the per-sample path's rows bit for bit."""
    for raw in _variants(tmp_path):
        try:
            campaign = campaign_of(tmp_path, raw, {key: {"normal": 1.0}})
        except InputError as error:
            assert "gives no" in str(error) or "has no [stages.aerodynamics]" in str(error), error
            continue
        nominal = campaign.nominal[key]
        spread = 1e-3 * abs(nominal) if nominal else 1e-3
        campaign = campaign_of(tmp_path, raw, {key: {"normal": spread}})
        break
    else:
        pytest.fail(f"no configuration of the test gives {key} a nominal value")
    assert batch.batch_unsupported(campaign) is None
    indices = list(range(8))
    rows = batch.run_chunk(campaign, indices)
    reference = per_sample_chunk(campaign, indices)
    assert_same_rows(rows, reference)
    unusual = [row.row["sample"] for row in reference if row.row["status"] != "ok" or row.row["skipped_sequences"]]
    assert sorted(count_per_sample) == unusual


def test_the_first_stages_ignition_delay_is_not_dispersed(tmp_path):
    with pytest.raises(InputError, match=r"the configuration gives no stage1\.ignition_delay_s"):
        campaign_of(tmp_path, config_raw("three_stage.toml"), {"stage1.ignition_delay_s": {"normal": 0.1}})
