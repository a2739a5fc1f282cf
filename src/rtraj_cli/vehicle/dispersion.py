"""The ``[dispersion]`` table of a configuration and the reproducible draw of each sample.

A dispersion names a numeric key of the resolved (SI) configuration by its dotted path
and gives it a distribution::

    [dispersion]
    "stage1.thrust_scale" = { normal = 0.02 }                # standard deviation about the nominal
    "launch_site.ground_temperature_K" = { uniform = [290, 300] }   # bounds [low, high]
    "recovery.main_deploy_altitude_m" = { normal = 30, mean = 600 }  # about a given mean

Sample i of a campaign with seed S draws every random number it needs from
``numpy.random.default_rng([S, i])``: first the seed of its stochastic force, then one
number per dispersed key in the keys' sorted order. A sample therefore depends only on
(S, i), never on how many workers ran the campaign or in which order. The [wind] file's
member and launch hour are drawn the same way (``"wind.member"``, ``"wind.time"``:
`rtraj_cli.vehicle.weather_draws`).
"""

from __future__ import annotations

import difflib
import math
import re
import typing
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, ValidationError, model_validator

from rtraj_cli.errors import InputError
from rtraj_cli.physics.atmosphere import air_properties
from rtraj_cli.physics.gravity import earth_radius
from rtraj_cli.vehicle.config import SECTIONS, STAGE_PATH, Config
from rtraj_cli.vehicle.seeding import pcg64_states
from rtraj_cli.vehicle.weather_draws import WEATHER_KEYS, WeatherDraw, parse_weather_draw

STAGE_NUMBER = re.compile(r"stage([1-9])\.")  # the stage a dispersible key belongs to

# Numerical settings are not inputs of the flight: dispersing them would only add noise;
# nor are the range's limits ([range], rtraj aim): what a flight is judged by, not flown with.
NOT_DISPERSIBLE_SECTIONS = ("solver", "display", "range")
# The stochastic force's seed of each sample is drawn, not configured.
STOCHASTIC_SEED_BOUND = 2**63 - 1
# A normal draw beyond this many standard deviations does not happen in any campaign.
DRAW_SPAN_SIGMA = 40.0


def _is_float(annotation: Any) -> bool:
    return annotation is float or float in typing.get_args(annotation)


def dispersible_keys() -> list[str]:
    """Return the dotted paths of every configuration key a dispersion may name.

    A stage is stageK (1 to 5) in either form of the stages; [staging] is the seed form's.
    """
    keys = []
    for section_name, section in SECTIONS.items():
        if section_name in NOT_DISPERSIBLE_SECTIONS:
            continue
        keys.extend(
            f"{section_name}.{name}"
            for name, field in section.model_fields.items()
            if _is_float(field.annotation)
        )
        if STAGE_PATH.fullmatch(section_name):  # a stage's aerodynamics: stageK.aerodynamics.KEY
            keys.extend(f"{section_name}.aerodynamics.{name}" for name in AERODYNAMICS_KEYS)
    return keys


# The aerodynamics keys a dispersion may name: the mass properties and the normal force's
# scale (the geometry's lengths are the vehicle's, not uncertain inputs)
AERODYNAMICS_KEYS = ("cn_alpha_scale", "center_of_mass_m", "center_of_mass_dry_m", "pitch_inertia_kg_m2",
                     "pitch_inertia_dry_kg_m2")  # fmt: skip


class Distribution(BaseModel):
    """One input's distribution: ``normal`` (a standard deviation) or ``uniform`` (bounds)."""

    # inf and NaN make every draw of the key infinite or NaN: every sample would fail
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    normal: float | None = None  # standard deviation, in the key's unit
    mean: float | None = None  # of the normal; the nominal value when left out
    uniform: tuple[float, float] | None = None  # [low, high], in the key's unit

    @model_validator(mode="after")
    def _check(self) -> Distribution:
        if (self.normal is None) == (self.uniform is None):
            raise ValueError("give one distribution: { normal = STD } or { uniform = [LOW, HIGH] }")
        if self.normal is not None and not self.normal >= 0.0:
            raise ValueError(f"the standard deviation must be >= 0, got {self.normal:g}")
        if self.normal is not None and not math.isfinite(DRAW_SPAN_SIGMA * self.normal):
            raise ValueError(f"the standard deviation {self.normal:g} is too large: draws would overflow")
        if self.uniform is not None:
            low, high = self.uniform
            if not low <= high:
                raise ValueError(
                    f"uniform bounds must be [low, high] with low <= high, got [{low:g}, {high:g}]"
                )
            if self.mean is not None:
                raise ValueError(
                    "mean goes with normal; a uniform distribution is set by its bounds"
                )
            if not math.isfinite(high - low):
                raise ValueError(f"uniform bounds [{low:g}, {high:g}] too far apart: draws would overflow")
        return self

    def draw(self, rng: np.random.Generator, nominal: float) -> float:
        """Return one value drawn from the distribution (normal about the mean or nominal)."""
        if self.normal is not None:
            centre = nominal if self.mean is None else self.mean
            return float(centre + self.normal * rng.standard_normal())
        low, high = self.uniform
        return float(rng.uniform(low, high))

    def describe(self) -> dict:
        """Return the distribution as a JSON-ready dict (its TOML form)."""
        return self.model_dump(exclude_none=True)


