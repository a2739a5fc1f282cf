"""Configuration files: reading the TOML, ``--set`` overrides, and one-line validation errors.

A dotted key path (``--set KEY=VALUE``, a ``[dispersion]`` key) names a table and a key:
``launch_site.elevation_m``, ``recovery.main_deploy_altitude_m``. A stage is ``stageK``
(K = 1 for the bottom stage) in either form of the stages: in the ``[[stages]]`` form it is
the K-th ``[[stages]]`` table (``stages.K`` says the same), so ``stage2.thrust_scale``
means the same in both forms; a spent stage's recovery is ``stageK.recovery.KEY``.
"""

from __future__ import annotations

import difflib
import os
import stat
import tomllib
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from rtraj_cli.errors import InputError
from rtraj_cli.vehicle.config import (
    ALTERNATIVE_KEYS,
    CURVE_KEYS,
    FILE_KEYS,
    SECTIONS,
    STAGE_PATH,
    Config,
)
from rtraj_cli.vehicle.sections import Section, Stage


def _parse_override(text: str) -> tuple[list[str], Any]:
    """Return the dotted key path and TOML value of a ``--set KEY=VALUE`` override."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise InputError(f"--set {text!r}: expected KEY=VALUE, e.g. --set launch_site.elevation_m=1401")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()  # a bare word is taken as a string, as a shell user expects
    return key.split("."), parsed


def _section_of(section: type[Section] | None, name: str) -> type[Section] | None:
    """Return the Section class of table `name` inside `section` (None at the top level)."""
    if section is None:
        return SECTIONS.get(name)
    field = section.model_fields.get(name)
    if field is None:
        return None
    for candidate in (field.annotation, *getattr(field.annotation, "__args__", ())):
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            return candidate
    return None


def locate(raw: dict, path: list[str], create: bool = False, what: str = "key") -> tuple[dict, str, type[Section] | None]:
    """Return (the table holding the key, the key, that table's Section class) of a dotted path.

    ``stageK`` resolves to the K-th ``[[stages]]`` table in that form. create : make the
    tables on the way (an override of a table the file leaves out). Raises InputError
    naming the path where a part is not a table.
    """
    table, section = raw, None
    dotted = ".".join(path)
    if len(path) > 2 and path[0] == "stages" and path[1].isdigit():  # stages.K: the same as stageK
        path = [f"stage{path[1]}", *path[2:]]
    for depth, part in enumerate(path[:-1]):
        match = STAGE_PATH.fullmatch(part) if depth == 0 else None
        if match and isinstance(raw.get("stages"), list):
            index = int(match[1]) - 1
            if index >= len(raw["stages"]):
                raise InputError(
                    f"{what} {dotted!r}: there is no stage {index + 1}; the configuration has "
                    f"{len(raw['stages'])} [[stages]] tables"
                )
            table, section = raw["stages"][index], Stage
            continue
        next_table = table.get(part)
        if next_table is None and create:
            next_table = table[part] = {}
        if not isinstance(next_table, dict):
            raise InputError(f"{what} {dotted!r}: {part} is not a table")
        table, section = next_table, _section_of(section, part)
    return table, path[-1], section


def _apply_override(raw: dict, path: list[str], value: Any, text: str) -> None:
    if path[0] == "failures" and len(path) > 1:  # its keys are dotted modes: recovery.main
        if not isinstance(raw.setdefault("failures", {}), dict):
            raise InputError(f"--set {text!r}: failures is not a table")
        raw["failures"][".".join(path[1:])] = value
        return
    table, key, section = locate(raw, path, create=True, what="--set")
    if section is not None:
        # a value in another unit replaces the configured one instead of clashing with it
        for base, accepted in section.quantities.items():
            if key in {f"{base}_{suffix}" for suffix in accepted}:
                for suffix in accepted:
                    table.pop(f"{base}_{suffix}", None)
        if key in (*CURVE_KEYS, *FILE_KEYS.get(path[0], ())) and isinstance(value, str):
            value = str(Path(value).expanduser().resolve())
        elif key in FILE_KEYS.get(path[0], ()) and isinstance(value, list):
            value = [str(Path(item).expanduser().resolve()) if isinstance(item, str) else item for item in value]
    # an angle in the other convention (rail_heading_deg for rail_azimuth_deg) replaces it too
    for alternative, seed_key in ALTERNATIVE_KEYS.get(path[0], {}).items() if len(path) == 2 else ():
        if key in (alternative, seed_key):
            table.pop(seed_key if key == alternative else alternative, None)
    table[key] = value


def stage_tables(raw: dict) -> list[dict]:
    """Return the stage tables of a raw configuration, in either form, bottom first."""
    if isinstance(raw.get("stages"), list):
        return [table for table in raw["stages"] if isinstance(table, dict)]
    return [raw[name] for name in ("stage1", "stage2") if isinstance(raw.get(name), dict)]


def _resolve_paths(raw: dict, base: Path) -> None:
    tables = [(table, CURVE_KEYS) for table in stage_tables(raw)]
    tables += [(table["aerodynamics"], CURVE_KEYS) for table in stage_tables(raw)
               if isinstance(table.get("aerodynamics"), dict)]  # fmt: skip
    tables += [(raw[name], keys) for name, keys in FILE_KEYS.items() if isinstance(raw.get(name), dict)]
    for table, keys in tables:
        for key in keys:
            if isinstance(table.get(key), str):
                table[key] = str((base / Path(table[key]).expanduser()).resolve())
            elif isinstance(table.get(key), list):  # a list of files ([range] keep_out)
                table[key] = [str((base / Path(item).expanduser()).resolve()) if isinstance(item, str) else item
                              for item in table[key]]  # fmt: skip


def _table_of(loc: list) -> tuple[str, type[Section] | None]:
    """Return how the user names the table of an error's location, and its Section class."""
    parts, section, label = loc[:-1], None, ""
    i = 0
    while i < len(parts):
        part = parts[i]
        if part == "stages" and i + 1 < len(parts) and isinstance(parts[i + 1], int):
            label, section = f"[[stages]] {parts[i + 1] + 1}", Stage
            i += 2
            continue
        section = _section_of(section, str(part)) if i else SECTIONS.get(str(part), _section_of(Config, str(part)))
        label = f"{label} [{part}]".strip() if label else f"[{part}]"
        i += 1
    return label, section


# Keys other tools' users type, and rtraj's: difflib's closest name can mislead (motor_file
# is closest to `motor`, a motor's designation, though the file goes in thrust_curve).
KEY_ALIASES = {
    "motor_file": "thrust_curve", "engine_file": "thrust_curve", "eng_file": "thrust_curve",
    "thrust_file": "thrust_curve", "thrust_curve_file": "thrust_curve", "motor_path": "thrust_curve",
    "drag_file": "drag_curve", "cd_file": "drag_curve", "drag_table": "drag_curve", "cd_curve": "drag_curve",
    "power_on_drag_curve": "drag_curve_power_on",
}


def _format_error(error: dict, source: str, raw: dict) -> str:
    loc = list(error["loc"])
    kind = error["type"]
    label, section = _table_of(loc)
    key = str(loc[-1]) if loc else ""
    if kind == "extra_forbidden":
        parent = section if loc[:-1] else Config
        allowed = parent.accepted_keys() if parent is not None else []
        if len(loc) == 2:
            allowed += list(ALTERNATIVE_KEYS.get(str(loc[0]), ()))
        close = [KEY_ALIASES[key]] if KEY_ALIASES.get(key) in allowed else difflib.get_close_matches(key, allowed, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        table = f"{label} " if label else ""
        return f"{source}: {table}unknown key '{key}'{hint}; allowed keys: {', '.join(allowed)}"
    if kind == "missing":
        if section is not None:
            base = next((b for b in section.quantities if key.startswith(b + "_")), None)
            if base is not None:
                keys = " or ".join(f"{base}_{s}" for s in section.quantities[base])
                return f"{source}: {label} missing required key: give {keys}"
        if len(loc) == 1:
            return f"{source}: missing required table [{key}]"
        return f"{source}: {label} missing required key '{key}'"
    where = _where(loc)
    message = error["msg"].removeprefix("Value error, ")
    if kind.endswith(("_type", "_parsing")):
        message = f"{message}, got {error.get('input')!r}"
    if kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal", "finite_number"):
        message = f"{message}, got {error.get('input')!r}"
        given = _given_key(raw, loc, section)
        if given:
            message += f" (after converting {given} to SI)"
    if not where:  # a rule across keys: its message names them
        return f"{source}: {message}"
    return f"{source}: {where}: {message}"


def _where(loc: list) -> str:
    """Return an error's location as the user names it: launch_site.elevation_m, [[stages]] 2 length_m."""
    if len(loc) >= 2 and loc[0] == "stages" and isinstance(loc[1], int):
        rest = ".".join(str(part) for part in loc[2:])
        return f"[[stages]] {loc[1] + 1}" + (f" {rest}" if rest else "")
    return ".".join(str(part) for part in loc)


def _given_key(raw: dict, loc: list, section: type[Section] | None) -> str | None:
    """Return the user's unit-suffixed key where an error names its SI equivalent."""
    if section is None or not loc:
        return None
    table: Any = raw
    for part in loc[:-1]:
        table = table[part] if isinstance(table, list) and isinstance(part, int) else (
            table.get(part) if isinstance(table, dict) else None
        )
        if table is None:
            return None
    if not isinstance(table, dict):
        return None
    for base, accepted in section.quantities.items():
        if loc[-1] == f"{base}_{next(iter(accepted))}":
            for suffix in list(accepted)[1:]:
                if f"{base}_{suffix}" in table:
                    return f"{base}_{suffix}"
    return None


# The largest configuration read: a TOML file of keys is some kilobytes; a link to
# /dev/zero or a file of another kind must not fill the memory (io.textfiles bounds the
# other inputs the same way; vehicle/ does not import io/)
MAX_CONFIG_BYTES = 16 * 2**20


def _check_regular(path: Path) -> None:
    """Raise InputError for a configuration that is not a regular file of at most
    MAX_CONFIG_BYTES (a named pipe would block the read for ever), before opening it."""
    info = os.stat(path)  # FileNotFoundError and other OSErrors: the caller's messages
    if stat.S_ISDIR(info.st_mode):
        raise InputError(f"{path}: is a directory, not a configuration file")
    if not stat.S_ISREG(info.st_mode):
        raise InputError(f"{path}: is not a regular file (a named pipe, a device or a socket); a "
                         "configuration must be a TOML file")  # fmt: skip
    if info.st_size > MAX_CONFIG_BYTES:
        raise InputError(f"{path}: is {info.st_size:,} bytes; a configuration may hold at most "
                         f"{MAX_CONFIG_BYTES // 2**20} MiB")  # fmt: skip


def read_raw_config(path: str | Path) -> dict:
    """Return the parsed TOML of a configuration file, or raise InputError naming it."""
    path = Path(path)
    try:
        _check_regular(path)
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: configuration file not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read the configuration ({error.__class__.__name__})") from None
    except OSError as error:  # a loop of symbolic links, a name too long, an I/O error
        raise InputError(f"{path}: cannot read the configuration ({error.strerror or error})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{path}: TOML syntax error: {error}") from None


def validate_config(raw: dict, source: str = "configuration") -> Config:
    """Return the validated configuration, or raise InputError with one line for the first error."""
    try:
        return Config.model_validate(raw)
    except ValidationError as error:
        # a misspelt key shows up as unknown and as missing: name the misspelling first
        errors = sorted(error.errors(), key=lambda e: e["type"] != "extra_forbidden")
        message = _format_error(errors[0], source, raw)
        if len(errors) > 1:
            message += f" (and {len(errors) - 1} more)"
        raise InputError(message) from None


def load_config(path: str | Path, overrides: tuple[str, ...] | list[str] = ()) -> Config:
    """Return the validated configuration from a TOML file with ``--set`` overrides applied.

    Curve paths in the file are relative to the file; paths given with ``--set`` are
    relative to the current directory.
    """
    path = Path(path)
    raw = read_raw_config(path)
    try:
        base = path.resolve().parent
    except (OSError, RuntimeError) as error:  # RuntimeError: a symbolic-link loop (Python < 3.13)
        raise InputError(f"{path}: cannot resolve the configuration's directory ({error})") from None
    _resolve_paths(raw, base)
    for text in overrides:
        key_path, value = _parse_override(text)
        _apply_override(raw, key_path, value, text)
    return validate_config(raw, str(path))


def config_from_raw(raw: dict, base: str | Path, overrides: tuple[str, ...] | list[str] = (),
                    source: str = "configuration") -> Config:  # fmt: skip
    """Return the validated configuration of a parsed TOML dict (a copy is changed, not ``raw``).

    Curve and weather paths in it are relative to ``base``; overrides as in `load_config`.
    """
    import copy

    raw = copy.deepcopy(raw)
    _resolve_paths(raw, Path(base))
    for text in overrides:
        key_path, value = _parse_override(text)
        _apply_override(raw, key_path, value, text)
    return validate_config(raw, source)


def config_to_dict(config: Config) -> dict:
    """Return the resolved configuration as a TOML-ready dict (None values and an empty
    [failures] table left out)."""
    raw = config.model_dump(exclude_none=True)
    if not raw.get("failures"):
        raw.pop("failures", None)
    return raw
