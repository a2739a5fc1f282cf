"""A campaign's weather drawn per sample: the [wind] file's ensemble member or launch hour.

Two keys of ``[dispersion]`` draw from the reanalysis or forecast file of ``[wind] model =
"reanalysis"`` instead of from a distribution of numbers (docs/montecarlo.md, "Weather
draws")::

    "wind.member" = { members = "all" }          # or members = [0, 3, 5]
    "wind.time" = { uniform_hours = ["2015-01-01T00Z", "2020-12-31T23Z"], hours_of_day = [9, 17], months = [6, 7] }

Each is a uniform choice among its candidates (the members named, or the file's valid times
in the window whose UTC hour is in ``hours_of_day``, an inclusive range that may wrap past
midnight, and whose month is one of ``months``), resolved against the file once per campaign
(`WeatherDraw.resolve`). A sample draws one double u in [0, 1) from its own generator, in the
keys' sorted order as every dispersed key draws (`vehicle.dispersion`), and takes candidate
floor(u n): a function of (S, i) alone, whatever the workers or the chunks.

A drawn member is an integer; a drawn time is ISO 8601 text in UTC
(``2020-02-22T13:00:00Z``), the form ``rtraj run --set wind.time=...`` takes. In a chunk's
array of draws (`dispersion.draw_samples`) each is a float: the member's number, the time's
seconds since 1970 (`WeatherDraw.numbers`; `WeatherDraw.value` turns one back).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from datetime import UTC, datetime
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.sections import parse_utc

WEATHER_KEYS = ("wind.member", "wind.time")
"""The [dispersion] keys that draw the [wind] file's member or valid time."""


class MemberChoice(BaseModel):
    """``"wind.member"``: the members drawn from, ``"all"`` the file's."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    members: Literal["all"] | tuple[int, ...]

    @field_validator("members")
    @classmethod
    def _distinct(cls, value):
        if value != "all":
            if not value:
                raise ValueError("name at least one member, or \"all\"")
            if any(member < 0 for member in value) or len(set(value)) != len(value):
                raise ValueError("members must be distinct whole numbers >= 0 (GRIB's 'number')")
        return value


class TimeChoice(BaseModel):
    """``"wind.time"``: the window of valid times drawn from and its filters."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    uniform_hours: tuple[str, str]  # [FROM, TO], ISO 8601, UTC when no offset is given
    hours_of_day: tuple[int, int] | None = None  # [first, last] UTC hour, inclusive; first > last wraps
    months: tuple[int, ...] | None = Field(None, min_length=1)  # 1 (January) to 12

    @field_validator("uniform_hours", mode="before")
    @classmethod
    def _as_text(cls, value):
        # a TOML date-time written without quotes arrives as a datetime
        if isinstance(value, list | tuple):
            return tuple(v.isoformat() if hasattr(v, "isoformat") else v for v in value)
        return value

    @model_validator(mode="after")
    def _check(self) -> TimeChoice:
        start, end = (parse_utc(text) for text in self.uniform_hours)
        if start > end:
            raise ValueError(f"uniform_hours must be [FROM, TO] with FROM <= TO, got {list(self.uniform_hours)}")
        if self.hours_of_day is not None and not all(0 <= hour <= 23 for hour in self.hours_of_day):
            raise ValueError(f"hours_of_day must be [FIRST, LAST] UTC hours 0 to 23, got {list(self.hours_of_day)}")
        if self.months is not None and not all(1 <= month <= 12 for month in self.months):
            raise ValueError(f"months must be months 1 (January) to 12, got {list(self.months)}")
        return self

    def admits(self, moment: datetime) -> bool:
        """Return whether a valid time (UTC) is in the window and passes the filters."""
        start, end = (parse_utc(text) for text in self.uniform_hours)
        if not start <= moment <= end:
            return False
        if self.hours_of_day is not None:
            first, last = self.hours_of_day
            hour = moment.hour
            if not (first <= hour <= last if first <= last else hour >= first or hour <= last):
                return False
        return self.months is None or moment.month in self.months


def members_text(members: list[int]) -> str:
    """Return ensemble members in words: '0 to 9' when they run on, else '0, 3, 5'.

    >>> members_text([0, 1, 2, 3]), members_text([5]), members_text([0, 3, 5])
    ('0 to 3', '5', '0, 3, 5')
    """
    ordered = sorted(members)
    if len(ordered) > 2 and ordered == list(range(ordered[0], ordered[-1] + 1)):
        return f"{ordered[0]} to {ordered[-1]}"
    return ", ".join(str(m) for m in ordered)