@dataclass(frozen=True)
class Dispersion:
    """A validated [dispersion] table: (path, distribution) pairs sorted by path (a
    weather key's distribution a `WeatherDraw`)."""

    entries: tuple[tuple[str, Distribution | WeatherDraw], ...]

    @property
    def paths(self) -> list[str]:
        return [path for path, _ in self.entries]

    @property
    def weather(self) -> dict[str, WeatherDraw]:
        """Return the weather keys' draws, by path."""
        return {path: d for path, d in self.entries if isinstance(d, WeatherDraw)}


def _unit_variant(path: str) -> str | None:
    """Return the SI key for a key given in another unit (``stage1.length_in``), else None."""
    section_name, _, key = path.partition(".")
    section = SECTIONS.get(section_name)
    if section is None:
        return None
    for base, accepted in section.quantities.items():
        suffixes = list(accepted)
        if key in {f"{base}_{suffix}" for suffix in suffixes[1:]}:
            return f"{section_name}.{base}_{suffixes[0]}"
    return None


def _of_stages(keys: list[str], stage_count: int | None) -> list[str]:
    """Return the keys a configuration of stage_count stages has (None: any count, 1 to 5)."""
    if stage_count is None:
        return keys
    return [key for key in keys if not (match := STAGE_NUMBER.match(key)) or int(match.group(1)) <= stage_count]


def _path_error(path: str, source: str, stage_count: int | None = None) -> str:
    allowed = _of_stages(dispersible_keys(), stage_count)
    where = f'{source}: [dispersion] "{path}"'
    match = STAGE_NUMBER.match(path)
    if match and stage_count is not None and int(match.group(1)) > stage_count:
        return (f"{where}: this configuration has {stage_count} stage{'s' * (stage_count > 1)} "
                f"(stage1..stage{stage_count}); dispersible keys: {', '.join(allowed)}")  # fmt: skip
    si_key = _unit_variant(path)
    if si_key is not None:
        return f"{where}: dispersions are given in SI units; use the key {si_key}"
    section_name, _, key = path.partition(".")
    if section_name in SECTIONS and key in SECTIONS[section_name].model_fields:
        return (
            f"{where}: not a dispersible key (only floating-point inputs outside [solver] "
            f"and [display] are); dispersible keys: {', '.join(allowed)}"
        )
    close = difflib.get_close_matches(path, allowed, n=1)
    hint = f" (did you mean {close[0]}?)" if close else ""
    return f"{where}: unknown key{hint}; dispersible keys: {', '.join(allowed)}"


def parse_dispersion(table: dict[str, Any], source: str = "configuration",
                     stage_count: int | None = None) -> Dispersion:  # fmt: skip
    """Return the validated [dispersion] table, or raise InputError naming the key at fault.

    stage_count : the configuration's number of stages, when known: a key of a stage it does
    not have is refused, and the keys listed are its own (not stage3-5's of a two-stage one).
    """
    allowed = set(_of_stages(dispersible_keys(), stage_count))
    entries = []
    for path, spec in table.items():
        if path in WEATHER_KEYS:
            entries.append((path, parse_weather_draw(path, spec, source)))
            continue
        if path not in allowed:
            raise InputError(_path_error(path, source, stage_count))
        if not isinstance(spec, dict):
            raise InputError(
                f'{source}: [dispersion] "{path}": expected a table such as {{ normal = 0.02 }} '
                f"or {{ uniform = [LOW, HIGH] }}, got {spec!r}"
            )
        try:
            distribution = Distribution.model_validate(spec)
        except ValidationError as error:
            first = error.errors()[0]
            message = first["msg"].removeprefix("Value error, ")
            if first["type"] == "extra_forbidden":
                message = f"unknown field '{first['loc'][-1]}'; allowed: normal (with optional mean), uniform"
            elif first["loc"]:
                message = (
                    f"{'.'.join(map(str, first['loc']))}: {message}, got {first.get('input')!r}"
                )
            raise InputError(f'{source}: [dispersion] "{path}": {message}') from None
        entries.append((path, distribution))
    return Dispersion(tuple(sorted(entries)))


