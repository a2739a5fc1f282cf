"""The [dispersion] table: its schema, its error messages and the per-sample draw."""

from __future__ import annotations

import numpy as np
import pytest

from rtraj_cli.campaign.samples import Campaign, run_sample
from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.config_files import validate_config
from rtraj_cli.vehicle.dispersion import (
    Distribution,
    apply_sample,
    dispersible_keys,
    draw_sample,
    draw_samples,
    nominal_values,
    parse_dispersion,
)
from tests.conftest import spaceport_raw


def parse(table: dict):
    return parse_dispersion(table, "flight.toml")


def error_of(table: dict) -> str:
    with pytest.raises(InputError) as caught:
        parse(table)
    assert caught.value.exit_code == 2
    return str(caught.value)


def test_the_issue_inputs_are_dispersible_and_numerics_are_not():
    keys = dispersible_keys()
    for stage in ("stage1", "stage2"):
        for key in (
            "thrust_scale",
            "burn_time_scale",
            "drag_scale",
            "initial_mass_kg",
            "propellant_mass_kg",
        ):
            assert f"{stage}.{key}" in keys
    for key in (
        "initial_conditions.rail_inclination_deg", "initial_conditions.rail_azimuth_deg",
        "launch_site.ground_temperature_K", "staging.delay_s", "recovery.main_deploy_altitude_m",
    ):  # fmt: skip
        assert key in keys
    assert not [key for key in keys if key.startswith(("solver.", "display."))]
    assert "stage1.fin_count" not in keys and "stage1.thrust_curve" not in keys


def test_a_table_parses_sorted_by_key():
    dispersion = parse(
        {
            "stage1.thrust_scale": {"normal": 0.02},
            "launch_site.ground_temperature_K": {"uniform": [290, 300]},
            "recovery.main_deploy_altitude_m": {"normal": 30, "mean": 600},
        }
    )
    assert dispersion.paths == [
        "launch_site.ground_temperature_K", "recovery.main_deploy_altitude_m", "stage1.thrust_scale",
    ]  # fmt: skip
    entries = dict(dispersion.entries)
    assert entries["launch_site.ground_temperature_K"].uniform == (290.0, 300.0)
    assert entries["recovery.main_deploy_altitude_m"].mean == 600
    assert parse({}).entries == ()


def test_negative_standard_deviation_is_refused():
    message = error_of({"stage1.thrust_scale": {"normal": -0.02}})
    assert message.startswith('flight.toml: [dispersion] "stage1.thrust_scale":')
    assert "standard deviation must be >= 0" in message and "-0.02" in message


def test_reversed_bounds_are_refused():
    message = error_of({"launch_site.ground_temperature_K": {"uniform": [300, 290]}})
    assert '"launch_site.ground_temperature_K"' in message
    assert "low <= high" in message and "[300, 290]" in message


def test_unknown_key_names_the_path_suggests_and_lists_the_dispersible_keys():
    message = error_of({"stage1.thrust_scal": {"normal": 0.02}})
    assert '"stage1.thrust_scal": unknown key (did you mean stage1.thrust_scale?)' in message
    assert "dispersible keys:" in message and "staging.delay_s" in message


def test_a_key_in_another_unit_is_refused_with_the_si_key():
    message = error_of({"launch_site.rail_length_in": {"normal": 1}})
    assert "use the key launch_site.rail_length_m" in message
    message = error_of({"launch_site.ground_temperature_degF": {"normal": 1}})
    assert "use the key launch_site.ground_temperature_K" in message


@pytest.mark.parametrize(
    "path", ["stage1.fin_count", "stage1.thrust_curve", "solver.relative_tolerance"]
)
def test_non_numeric_and_numerical_keys_are_not_dispersible(path):
    assert "not a dispersible key" in error_of({path: {"normal": 1}})


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        (0.02, "expected a table such as { normal = 0.02 }"),
        ({}, "give one distribution"),
        ({"normal": 0.1, "uniform": [0, 1]}, "give one distribution"),
        ({"sigma": 0.1}, "unknown field 'sigma'"),
        ({"uniform": [0, 1], "mean": 0.5}, "mean goes with normal"),
        ({"uniform": [0, 1, 2]}, "uniform"),
        ({"normal": "wide"}, "normal"),
    ],
)
def test_malformed_distributions_are_refused(spec, expected):
    assert expected in error_of({"staging.delay_s": spec})


