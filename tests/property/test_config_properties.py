"""Property-based tests: random values of every configuration key through check and run.

Whatever a user writes for any key (NaN, infinities, zero, negative, huge, tiny, strings,
booleans, lists, tables), `rtraj check` and `rtraj run` end with exit status 0, 1 or 2
and no traceback, within a deadline; a flight that is written has no NaN in
summary.json and no point below the ground. The keys come from the pydantic schema,
so a new key is covered without touching this file.
"""

from __future__ import annotations

import contextlib
import json
import math
import signal
import traceback
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from rtraj_cli.cli.app import app
from rtraj_cli.vehicle.config import Config
from rtraj_cli.vehicle.sections import Section
from tests.conftest import one_stage_raw, spaceport_raw, write_config

runner = CliRunner()

EXAMPLE_SECONDS = 120  # a hang is an example that takes longer than this
GROUND_TOLERANCE = 1e-6  # [m] below the ground that round-off may leave a point


def _tables() -> dict[str, type[Section]]:
    """Return the tables of a configuration by dotted name, nested ones included."""
    tables = {}
    for name, field in Config.model_fields.items():
        for candidate in (field.annotation, *getattr(field.annotation, "__args__", ())):
            if isinstance(candidate, type) and issubclass(candidate, Section):
                tables[name] = candidate
            for inner in getattr(candidate, "__args__", ()):  # list[Stage]
                if isinstance(inner, type) and issubclass(inner, Section):
                    tables[name] = inner
    return tables


TABLES = _tables()


def _keys(form: str) -> list[tuple[str, ...]]:
    """Return every key path of the schema for a configuration in the seed or [[stages]] form."""
    stage = TABLES["stage1"]
    keys = [("title",), ("dispersion",)]
    for table, section in TABLES.items():
        if table in ("stage1", "stage2", "staging", "stages"):
            continue
        keys += [(table, key) for key in section.accepted_keys()]
    stage_tables = ("stage1", "stage2") if form == "seed" else ("stages",)
    for table in stage_tables:
        for key in stage.accepted_keys():
            if key == "recovery":
                keys += [(table, "recovery", inner) for inner in TABLES["recovery"].accepted_keys()]
            keys.append((table, key))
    if form == "seed":
        keys += [("staging", key) for key in TABLES["staging"].accepted_keys()]
    return keys


SEED_KEYS = _keys("seed")
STAGES_KEYS = _keys("stages")

SPECIAL = [
    math.nan, math.inf, -math.inf, 0, 0.0, -0.0, -1, -1.0, 1, 0.5, 1e308, -1e308, 1e-308,
    5e-324, 1e30, 1e-30, 2**63, True, False, "", "x", "inf", "1e999", [1.0], [], {"a": 1}, {},
]  # fmt: skip
VALUES = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.text(max_size=8),
)


def _table(raw: dict, path: tuple[str, ...]) -> dict:
    """Return the table holding a key path's key, made (or made a table again) on the way."""
    table = raw
    for part in path[:-1]:
        if part == "stages":
            table = table["stages"][0]
            continue
        if not isinstance(table.get(part), dict):
            table[part] = {}
        table = table[part]
    return table


def _set(raw: dict, path: tuple[str, ...], value) -> None:
    """Set a key of a raw configuration, dropping its other unit variants (as --set does)."""
    table = _table(raw, path)
    key = path[-1]
    section = TABLES.get(path[-2] if len(path) > 1 else "", None)
    if path[-2:-1] in (("stages",), ("stage1",), ("stage2",)):
        section = TABLES["stage1"]
    if section is not None:
        for base, accepted in section.quantities.items():
            if key in {f"{base}_{suffix}" for suffix in accepted}:
                for suffix in accepted:
                    table.pop(f"{base}_{suffix}", None)
    table[key] = value


