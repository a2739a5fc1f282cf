"""Failure modes flown (issue 24, `[failures]` and `rtraj run --fail`; docs/range-safety.md).

What must hold: with a probability of 1 every sample flies the mode, and its flight is the
`rtraj run --fail` flight; with 0 the campaign's samples.parquet and dispersion.json are byte
for byte those of the campaign without the table; the draws do not depend on the chunks (the
workers, --resume). Each mode flies what it says, checked on the flight's own figures: the
canopy that fails is not open (the descent rate is the other canopy's terminal speed), a stage
that does not ignite adds no mass flow and no delta-v, a failed separation carries the spent
stage's mass on. Bad input is one line and exit 2.
"""

from __future__ import annotations

import json
import math

import pyarrow.parquet as pq
import pytest

from rtraj_cli.campaign import batch
from rtraj_cli.campaign.chunks import run_chunk
from rtraj_cli.campaign.prepare import prepare_campaign
from rtraj_cli.campaign.run import run_campaign
from rtraj_cli.campaign.samples import per_sample_chunk
from rtraj_cli.vehicle.failures import draw_failures
from tests.conftest import SPACEPORT, invoke, spaceport_raw, write_config
from tests.integration.test_batch_campaign import (
    assert_same_rows,
    config_raw,
    dispersion_for,
    kill_resume_and_compare,
)

pytest.importorskip("numba")

MODES = ("recovery.drogue", "recovery.main", "stage2.ignition", "staging.separation", "stage1.recovery.main")


def _with_spent_recovery(raw: dict) -> dict:
    """The spaceport vehicle with a booster that comes down under a drogue and a main."""
    raw["stage1"]["recovery"] = {"drogue_diameter_in": 24, "main_diameter_in": 72, "main_deploy_altitude_m": 500}
    return raw


def fly(raw_or_path, tmp_path, *fail):
    """Return the summary of `rtraj run --fail ...` (compiled) of a configuration."""
    path = raw_or_path if not isinstance(raw_or_path, dict) else write_config(tmp_path, raw_or_path, "run.toml")
    args = [arg for mode in fail for arg in ("--fail", mode)]
    result = invoke("run", path, "--solver", "compiled", "--json", "-o", out_of(tmp_path, *fail), *args)
    assert result.exit_code == 0, result.output
    return json.loads(result.stdout)


def out_of(tmp_path, *fail):
    return tmp_path / ("run_" + ("_".join(fail) or "nominal"))


def test_each_mode_flies_what_it_says(tmp_path):
    raw = _with_spent_recovery(spaceport_raw())
    nominal = fly(raw, tmp_path)
    # the main fails: the drogue to the ground; the ascent is the nominal flight's
    no_main = fly(raw, tmp_path, "recovery.main")
    assert no_main["failures"] == ["recovery.main"] and "failures" not in nominal
    assert no_main["apogee_m"] == nominal["apogee_m"] and no_main["main_descent_rate_m_s"] is None
    # under the drogue alone at touchdown: its terminal speed near the ground, above the main's
    assert no_main["drogue_descent_rate_m_s"] > 2 * nominal["main_descent_rate_m_s"]
    assert no_main["flight_time_s"] < nominal["flight_time_s"]
    # the drogue fails: a ballistic fall to the main's altitude, faster than under the drogue
    no_drogue = fly(raw, tmp_path, "recovery.drogue")
    assert no_drogue["drogue_descent_rate_m_s"] is None
    # at the ground both come down at terminal speed, v = sqrt(2 m g / (rho Cd A)): under the
    # main alone faster than under both by sqrt((A_drogue + A_main) / A_main), the canopies'
    # areas as their diameters squared (36 and 108 in, one Cd); to 0.2 % (the main's inflation)
    ratio = math.sqrt((36**2 + 108**2) / 108**2)
    assert no_drogue["main_descent_rate_m_s"] == pytest.approx(nominal["main_descent_rate_m_s"] * ratio, rel=2e-3)
    assert no_drogue["flight_time_s"] < nominal["flight_time_s"]
    # both: ballistic to the ground; the booster's own main fails: only its impact changes
    both = fly(raw, tmp_path, "recovery.main", "recovery.drogue")
    assert both["drogue_descent_rate_m_s"] is None and both["main_descent_rate_m_s"] is None
    assert both["flight_time_s"] < no_drogue["flight_time_s"]
    booster = fly(raw, tmp_path, "stage1.recovery.main")
    assert booster["landing_x_m"] == nominal["landing_x_m"] and booster["flight_time_s"] == nominal["flight_time_s"]
    assert booster["bodies"][0]["impact_time_s"] < nominal["bodies"][0]["impact_time_s"]
    assert booster["bodies"][0]["impact_speed_m_s"] > 2 * nominal["bodies"][0]["impact_speed_m_s"]