def nominal_values(config: Config, dispersion: Dispersion) -> dict[str, float]:
    """Return the nominal (configured) value of each dispersed key.

    A ground temperature left out of the configuration (a standard day) has the model
    atmosphere's temperature at the site as its nominal value.
    """
    values = {}
    for path in dispersion.paths:
        if path in WEATHER_KEYS:  # the configured member or hour (None: the file's only member)
            values[path] = getattr(config.wind, path.removeprefix("wind."))
            continue
        section_name, _, key = path.partition(".")
        table = _table(config, section_name, path)
        if key.startswith("aerodynamics."):
            if table.aerodynamics is None:
                raise InputError(f'[dispersion] "{path}": {section_name} has no [stages.aerodynamics] table')
            table, key = table.aerodynamics, key.removeprefix("aerodynamics.")
        value = getattr(table, key)
        if value is None and path == "launch_site.ground_temperature_K":
            site = config.launch_site
            value = air_properties(
                site.elevation_m, earth_radius(math.radians(site.latitude_deg))
            ).T
        if value is None:
            hint = "; a wind profile's strength is dispersed by wind.scale" if section_name == "wind" else ""
            raise InputError(f'[dispersion] "{path}": the configuration gives no {path} to disperse about{hint}')
        values[path] = float(value)
    return values


def _table(config: Config, section_name: str, path: str):
    """Return the validated table a dispersed key belongs to, or raise InputError for one the
    configuration does not have (a third stage of a two-stage vehicle, [staging] beside
    [[stages]])."""
    match = STAGE_PATH.fullmatch(section_name)
    if match:
        stages = config.stage_tables
        index = int(match[1]) - 1
        if index >= len(stages):
            raise InputError(
                f'[dispersion] "{path}": there is no stage {index + 1}; the configuration has {len(stages)}'
            )
        return stages[index]
    table = getattr(config, section_name, None)
    if table is None:
        hint = "; in the [[stages]] form, disperse stageK.ignition_delay_s" if section_name == "staging" else ""
        raise InputError(f'[dispersion] "{path}": the configuration has no [{section_name}] table{hint}')
    return table


def draw_sample(
    dispersion: Dispersion, nominal: dict[str, float], seed: int, index: int
) -> tuple[int, dict[str, float]]:
    """Return sample ``index``'s stochastic-force seed and dispersed inputs for campaign ``seed``."""
    rng = np.random.default_rng([seed, index])
    stochastic_seed = int(rng.integers(STOCHASTIC_SEED_BOUND))
    values = {
        path: distribution.draw(rng, nominal[path]) for path, distribution in dispersion.entries
    }
    return stochastic_seed, values