def iso_time(seconds: float) -> str:
    """Return a time given in seconds since 1970-01-01 UTC as ISO 8601 text.

    >>> iso_time(1582376400.0)
    '2020-02-22T13:00:00Z'
    """
    return datetime.fromtimestamp(seconds, UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


@dataclass(frozen=True)
class WeatherDraw:
    """One weather key of [dispersion]: its choice as given and, once resolved against the
    file (`resolve`), its candidates in ascending order: member numbers, or valid times in
    whole seconds since 1970-01-01 UTC."""

    path: str  # "wind.member" or "wind.time"
    choice: MemberChoice | TimeChoice
    choices: tuple[int, ...] = ()
    digest: str = field(default="", compare=False)  # of the candidates: what a cache is keyed by

    # drawn as a uniform double in [0, 1): a run of uniforms in `dispersion.draw_samples`
    normal = None
    mean = None
    uniform = (0.0, 1.0)

    def index(self, u):
        """Return the candidate a draw u in [0, 1) takes (an int, or an array of them)."""
        count = len(self.choices)
        if isinstance(u, np.ndarray):
            return np.minimum((u * count).astype(np.int64), count - 1)
        return min(int(u * count), count - 1)

    def numbers(self, u: np.ndarray) -> np.ndarray:
        """Return the candidates (as floats) draws u in [0, 1) take."""
        return np.asarray(self.choices, dtype=float)[self.index(u)]

    def value(self, number: float) -> int | str:
        """Return a candidate as the [wind] key takes it: a member (int) or a time (ISO text)."""
        return int(number) if self.path == "wind.member" else iso_time(number)

    def draw(self, rng: np.random.Generator, nominal: Any) -> int | str:
        """Return one candidate drawn uniformly (one double from rng)."""
        return self.value(self.choices[self.index(float(rng.random()))])

    def describe(self) -> dict:
        """Return the draw as a JSON-ready dict: its TOML form and the number of candidates."""
        return {**self.choice.model_dump(exclude_none=True), "candidates": len(self.choices)}

    def resolve(self, members: list[int] | None, times: list[datetime], source: str) -> WeatherDraw:
        """Return the draw with its candidates: of the file's members (None: it has none) or
        its valid times (UTC); raise InputError naming the key and the file when none is left."""
        where = f'[dispersion] "{self.path}"'
        if isinstance(self.choice, MemberChoice):
            if members is None:
                raise InputError(f"{source}: {where}: the file holds no ensemble members (no 'number'); "
                                 "draw wind.member only from an ensemble file")  # fmt: skip
            wanted = members if self.choice.members == "all" else list(self.choice.members)
            missing = [member for member in wanted if member not in members]
            if missing:
                raise InputError(f"{source}: {where}: member {missing[0]} is not in the file, whose members are "
                                 f"{members_text(members)}")  # fmt: skip
            choices = tuple(sorted(wanted))
        else:
            ordered = sorted(set(times))
            start, end = (parse_utc(text) for text in self.choice.uniform_hours)
            span = f"{ordered[0]:%Y-%m-%d %H:%M} to {ordered[-1]:%Y-%m-%d %H:%M} UTC"
            if end < ordered[0] or start > ordered[-1]:
                raise InputError(f"{source}: {where}: uniform_hours {list(self.choice.uniform_hours)} is outside "
                                 f"the file, whose {len(ordered)} valid times run from {span}")  # fmt: skip
            choices = tuple(round(t.timestamp()) for t in ordered if self.choice.admits(t))
            if not choices:
                raise InputError(f"{source}: {where}: no valid time of the file (from {span}) is in uniform_hours "
                                 f"{list(self.choice.uniform_hours)} with hours_of_day and months as given")  # fmt: skip
        digest = hashlib.sha256(repr((self.path, choices)).encode()).hexdigest()[:16]
        return WeatherDraw(self.path, self.choice, choices, digest)


def parse_weather_draw(path: str, spec: Any, source: str) -> WeatherDraw:
    """Return a weather key's draw, not yet resolved, or raise InputError naming the key."""
    model = MemberChoice if path == "wind.member" else TimeChoice
    example = ('{ members = "all" } or { members = [0, 3, 5] }' if path == "wind.member" else
               '{ uniform_hours = [FROM, TO], hours_of_day = [9, 17], months = [6, 7] }')  # fmt: skip
    if not isinstance(spec, dict):
        raise InputError(f'{source}: [dispersion] "{path}": expected a table such as {example}, got {spec!r}')
    try:
        return WeatherDraw(path, model.model_validate(spec))
    except ValidationError as error:
        errors = error.errors()
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        message = first["msg"].removeprefix("Value error, ")
        if first["type"] == "extra_forbidden":
            message = f"unknown field '{first['loc'][-1]}'; allowed: {', '.join(model.model_fields)}"
        elif first["type"] == "missing":
            message = f"{first['loc'][0]} is required"
        elif first["loc"]:
            message = f"{first['loc'][0]}: {message}, got {first.get('input')!r}"
        raise InputError(f'{source}: [dispersion] "{path}": {message}; e.g. {example}') from None