def test_a_stage_that_does_not_ignite_and_a_failed_separation(tmp_path):
    raw = spaceport_raw()
    nominal = fly(raw, tmp_path)
    unlit = fly(raw, tmp_path, "stage2.ignition")
    # no sustainer: no burnout, no delta-v; the booster's flight (it separates) is unchanged
    assert unlit["burnout_altitude_m"][1] is None and unlit["delta_v_m_s"]["stage2"] == 0.0
    figures = ("separation_time_s", "apogee_m", "impact_time_s", "impact_x_m", "impact_y_m", "impact_speed_m_s")
    assert [unlit["bodies"][0][k] for k in figures] == [nominal["bodies"][0][k] for k in figures]
    assert unlit["apogee_m"] < 0.5 * nominal["apogee_m"]
    # it coasts from stage 1's burnout at the unburnt stack's mass: the mass column is flat
    # from the staging coast on (the run's events table)
    events = pq.read_table(out_of(tmp_path, "stage2.ignition") / "events.parquet").to_pydict()
    stage2_mass = raw["stage2"]["initial_mass_kg"]
    after = [m for seq, m, body in zip(events["seq"], events["m"], events["body"]) if seq >= 4 and body == 0]
    assert after and all(m == pytest.approx(stage2_mass, rel=1e-12) for m in after)
    # the stages stay together: no spent body; the stack after the sustainer's burnout is the
    # upper stage's dry mass plus the booster's (seed: the spent stage's dry mass less the stack above)
    joined = fly(raw, tmp_path, "staging.separation")
    assert joined["bodies"] == []
    s1, s2 = raw["stage1"], raw["stage2"]
    spent = s1["initial_mass_kg"] - s1["propellant_mass_kg"] - s2["initial_mass_kg"]
    events = pq.read_table(out_of(tmp_path, "staging.separation") / "events.parquet").to_pydict()
    last = [m for m, body in zip(events["m"], events["body"]) if body == 0][-1]
    assert set(events["body"]) == {0}
    assert last == pytest.approx(s2["initial_mass_kg"] - s2["propellant_mass_kg"] + spent, rel=1e-12)
    assert joined["apogee_m"] < nominal["apogee_m"] and joined["delta_v_m_s"]["stage2"] < nominal["delta_v_m_s"]["stage2"]


def _campaign(tmp_path, failures, name="campaign.toml", raw=None):
    raw = raw or config_raw("spaceport.toml")
    raw = dict(raw, dispersion=dispersion_for(raw))
    if failures is not None:
        raw["failures"] = failures
    return prepare_campaign(write_config(tmp_path, raw, name), seed=5, solver="compiled")


def test_a_probability_of_one_flies_the_mode_in_every_sample_as_run_fail_does(tmp_path):
    raw = config_raw("spaceport.toml")
    path = write_config(tmp_path, dict(raw, failures={"recovery.main": 1.0}), "always.toml")
    result = invoke("montecarlo", path, "-n", 6, "--solver", "compiled", "--workers", 1, "-q", "-o", tmp_path / "mc")
    assert result.exit_code == 0, result.output
    table = pq.read_table(tmp_path / "mc" / "samples.parquet").to_pydict()
    assert set(table["failure"]) == {"recovery.main"}
    alone = fly(raw, tmp_path, "recovery.main")  # nothing dispersed: every sample is this flight
    for key in ("apogee_m", "landing_x_m", "landing_y_m", "flight_time_s", "drogue_descent_rate_m_s"):
        assert set(table[key]) == {alone[key]}, key
    stats = json.loads((tmp_path / "mc" / "dispersion.json").read_text())
    assert stats["failure_modes"]["modes"]["recovery.main"] == {"probability": 1.0, "samples": 6, "share": 1.0}
    assert stats["failure_modes"]["nominal"]["samples"] == 0
    assert stats["statistics"]["landing_x_m"]["mean"] == pytest.approx(alone["landing_x_m"], rel=1e-12)


def test_a_probability_of_zero_changes_not_a_byte(tmp_path):
    without = _campaign(tmp_path, None, "without.toml")
    zero = _campaign(tmp_path, dict.fromkeys(MODES[:4], 0.0), "zero.toml")
    run_campaign(without, tmp_path / "without", 300, workers=1)
    run_campaign(zero, tmp_path / "zero", 300, workers=1)
    # modes of probability 0 are no part of the campaign: its configuration (in the file's
    # metadata, what --resume checks) is the one without them
    for name in ("samples.parquet", "dispersion.json"):
        assert (tmp_path / "zero" / name).read_bytes() == (tmp_path / "without" / name).read_bytes(), name