@contextlib.contextmanager
def _deadline(seconds: int):
    """Raise TimeoutError in the test if its body takes longer than `seconds` (a hang)."""

    def expire(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _invoke(*args) -> object:
    with _deadline(EXAMPLE_SECONDS):
        result = runner.invoke(app, [str(a) for a in args])
    exception = result.exception
    assert exception is None or isinstance(exception, SystemExit), "".join(
        traceback.format_exception(exception)
    )
    assert "Traceback" not in result.output, result.output
    assert result.exit_code in (0, 1, 2), result.output
    return result


def _no_nan(text: str) -> object:
    def reject(constant):
        raise AssertionError(f"summary.json holds {constant}")

    return json.loads(text, parse_constant=reject)


def _check_results(out: Path) -> None:
    _no_nan((out / "summary.json").read_text())
    z = pq.read_table(out / "trajectory.parquet", columns=["z"]).column("z").to_numpy()
    assert not (z < -GROUND_TOLERANCE).any(), f"a point {z.min()} m below the ground"
    events = pq.read_table(out / "events.parquet", columns=["z"]).column("z").to_numpy()
    assert not (events < -GROUND_TOLERANCE).any()


def _changes(keys: list[tuple[str, ...]], count: int):
    return st.lists(st.tuples(st.sampled_from(keys), VALUES), min_size=1, max_size=count)


PROPERTY = settings(
    max_examples=100, deadline=None, database=None, derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)  # fmt: skip


@PROPERTY
@given(changes=_changes(SEED_KEYS, 3))
def test_check_never_fails_with_a_traceback(tmp_path, changes):
    raw = spaceport_raw()
    for path, value in changes:
        _set(raw, path, value)
    try:
        config = write_config(tmp_path, raw)
    except (TypeError, ValueError):  # tomli_w cannot write it (e.g. a list of mixed tables)
        return
    result = _invoke("check", config)
    if result.exit_code:
        assert result.output.startswith("rtraj: error: ") and result.output.count("\n") == 1, result.output


# A flight needs values near its own: each numeric key (its configured value, or the
# schema's default) is multiplied by a factor, so most examples pass the schema and fly.
FACTORS = st.one_of(
    st.sampled_from([0.0, 1e-300, 1e-9, 1e-3, 0.1, 0.5, 0.9, 0.99, 1.01, 1.1, 2.0, 10.0, 1e3, 1e9, 1e300, -1.0]),
    st.floats(min_value=0.0, max_value=20.0),
)


def _current(raw: dict, path: tuple[str, ...]):
    """Return a key's value in a raw configuration, else its schema default (None if none)."""
    table = raw
    for part in path[:-1]:
        table = table["stages"][0] if part == "stages" else table.get(part, {})
        if not isinstance(table, dict):
            return None
    if path[-1] in table:
        return table[path[-1]]
    section = TABLES.get(path[-2] if len(path) > 1 else "")
    if path[-2:-1] in (("stages",), ("stage1",), ("stage2",)):
        section = TABLES["stage1"]
    field = section.model_fields.get(path[-1]) if section is not None else None
    return None if field is None or field.is_required() else field.default


def _numeric(path: tuple[str, ...]) -> bool:
    """Return whether a key path is a number in the schema (any of its unit variants)."""
    section = TABLES.get(path[-2] if len(path) > 1 else "")
    if path[-2:-1] in (("stages",), ("stage1",), ("stage2",)):
        section = TABLES["stage1"]
    if section is None:
        return False
    name = path[-1]
    for base, accepted in section.quantities.items():
        if name in {f"{base}_{suffix}" for suffix in accepted}:
            name = f"{base}_{next(iter(accepted))}"
    field = section.model_fields.get(name)
    annotation = field.annotation if field is not None else None
    return annotation in (int, float) or any(a in (int, float) for a in getattr(annotation, "__args__", ()))


def _near(raw: dict, draw, keys) -> None:
    """Change one to three keys of raw: numbers scaled by FACTORS, others set to VALUES.

    Four times in five a number is changed: other values mostly end at the schema.
    """
    numbers = [path for path in keys if _numeric(path)]
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(numbers if draw(st.integers(0, 4)) else keys))
        value = _current(raw, path)
        if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
            value = value * draw(FACTORS) if value else draw(FACTORS)
        elif value is None and _numeric(path) and draw(st.integers(0, 4)):
            value = draw(st.sampled_from([0.0, 1e-3, 0.5, 1.0, 3.0, 10.0, 300.0, 1e4]))  # a key left out
        else:
            value = draw(VALUES)
        _set(raw, path, value)


def _fly(tmp_path: Path, raw: dict, *options) -> None:
    try:
        config = write_config(tmp_path, raw)
    except (TypeError, ValueError):
        return
    out = tmp_path / "out"
    result = _invoke("run", config, "-o", out, "-q", *options)
    if result.exit_code == 0:
        _check_results(out)
    else:
        assert result.output.startswith("rtraj: error: "), result.output


RUN = settings(PROPERTY, max_examples=50)


@RUN
@given(data=st.data())
def test_run_reference_never_fails_with_a_traceback(tmp_path, data):
    raw = one_stage_raw()
    _near(raw, data.draw, STAGES_KEYS)
    _fly(tmp_path, raw)


@pytest.mark.slow
@settings(RUN, max_examples=150)
@given(data=st.data())
def test_run_reference_two_stage_many(tmp_path, data):
    raw = spaceport_raw()
    _near(raw, data.draw, SEED_KEYS)
    _fly(tmp_path, raw)


# The compiled engine has no step limit of its own yet: a stiff flight (a 3 km wide upper
# stage, sinking for hours) takes it 20 s. No shrinking: it would fly such a failure again
# and again.
@pytest.mark.slow
@settings(RUN, max_examples=100, phases=[Phase.explicit, Phase.reuse, Phase.generate])
@given(data=st.data())
def test_run_compiled_never_fails_with_a_traceback(tmp_path, data):
    pytest.importorskip("numba")
    raw = spaceport_raw()
    _near(raw, data.draw, SEED_KEYS)
    _fly(tmp_path, raw, "--solver", "compiled")
