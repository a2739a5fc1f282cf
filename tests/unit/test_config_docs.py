"""docs/configuration.md's tables of every key and its default are the schema's.

The tables between the markers of docs/configuration.md ("Every key and its default") are
made from the pydantic schema by `key_tables` below: every key of every table, its other
unit suffixes, its default (or "required") and its allowed values, with the description
the schema gives it. After a change to the schema, write them again with

    .venv/bin/python tests/unit/test_config_docs.py

and the test below fails until that is done.
"""

from __future__ import annotations

import math
import re
import sys
import typing
from pathlib import Path

import annotated_types
from pydantic_core import PydanticUndefined

from rtraj_cli.vehicle.config import ALTERNATIVE_KEYS, ALTERNATIVE_RANGES, Config
from rtraj_cli.vehicle.range_section import RangeSettings
from rtraj_cli.vehicle.section_base import Section
from rtraj_cli.vehicle.sections import (
    Aerodynamics,
    DisplaySettings,
    InitialConditions,
    LaunchSite,
    Recovery,
    SolverSettings,
    Stage,
    Staging,
    StochasticSettings,
    Wind,
)

DOC = Path(__file__).resolve().parents[2] / "docs" / "configuration.md"
BEGIN = "<!-- keys: generated from the schema by tests/unit/test_config_docs.py; do not edit by hand -->"
END = "<!-- keys: end of the generated tables -->"

# The tables in the order the doc gives them: (heading, Section, how the table is needed).
# A table the configuration gains is added after these (`tables`), as "[name], optional".
TABLES: tuple[tuple[str, type[Section], str], ...] = (
    ("[launch_site]", LaunchSite, "required"),
    ("[[stages]] (or the seed's [stage1] and [stage2])", Stage, "required: 1 to 5 stages"),
    ("[stages.aerodynamics]", Aerodynamics, "optional: the stage flies the attitude model with it"),
    ("[staging] (the seed form only)", Staging, "required in the seed form"),
    ("[recovery] (and a spent stage's [stages.recovery])", Recovery, "required, may be empty"),
    ("[initial_conditions]", InitialConditions, "required"),
    ("[wind]", Wind, "optional: calm air"),
    ("[solver]", SolverSettings, "optional"),
    ("[display]", DisplaySettings, "optional"),
    ("[stochastics]", StochasticSettings, "optional"),
    ("[range] (the range's limits and areas, [docs/range-safety.md](range-safety.md))", RangeSettings, "optional"),
)
TABLE_VALUED = ("recovery", "aerodynamics")  # a stage's tables: rows of their own


def _number(value: float) -> str:
    """Return a default number as the doc writes it: short where that is exact."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int):
        return str(value)
    if math.isinf(value):
        return "inf"
    short = f"{value:g}"
    return short if float(short) == value else repr(value)


def default_text(field) -> str:
    """Return a field's default as the doc writes it: "required", "none" (left out) or the value."""
    if field.is_required():
        return "required"
    default = field.default
    if default is PydanticUndefined:
        default = field.default_factory()
    if default is None:
        return "none"
    if isinstance(default, str):
        return f'`"{default}"`' if default else '`""`'
    if isinstance(default, list):
        return f"`{default!r}`"
    return f"`{_number(default)}`"


def allowed_text(field) -> str:
    """Return what values a field allows, from its annotation and its bounds."""
    annotation = field.annotation
    choices = typing.get_args(annotation) if typing.get_origin(annotation) is typing.Literal else ()
    if choices:
        return ", ".join(f'`"{choice}"`' for choice in choices)
    types = {annotation, *typing.get_args(annotation)} - {type(None)}
    if typing.get_origin(annotation) is list:
        return "a list of text"
    if bool in types:
        return "`true` or `false`"
    if str in types:
        return "text"
    bounds = []
    for rule in field.metadata:
        for kind, sign, bound in ((annotated_types.Gt, ">", "gt"), (annotated_types.Ge, ">=", "ge"),
                                  (annotated_types.Lt, "<", "lt"), (annotated_types.Le, "<=", "le")):  # fmt: skip
            if isinstance(rule, kind):
                bounds.append(f"{sign} {_number(getattr(rule, bound))}")
    what = "an integer" if int in types else "a number"
    return f"{what} {', '.join(bounds)}" if bounds else what


def _units(section: type[Section], name: str) -> str:
    base = next((b for b in section.quantities if name.startswith(b + "_")), None)
    if base is None:
        return ""
    return ", ".join(f"`_{suffix}`" for suffix in list(section.quantities[base])[1:])


def table_rows(section: type[Section], table: str) -> list[str]:
    """Return the markdown rows of one table's keys."""
    rows = []
    for name, field in section.model_fields.items():
        if section is Stage and name in TABLE_VALUED:
            continue  # tables of their own
        note = f"; {field.description}" if field.description else ""
        rows.append(f"| `{name}` | {_units(section, name)} | {default_text(field)} | {allowed_text(field)}{note} |")
    for alternative, seed_key in ALTERNATIVE_KEYS.get(table, {}).items():
        low, high = ALTERNATIVE_RANGES[alternative]
        rows.append(
            f"| `{alternative}` |  | none | a number >= {_number(low)}, <= {_number(high)}; instead of "
            f"`{seed_key}` (see [Angles](#angles)) |"
        )
    return rows


def key_tables() -> str:
    """Return the doc's generated tables: every key of every table, its default and what it allows."""
    parts = [
        "Top level: `title` (text, default `\"\"`), `[dispersion]` (`rtraj montecarlo`'s, "
        "[docs/montecarlo.md](montecarlo.md)) and `[failures]` (failure modes and their probabilities, "
        "[docs/range-safety.md](range-safety.md#failures)).",
    ]
    for heading, section, needed in tables():
        table = next((name for name, cls in _config_tables().items() if cls is section), "")
        parts.append(f"**{heading}**, {needed}:")
        parts.append("| key | other units | default | allowed |\n|---|---|---|---|\n" + "\n".join(table_rows(section, table)))
    return "\n\n".join(parts)


