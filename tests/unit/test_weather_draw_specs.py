"""The weather keys of [dispersion] (vehicle.weather_draws): parsing, the filters and the draw.

A drawn candidate is candidate floor(u n) of n, u the sample's uniform double: the chunk's
draws (`draw_samples`) are the one-by-one draws (`draw_sample`), and every candidate is
taken with the frequency 1/n (a binomial bound, stated below).
"""

from __future__ import annotations

from datetime import UTC, datetime

import numpy as np
import pytest

from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.dispersion import Dispersion, draw_sample, draw_samples, parse_dispersion
from rtraj_cli.vehicle.weather_draws import TimeChoice, WeatherDraw, iso_time, parse_weather_draw


def resolved(path: str, spec: dict, members=None, times=()) -> WeatherDraw:
    return parse_weather_draw(path, spec, "test.toml").resolve(members, list(times), "wind.grib2")


HOURS = [datetime(2020, month, day, hour, tzinfo=UTC) for month in (5, 6, 7) for day in (1, 15) for hour in range(24)]


def test_the_filters_take_the_window_the_hours_and_the_months():
    draw = resolved("wind.time", {"uniform_hours": ["2020-06-01T00Z", "2020-07-15T12:00Z"],
                                  "hours_of_day": [9, 11], "months": [6, 7]}, times=HOURS)  # fmt: skip
    taken = [datetime.fromtimestamp(t, UTC) for t in draw.choices]
    assert [(t.month, t.day, t.hour) for t in taken] == [(6, 1, 9), (6, 1, 10), (6, 1, 11), (6, 15, 9), (6, 15, 10),
                                                        (6, 15, 11), (7, 1, 9), (7, 1, 10), (7, 1, 11), (7, 15, 9),
                                                        (7, 15, 10), (7, 15, 11)]  # fmt: skip
    night = TimeChoice(uniform_hours=("2020-01-01T00Z", "2021-01-01T00Z"), hours_of_day=(22, 1))
    assert [h for h in range(24) if night.admits(datetime(2020, 6, 1, h, tzinfo=UTC))] == [0, 1, 22, 23]


def test_a_chunk_draws_the_one_by_one_candidates_each_as_often():
    members = resolved("wind.member", {"members": [8, 0, 3, 5]}, members=list(range(10)))
    assert members.choices == (0, 3, 5, 8)
    hours = resolved("wind.time", {"uniform_hours": ["2020-05-01T00Z", "2020-05-01T23Z"]}, times=HOURS)
    dispersion = parse_dispersion({"stage1.thrust_scale": {"normal": 0.02}})
    dispersion = Dispersion(tuple(sorted([*dispersion.entries, ("wind.member", members), ("wind.time", hours)])))
    nominal = {"stage1.thrust_scale": 1.0, "wind.member": None, "wind.time": None}
    indices = list(range(4000))
    _, values = draw_samples(dispersion, nominal, 7, indices)
    for i in (0, 1, 999, 3999):
        _, one = draw_sample(dispersion, nominal, 7, i)
        assert values[i, 1] == one["wind.member"] and iso_time(values[i, 2]) == one["wind.time"]
        assert isinstance(one["wind.member"], int)
    # each of 4 members drawn 1000 times on average, std sqrt(4000 p (1 - p)) = 27: within 5 std
    counts = np.unique(values[:, 1], return_counts=True)
    assert counts[0].tolist() == [0, 3, 5, 8] and all(abs(c - 1000) < 5 * 27.4 for c in counts[1])
    assert len(np.unique(values[:, 2])) == 24


def test_the_last_candidate_is_taken_by_the_largest_draw():
    draw = resolved("wind.member", {"members": "all"}, members=[0, 1, 2])
    assert [draw.index(u) for u in (0.0, 1 / 3 - 1e-12, 1 / 3, 0.999999999999)] == [0, 0, 1, 2]


@pytest.mark.parametrize(
    ("path", "spec", "members", "expected"),
    [
        ("wind.member", {"members": "some"}, None, "members"),
        ("wind.member", {"members": [1, 1]}, None, "distinct"),
        ("wind.member", [0, 1], None, 'expected a table such as { members = "all" }'),
        ("wind.time", {"uniform_hours": ["2020-13-01T00Z", "2020-06-01T00Z"]}, None, "not an ISO 8601"),
        ("wind.time", {"uniform_hours": ["2020-06-01T00Z", "2020-06-02T00Z"], "months": [0]}, None, "months 1"),
        ("wind.time", {"uniform_hours": ["2020-06-01T00Z", "2020-06-02T00Z"], "months": []}, None, "months"),
    ],
)
def test_a_malformed_weather_draw_names_the_key(path, spec, members, expected):
    with pytest.raises(InputError) as error:
        parse_weather_draw(path, spec, "test.toml")
    assert f'test.toml: [dispersion] "{path}"' in str(error.value) and expected in str(error.value)