def test_config_accepts_a_dispersion_table():
    raw = spaceport_raw()
    raw["dispersion"] = {"stage1.thrust_scale": {"normal": 0.02}}
    config = validate_config(raw)
    assert config.dispersion == raw["dispersion"]


def test_nominal_values_come_from_the_config_and_the_standard_day():
    raw = spaceport_raw()
    config = validate_config(raw)
    dispersion = parse(
        {"stage1.thrust_scale": {"normal": 0.02}, "launch_site.ground_temperature_K": {"normal": 2}}
    )
    nominal = nominal_values(config, dispersion)
    assert nominal["stage1.thrust_scale"] == 1.0
    # no ground temperature configured: the US 1976 temperature at 1401 m, 288.15 - 6.5 K/km * z
    assert nominal["launch_site.ground_temperature_K"] == pytest.approx(
        288.15 - 6.5e-3 * 1401, abs=0.05
    )


def test_a_sample_depends_only_on_the_seed_and_its_index():
    dispersion = parse(
        {"stage1.thrust_scale": {"normal": 0.02}, "staging.delay_s": {"uniform": [6, 8]}}
    )
    nominal = {"stage1.thrust_scale": 1.0, "staging.delay_s": 7.0}
    first = draw_sample(dispersion, nominal, 42, 3)
    assert draw_sample(dispersion, nominal, 42, 3) == first
    assert draw_sample(dispersion, nominal, 42, 4) != first
    assert draw_sample(dispersion, nominal, 43, 3) != first
    # the table's order in the file does not matter
    reordered = parse(
        {"staging.delay_s": {"uniform": [6, 8]}, "stage1.thrust_scale": {"normal": 0.02}}
    )
    assert draw_sample(reordered, nominal, 42, 3) == first
    # the stochastic seed is drawn first, so it does not depend on the dispersion table
    assert draw_sample(parse({}), {}, 42, 3)[0] == first[0]
    rng = np.random.default_rng([42, 3])
    assert first[0] == int(rng.integers(2**63 - 1))
    assert first[1]["stage1.thrust_scale"] == 1.0 + 0.02 * rng.standard_normal()  # sorted keys
    assert first[1]["staging.delay_s"] == rng.uniform(6, 8)


def test_draws_of_a_chunk_are_the_draws_of_its_samples_one_by_one():
    """draw_samples (the batch path's) draws runs of keys at once: the same numbers, bit for
    bit, as draw_sample's one call per key, whatever the mix of normals and uniforms."""
    dispersion = parse(
        {
            "initial_conditions.rail_azimuth_deg": {"normal": 2.0},
            "initial_conditions.rail_inclination_deg": {"normal": 0.5, "mean": 3.0},
            "launch_site.ground_temperature_K": {"uniform": [290, 305]},
            "launch_site.rail_length_m": {"uniform": [5, 6]},
            "recovery.main_deploy_altitude_m": {"normal": 20.0},
            "stage1.thrust_scale": {"uniform": [0.9, 1.1]},
            "stage2.drag_scale": {"normal": 0.05},
        }
    )
    nominal = dict.fromkeys(dispersion.paths, 1.7)
    # campaign seeds of one, two and four 32-bit words (four and more: SeedSequence mixes
    # the words past its pool of four again), 0; indices up to 2**32 - 1; one past 32 bits
    # (generators made one by one)
    for campaign_seed, indices in [
        (9, [0, 1, 2, 17, 999, 123456, 2**32 - 1]),
        (0, list(range(40))),
        (2**32 + 7, [5, 6]),
        (2**100 + 3, [0, 77]),
        (9, [3, 2**40]),
    ]:
        seeds, values = draw_samples(dispersion, nominal, campaign_seed, indices)
        for row, index in enumerate(indices):
            seed, one = draw_sample(dispersion, nominal, campaign_seed, index)
            assert seeds[row] == seed, (campaign_seed, index)
            assert values[row].tolist() == list(one.values()), (campaign_seed, index)