def _config_tables() -> dict[str, type[Section]]:
    """Return Config's tables by name (a stage's own tables under stage's names)."""
    tables = {}
    for name, field in Config.model_fields.items():
        for candidate in (field.annotation, *typing.get_args(field.annotation)):
            inner = typing.get_args(candidate) or (candidate,)
            for cls in inner:
                if isinstance(cls, type) and issubclass(cls, Section):
                    tables.setdefault(name, cls)
    return tables


def tables() -> tuple[tuple[str, type[Section], str], ...]:
    """Return TABLES, then every other table of the configuration (a new one), in Config's order."""
    known = {section for _, section, _ in TABLES}
    more = [(f"[{name}]", section, "optional") for name, section in _config_tables().items() if section not in known]
    return (*TABLES, *more)


def doc_block(text: str) -> str:
    """Return the generated part of the doc's text, between the markers."""
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    return text[start:end].strip()


def test_the_doc_tables_are_the_schemas():
    assert doc_block(DOC.read_text(encoding="utf-8")) == key_tables(), (
        "docs/configuration.md's key tables are not the schema's: run .venv/bin/python tests/unit/test_config_docs.py"
    )


def _doc_rows() -> dict[str, dict[str, list[str]]]:
    """Return the doc's generated rows, per table heading: key -> its cells."""
    tables: dict[str, dict[str, list[str]]] = {}
    heading = None
    for line in doc_block(DOC.read_text(encoding="utf-8")).splitlines():
        if line.startswith("**"):
            heading = line.split("**")[1]
            tables[heading] = {}
        elif line.startswith("| `") and heading is not None:
            cells = [cell.strip() for cell in line.strip("|").split(" | ")]
            tables[heading][cells[0].strip("`")] = cells
    return tables


def test_every_schema_key_is_in_the_doc_with_its_default():
    # every table the configuration has is documented, with every key the schema accepts
    documented = {section for _, section, _ in tables()}
    assert set(_config_tables().values()) | {Aerodynamics} == documented
    rows = _doc_rows()
    for heading, section, _ in tables():
        for name, field in section.model_fields.items():
            if section is Stage and name in TABLE_VALUED:
                continue
            assert name in rows[heading], f"{heading} {name} is not in docs/configuration.md"
            assert rows[heading][name][2] == default_text(field), (heading, name)
        for base, accepted in section.quantities.items():  # and every unit of a quantity
            for suffix in list(accepted)[1:]:
                assert f"`_{suffix}`" in rows[heading][f"{base}_{next(iter(accepted))}"][1], (heading, base, suffix)


def test_hand_checked_defaults_in_the_doc():
    # a few read off the schema by hand: the generator's formatting is right
    rows = _doc_rows()
    site = rows["[launch_site]"]
    assert site["rail_length_m"][2] == "required" and "`_in`, `_ft`, `_km`" in site["rail_length_m"][1]
    assert site["x_heading_deg"][2] == "`90`"
    assert rows["[recovery] (and a spent stage's [stages.recovery])"]["parachute_cd"][2] == "`0.97`"
    initial = rows["[initial_conditions]"]
    assert initial["initial_speed_m_s"][2] == "`2.220446049250313e-16`"  # MATLAB's eps, exactly
    assert initial["mass_center_height_m"][2] == "required"
    assert "from the vertical" in initial["rail_inclination_deg"][3]
    assert "counter-clockwise" in initial["rail_azimuth_deg"][3]
    assert "instead of `rail_azimuth_deg`" in initial["rail_heading_deg"][3]
    solver = rows["[solver]"]
    assert solver["max_step_s"][2] == "`inf`" and solver["relative_tolerance"][2] == "`1e-08`"
    assert solver["method"][2] == '`"LSODA"`' and '`"RK45"`' in solver["method"][3]
    stage = rows["[[stages]] (or the seed's [stage1] and [stage2])"]
    assert stage["fin_width_m"][2] == "required" and "span" in stage["fin_width_m"][3]
    assert stage["thrust_scale"][2] == "`1`" and stage["ignition_delay_s"][2] == "none"
    assert rows["[wind]"]["from_deg"][3].endswith("clockwise from true north")


def test_the_seed_names_table_names_only_keys_the_schema_has():
    # the seed-name -> TOML-key table stays right: each key it names exists
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index("## Seed names and TOML keys"):text.index("## Recovery")]
    tables = _config_tables()
    named = re.findall(r"`((?:[a-z_]+|stageN|stage1|stage2)\.[a-z_.*0-9]+)`", section)
    assert len(named) > 50
    for key in named:
        table, _, name = key.partition(".")
        if name.endswith("*") or "." in name:  # stageN.recovery.*, a table's keys
            continue
        cls = Stage if table in ("stageN", "stage1", "stage2") else tables[table]
        accepted = [*cls.accepted_keys(), *ALTERNATIVE_KEYS.get(table, {})]
        assert name in accepted or name in cls.model_fields, key


def write_doc() -> None:
    """Write the generated tables into docs/configuration.md, between the markers."""
    text = DOC.read_text(encoding="utf-8")
    start, end = text.index(BEGIN) + len(BEGIN), text.index(END)
    DOC.write_text(text[:start] + "\n\n" + key_tables() + "\n\n" + text[end:], encoding="utf-8")


if __name__ == "__main__":
    write_doc()
    sys.exit(0)
