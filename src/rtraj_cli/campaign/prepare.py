"""A campaign prepared from its configuration: validated, its dispersion parsed, its kernel loaded."""

from __future__ import annotations

from pathlib import Path

import tomli_w

from rtraj_cli.analysis.containment import range_areas
from rtraj_cli.campaign.inputs import input_digests
from rtraj_cli.campaign.samples import compile_kernel
from rtraj_cli.campaign.schema import FLIGHT_TIMEOUT_S, Campaign, result_columns
from rtraj_cli.campaign.weather import resolve_weather
from rtraj_cli.flight.plan import build_plan
from rtraj_cli.io.model_inputs import load_model
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.config_files import config_to_dict, load_config
from rtraj_cli.vehicle.dispersion import check_samples_valid, nominal_values, parse_dispersion


def prepare_campaign(
    config_path: str | Path | Config,
    seed: int | None = None,
    trajectories: bool = False,
    flight_timeout: float | None = FLIGHT_TIMEOUT_S,
    solver: str = "reference",
) -> Campaign:
    """Return the campaign of a configuration (a file, or a validated Config), or raise
    InputError for a bad one.

    The campaign seed S defaults to the configuration's ``stochastics.seed``.
    """
    if isinstance(config_path, Config):
        config, config_path = config_path, "the configuration"
    else:
        config = load_config(config_path)
    # modes of probability 0 are drawn by no sample: the campaign is the one without them
    failures = {mode: float(p) for mode, p in config.failures.items() if p > 0}
    if config.failures:  # the campaign's own flight flies none: each sample draws its modes
        config = config.model_copy(update={"failures": {}})
    dispersion = parse_dispersion(config.dispersion, str(config_path), len(config.stage_tables))
    # the [wind] file's members or hours drawn: their candidates, and the nominal member
    config, dispersion = resolve_weather(config, dispersion, str(config_path))
    model = load_model(config)
    range_areas(config)  # its files read and checked before any flight (exit 2)
    inputs = input_digests(config)  # what the model read, for --resume to check
    plan = build_plan(model)
    if solver == "compiled":
        compile_kernel(config)
    raw = config_to_dict(config)
    config_toml = tomli_w.dumps({**raw, "failures": failures} if failures else raw)
    raw.pop("dispersion", None)
    nominal = nominal_values(config, dispersion)
    check_samples_valid(raw, dispersion, nominal, str(config_path))
    campaign = Campaign(
        raw=raw,
        dispersion=dispersion,
        nominal=nominal,
        seed=config.stochastics.seed if seed is None else seed,
        trajectories=trajectories,
        config_toml=config_toml,
        flight_timeout=flight_timeout,
        solver=solver,
        result_columns=result_columns(plan),
        bodies=tuple(body.name for body in plan.bodies),
        inputs=inputs,
        failures=failures,
    )
    if solver == "compiled":
        from rtraj_cli.campaign import batch

        batch.warm_up(campaign)
    return campaign