def test_the_draws_are_the_samples_own_and_each_group_flies_on_the_batch_path(tmp_path):
    """A sample's modes are a function of the seed and its index: a chunk of samples 0-59 and
    one of 30-59 give those samples the same rows (the workers and --resume only change the
    chunks). The failure groups fly on the batch path and give the per-sample path's rows."""
    failures = {"recovery.drogue": 0.2, "recovery.main": 0.2, "stage2.ignition": 0.15, "staging.separation": 0.15}
    campaign = _campaign(tmp_path, failures)
    assert batch.batch_unsupported(campaign) is None
    whole = run_chunk(campaign, list(range(60))).table
    part = run_chunk(campaign, list(range(30, 60))).table
    assert whole.slice(30).equals(part)
    labels = whole.column("failure").to_pylist()
    assert labels == ["+".join(draw_failures(failures, 5, i)) for i in range(60)]
    assert len(set(labels)) >= 4 and labels.count("") < 60  # several groups in one chunk
    # rows of every group, batch path and per-sample path, bit for bit
    for modes in {draw_failures(failures, 5, i) for i in range(60)}:
        group = [i for i in range(60) if draw_failures(failures, 5, i) == modes]
        flown = batch.run_chunk(_group(campaign, modes), group)
        assert_same_rows(flown, per_sample_chunk(_group(campaign, modes), group))
    # the drawn shares follow the probabilities (binomial, 600 draws: within 4.5 sigma)
    draws = [draw_failures(failures, 5, i) for i in range(600)]
    for mode, p in failures.items():
        count = sum(mode in d for d in draws)
        assert abs(count - 600 * p) < 4.5 * math.sqrt(600 * p * (1 - p)), mode


def _group(campaign, modes):
    import dataclasses

    from rtraj_cli.vehicle.failures import with_modes

    return dataclasses.replace(campaign, raw=with_modes(campaign.raw, modes), flown=modes)


def test_the_statistics_of_the_nominal_samples_and_of_all(tmp_path):
    campaign = _campaign(tmp_path, {"recovery.main": 0.3, "stage2.ignition": 0.2})
    run_campaign(campaign, tmp_path / "mc", 200, workers=1)
    table = pq.read_table(tmp_path / "mc" / "samples.parquet").to_pydict()
    stats = json.loads((tmp_path / "mc" / "dispersion.json").read_text())
    section = stats["failure_modes"]
    nominal = [i for i, label in enumerate(table["failure"]) if label == ""]
    assert section["nominal"]["samples"] == len(nominal) and 0 < len(nominal) < 200
    assert section["modes"]["recovery.main"]["samples"] == sum("recovery.main" in s for s in table["failure"])
    mean = math.fsum(table["apogee_m"][i] for i in nominal) / len(nominal)
    assert section["nominal"]["statistics"]["apogee_m"]["mean"] == pytest.approx(mean, rel=1e-12)
    assert stats["statistics"]["apogee_m"]["mean"] == pytest.approx(math.fsum(table["apogee_m"]) / 200, rel=1e-12)
    # the unlit samples come down far nearer: every sample's ellipse is not the nominal one
    assert stats["landing"]["ellipses"][2] != section["nominal"]["landing"]["ellipses"][2]


@pytest.mark.slow  # some 10 s: the slow tier
def test_a_campaign_with_failures_killed_and_resumed_on_two_workers_gives_one_runs_files(tmp_path):
    raw = config_raw("spaceport.toml")
    raw = dict(raw, dispersion=dispersion_for(raw), failures={"recovery.main": 0.1, "stage2.ignition": 0.05})
    kill_resume_and_compare(write_config(tmp_path, raw, "campaign.toml"), tmp_path)


@pytest.mark.parametrize(
    ("failures", "words"),
    [
        ({"recovery.main": 1.5}, "failures.recovery.main = 1.5: a failure's probability must be a number in [0, 1]"),
        ({"recovery.main": -0.1}, "must be a number in [0, 1]"),
        ({"recovery.mian": 0.1}, "failures.recovery.mian: no such failure mode; the modes are recovery.drogue"),
        ({"stage3.ignition": 0.1}, "failures.stage3.ignition: the stages that ignite in flight are stage2 to stage2"),
        ({"stage1.ignition": 0.1}, "the stages that ignite in flight are stage2 to stage2"),
        ({"stage1.recovery.main": 0.1}, "failures.stage1.recovery.main: stage1 has no main"),
        ({"stage2.recovery.main": 0.1}, "stage2 is not a spent stage of this 2-stage vehicle (its recovery is recovery.main)"),
    ],
)
def test_bad_failure_tables_are_one_line_and_exit_2(tmp_path, failures, words):
    path = write_config(tmp_path, dict(spaceport_raw(), failures=failures), "bad.toml")
    for command in (("montecarlo", path, "-n", 2, "-o", tmp_path / "mc"), ("run", path, "-o", tmp_path / "run")):
        result = invoke(*command)
        assert result.exit_code == 2 and words in result.stderr, result.output
        assert "Traceback" not in result.output and len(result.stderr.strip().splitlines()) == 1


def test_run_fail_names_the_modes_when_it_is_misspelt(tmp_path):
    result = invoke("run", SPACEPORT, "--fail", "recovery.parachute", "-o", tmp_path / "r")
    assert result.exit_code == 2 and "--fail 'recovery.parachute': no such failure mode" in result.stderr