def test_the_chunk_s_generator_states_are_numpy_s_and_checked_against_it(monkeypatch):
    """pcg64_states works out SeedSequence and PCG64's seeding; should it ever disagree
    with numpy's (a change of numpy), every sample takes numpy's own way, same draws."""
    from rtraj_cli.vehicle import seeding as module

    indices = list(range(0, 5000, 37))
    states = module.pcg64_states(2024, indices)
    for index, state in zip(indices, states):
        assert state == np.random.PCG64(np.random.SeedSequence([2024, index])).state
    monkeypatch.setattr(module, "_PCG_MULTIPLIER", module._PCG_MULTIPLIER + 2)
    assert module.pcg64_states(2024, indices) == [None] * len(indices)
    dispersion = parse({"stage1.thrust_scale": {"normal": 0.02}})
    seeds, values = draw_samples(dispersion, {"stage1.thrust_scale": 1.0}, 2024, indices[:5])
    one_by_one = [draw_sample(dispersion, {"stage1.thrust_scale": 1.0}, 2024, i) for i in indices[:5]]
    assert seeds == [seed for seed, _ in one_by_one]
    assert values[:, 0].tolist() == [one["stage1.thrust_scale"] for _, one in one_by_one]


def test_zero_spread_draws_the_nominal_exactly():
    dispersion = parse(
        {"stage1.thrust_scale": {"normal": 0.0}, "staging.delay_s": {"uniform": [7, 7]}}
    )
    _, values = draw_sample(dispersion, {"stage1.thrust_scale": 1.0, "staging.delay_s": 7.0}, 0, 11)
    assert values == {"stage1.thrust_scale": 1.0, "staging.delay_s": 7.0}


def test_apply_sample_sets_the_inputs_and_the_stochastic_seed_on_a_copy():
    raw = spaceport_raw()
    sample = apply_sample(
        raw, {"stage1.thrust_scale": 1.01, "launch_site.ground_temperature_K": 295.0}, 99
    )
    assert sample["stage1"]["thrust_scale"] == 1.01
    assert sample["launch_site"]["ground_temperature_K"] == 295.0
    assert sample["stochastics"]["seed"] == 99
    assert "thrust_scale" not in raw["stage1"] and raw["stochastics"].get("seed") is None


def test_distribution_describes_itself_as_its_toml_form():
    assert Distribution(normal=0.5).describe() == {"normal": 0.5}
    assert Distribution(uniform=(1, 2)).describe() == {"uniform": (1.0, 2.0)}


def _campaign(table: dict) -> Campaign:
    raw = spaceport_raw()
    config = validate_config(raw)
    dispersion = parse(table)
    return Campaign(
        raw=config.model_dump(exclude_none=True),
        dispersion=dispersion,
        nominal=nominal_values(config, dispersion),
        seed=5,
        trajectories=False,
        config_toml="",
    )


def test_an_out_of_range_sample_is_recorded_as_invalid_not_raised():
    result = run_sample(
        _campaign({"initial_conditions.rail_inclination_deg": {"uniform": [-3, -1]}}), 0
    )
    assert result.row["status"] == "invalid"
    assert result.row["error"].startswith(
        "sampled configuration: initial_conditions.rail_inclination_deg:"
    )
    assert "greater than or equal to 0" in result.row["error"]
    assert -3 <= result.row["initial_conditions.rail_inclination_deg"] <= -1
    assert "apogee_m" not in result.row


def test_a_flight_that_never_leaves_the_rail_is_recorded_as_failed():
    result = run_sample(_campaign({"stage1.thrust_scale": {"uniform": [0.01, 0.02]}}), 0)
    assert result.row["status"] == "failed"
    assert result.row["error"].startswith("sequence 1 (rail): the vehicle never leaves the rail")