def draw_samples(
    dispersion: Dispersion, nominal: dict[str, float], seed: int, indices
) -> tuple[list[int], np.ndarray]:
    """Return the stochastic-force seeds and the dispersed inputs (one row per sample, the
    keys in `dispersion.paths` order) of samples `indices`: what `draw_sample` draws.

    The same numbers from the same streams, drawn a run of keys at a time: a run of normals
    is one standard_normal call (the same ziggurat draws, in order), a run of uniforms one
    random call (uniform(low, high) is low + (high - low) times the same double). Each
    sample's generator is `default_rng([seed, i])`'s PCG64 state, worked out for the whole
    chunk at once (`vehicle.seeding.pcg64_states`) and set into one reused generator.
    """
    runs = []  # (first key, end, normal?)
    for j, (_, distribution) in enumerate(dispersion.entries):
        normal = distribution.normal is not None
        if runs and runs[-1][2] == normal:
            runs[-1][1] = j + 1
        else:
            runs.append([j, j + 1, normal])
    entries = [distribution for _, distribution in dispersion.entries]
    weather = [(j, d) for j, d in enumerate(entries) if isinstance(d, WeatherDraw)]
    centre = np.array([
        (nominal[path] if d.mean is None else d.mean) if d.normal is not None else d.uniform[0]
        for path, d in dispersion.entries
    ])  # fmt: skip
    spread = np.array([d.normal if d.normal is not None else d.uniform[1] - d.uniform[0] for d in entries])
    indices = list(indices)
    seeds = []
    draws = np.empty((len(indices), len(entries)))
    bit_generator = np.random.PCG64()
    shared = np.random.Generator(bit_generator)
    for row, (index, state) in enumerate(zip(indices, pcg64_states(seed, indices))):
        if state is None:
            rng = np.random.default_rng([seed, index])
        else:
            bit_generator.state = state
            rng = shared
        seeds.append(int(rng.integers(STOCHASTIC_SEED_BOUND)))
        for first, end, normal in runs:
            draws[row, first:end] = rng.standard_normal(end - first) if normal else rng.random(end - first)
    values = centre + spread * draws
    for j, draw in weather:  # u in [0, 1): the candidate it takes, as a float
        values[:, j] = draw.numbers(values[:, j])
    return seeds, values


def apply_sample(raw: dict, values: dict[str, float], stochastic_seed: int) -> dict:
    """Return a copy of a resolved configuration dict with the sample's inputs set.

    Only the tables it changes are copied (tables of scalars, and a stage's aerodynamics
    table in its stage's); the rest are shared with ``raw``, which stays unchanged.
    """
    sample = dict(raw)
    for path, value in values.items():
        section_name, _, key = path.partition(".")
        match = STAGE_PATH.fullmatch(section_name)
        if match and isinstance(raw.get("stages"), list):
            if sample["stages"] is raw["stages"]:
                sample["stages"] = list(raw["stages"])
            index = int(match[1]) - 1
            if sample["stages"][index] is raw["stages"][index]:
                sample["stages"][index] = dict(raw["stages"][index])
            stage = sample["stages"][index]
            if key.startswith("aerodynamics."):  # a table in the stage's table
                if stage["aerodynamics"] is raw["stages"][index]["aerodynamics"]:
                    stage["aerodynamics"] = dict(stage["aerodynamics"])
                stage["aerodynamics"][key.removeprefix("aerodynamics.")] = value
                continue
            stage[key] = value
            continue
        if sample.get(section_name) is raw.get(section_name):
            sample[section_name] = dict(raw.get(section_name, {}))
        if key.startswith("aerodynamics."):  # the seed form's [stage1.aerodynamics]
            table = sample[section_name]
            if table["aerodynamics"] is raw[section_name]["aerodynamics"]:
                table["aerodynamics"] = dict(table["aerodynamics"])
            table["aerodynamics"][key.removeprefix("aerodynamics.")] = value
            continue
        sample[section_name][key] = value
    sample["stochastics"] = {**raw.get("stochastics", {}), "seed": stochastic_seed}
    return sample


def check_samples_valid(raw: dict, dispersion: Dispersion, nominal: dict[str, float], source: str) -> None:
    """Raise InputError when a dispersion would make (nearly) every sample invalid.

    A normal's mean, or a uniform's bounds and middle, are set into the nominal
    configuration one key at a time and validated: a normal about an invalid mean fails in
    half its samples or more, a uniform invalid at both ends and the middle in all of them,
    so the campaign is refused before it flies (exit 2), not reported failed after.
    """
    from rtraj_cli.vehicle.config_files import validate_config

    for path, distribution in dispersion.entries:
        if isinstance(distribution, WeatherDraw):
            continue  # its candidates are the file's own (WeatherDraw.resolve)
        if distribution.normal is not None:
            if distribution.mean is None:
                continue  # about the nominal value, which is valid
            trials = [distribution.mean]
        else:
            low, high = distribution.uniform
            trials = [low, 0.5 * (low + high), high]
        errors = []
        for value in trials:
            try:
                validate_config(apply_sample(raw, {path: value}, 0), "")
            except InputError as error:
                errors.append((value, str(error).removeprefix(": ")))
        if len(errors) == len(trials):
            value, message = errors[0]
            what = "its mean is" if distribution.normal is not None else "its bounds and middle are"
            raise InputError(
                f'{source}: [dispersion] "{path}": (nearly) every sample would be invalid, as '
                f"{what}: at {value:g}: {message}"
            )
