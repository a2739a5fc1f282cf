"""The one-file HTML report of a flight or a campaign (``rtraj report``).

The page is the jinja2 template ``templates/report.html.j2`` filled from the result files
alone: the configuration's essentials, the tables, the warnings, and the figures of
``present.plots`` / ``present.campaign_plots`` embedded as base64 PNG, so the file opens
offline and fetches nothing. Nothing here recomputes the flight.
"""

from __future__ import annotations

import base64
import io
import math
from pathlib import Path

from rtraj_cli import __version__
from rtraj_cli.errors import InputError
from rtraj_cli.io.results import (
    campaign_config,
    check_campaign,
    is_campaign,
    read_resolved_config,
    read_results,
)
from rtraj_cli.present.quantities import label_of, unit_of, wind_words
from rtraj_cli.present.run_tables import fixed
from rtraj_cli.present.run_tables import format_cell as _fmt

TEMPLATE = "report.html.j2"
# The report's figures: a flight's (present.plots.FIGURES) and a campaign's, in this order.
FLIGHT_FIGURES = ("altitude", "downrange", "trajectory_3d", "speed", "forces", "vehicle", "angles", "wind",
                  "atmosphere")  # fmt: skip
CAMPAIGN_FIGURES = ("landing", "convergence", "apogee_histogram")
# Units of dispersion.json's quantities, by the end of their names


def _png(figure) -> str:
    """Return a matplotlib figure as a data: URI of a PNG."""
    from rtraj_cli.present.plot_axes import DPI

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii")


def _length(value) -> str:
    return "-" if value is None else f"{value:g} m"


def hemisphere(degrees: float, positive: str, negative: str) -> str:
    """Return a latitude or longitude as a map says it: "106.975 deg W", not "-106.97500 deg E"."""
    if degrees != degrees:
        return "-"
    return f"{abs(degrees):.6g} deg {positive if degrees >= 0 else negative}"


def essentials(config: dict, solver: dict | None = None) -> list[tuple[str, str]]:
    """Return the configuration's essentials as (label, value) rows: site, stages, recovery,
    launch, wind, stochastic force and solver."""
    from rtraj_cli.vehicle.config_files import stage_tables

    site = config.get("launch_site", {})
    rows = [("launch site", site.get("name") or "-")]
    where = hemisphere(site.get("latitude_deg", float("nan")), "N", "S")
    if site.get("longitude_deg") is not None:
        where += ", " + hemisphere(site["longitude_deg"], "E", "W")
    rows += [
        ("latitude, longitude", where),
        ("elevation above sea level", _length(site.get("elevation_m"))),
        ("frame x axis bearing", f"{site.get('x_heading_deg', 90.0):g} deg from true north"),
        ("rail length", _length(site.get("rail_length_m"))),
    ]
    if site.get("ground_temperature_K") is not None:
        rows.append(("ground temperature", f"{site['ground_temperature_K']:g} K"))
    for number, stage in enumerate(stage_tables(config), start=1):
        motor = Path(str(stage.get("thrust_curve", "-"))).name
        rows.append((
            f"stage {number}",
            f"initial mass {_fmt(stage.get('initial_mass_kg'))} kg, propellant {_fmt(stage.get('propellant_mass_kg'))} kg, "
            f"diameter {_fmt(stage.get('outer_diameter_m'), 4)} m, length {_fmt(stage.get('length_m'), 4)} m, "
            f"motor {motor}",
        ))  # fmt: skip
    if "staging" in config and config["staging"].get("delay_s") is not None:
        rows.append(("staging delay", f"{config['staging']['delay_s']:g} s"))
    recovery = config.get("recovery", {})
    canopies = []
    for canopy in ("drogue", "main"):
        if recovery.get(f"{canopy}_diameter_m") is not None:
            canopies.append(f"{canopy} {recovery[f'{canopy}_diameter_m']:.4g} m diameter")
        elif recovery.get(f"{canopy}_cd_area_m2") is not None:
            canopies.append(f"{canopy} Cd*S {recovery[f'{canopy}_cd_area_m2']:.4g} m^2")
    if recovery.get("main_deploy_altitude_m") is not None:
        canopies.append(f"main at {recovery['main_deploy_altitude_m']:g} m above the site")
    rows.append(("recovery", ", ".join(canopies) or "none (ballistic descent)"))
    launch = config.get("initial_conditions", {})
    if launch:
        rows.append(("rail", f"inclination {_fmt(launch.get('rail_inclination_deg'))} deg from vertical, "
                             f"azimuth {_fmt(launch.get('rail_azimuth_deg'))} deg counter-clockwise from x"))  # fmt: skip
    rows.append(("wind", wind_words(config.get("wind", {}))))
    stochastics = config.get("stochastics", {})
    if stochastics.get("enabled"):
        rows.append(("stochastic force", f"on, bound n = {stochastics.get('bound')}, seed {stochastics.get('seed')}"))
    else:
        rows.append(("stochastic force", "off"))
    if solver:
        rows.append(("solver", f"{solver.get('method')}, rtol {solver.get('relative_tolerance')}, "
                               f"atol {solver.get('absolute_tolerance')}, {solver.get('steps')} steps"))  # fmt: skip
    return rows


def _event_rows(events: dict, body: int) -> list[list[str]]:
    bodies = events.get("body", [0] * len(events["seq"]))
    rows = []
    for i in range(len(events["seq"])):
        if int(bodies[i]) != body:
            continue
        rows.append([
            str(int(events["seq"][i])), str(events["name"][i]), fixed(events["t"][i], 3), fixed(events["z"][i]),
            fixed(math.hypot(events["x"][i], events["y"][i])), fixed(events["v"][i], 2), fixed(events["Ma"][i], 3),
            f"{events['m'][i]:.2f}",
        ])  # fmt: skip
    return rows


def flight_context(directory: Path) -> dict:
    """Return the template's values for a flight directory."""
    import matplotlib

    from rtraj_cli.columns import LAST_SEQUENCE
    from rtraj_cli.present.plot_axes import STYLE, select
    from rtraj_cli.present.plots import FIGURES
    from rtraj_cli.present.run_tables import summary_rows

    results = read_results(directory)
    summary = results.summary
    config, _ = read_resolved_config(directory, results.config_toml)
    vehicle = results.for_body(0)
    selection = select(vehicle, vehicle.clip((1, LAST_SEQUENCE)), "deg")
    figures = []
    if not selection.empty:
        selection.spent = [results.for_body(body) for body in results.bodies if body]
        with matplotlib.rc_context(STYLE):
            for name in FLIGHT_FIGURES:
                make, caption = FIGURES[name]
                figures.append({"name": name, "caption": caption, "src": _png(make(selection))})
    spent_events = []
    for body in results.bodies:
        if body:
            spent_events += [[f"stage {body}", *row] for row in _event_rows(results.events, body)]
    spent = []
    for body in summary.get("bodies") or []:
        impact = "-" if body.get("impact_x_m") is None else f"{fixed(body['impact_x_m'])}, {fixed(body['impact_y_m'])}"
        spent.append([body.get("name", ""), _fmt(body.get("separation_time_s")), _fmt(body.get("apogee_m")),
                      _fmt(body.get("impact_time_s")), impact, _fmt(body.get("impact_range_m")),
                      _fmt(body.get("impact_speed_m_s"))])  # fmt: skip
    return {
        "kind": "flight",
        "title": str(config.get("title") or config.get("launch_site", {}).get("name") or directory.name),
        "essentials": essentials(config, summary.get("solver")),
        "events": _event_rows(results.events, 0),
        "spent_events": spent_events,
        "summary": [(name, _fmt(value), unit) for name, value, unit in summary_rows(summary)],
        "spent": spent,
        "skipped": summary.get("skipped_sequences") or [],
        "warnings": list(summary.get("warnings") or []),
        "figures": figures,
    }


def campaign_context(directory: Path) -> dict:
    """Return the template's values for a campaign directory (raises InputError without ellipses)."""
    import matplotlib

    from rtraj_cli.campaign.run import read_campaign
    from rtraj_cli.present.campaign_plots import FIGURES
    from rtraj_cli.present.map_export import no_ellipses_error
    from rtraj_cli.present.plot_axes import STYLE

    samples, statistics = read_campaign(directory)
    statistics = check_campaign(samples, statistics, directory)  # what the page reads, checked
    if not statistics["landing"].get("ellipses"):
        raise no_ellipses_error(directory, statistics)
    config, _ = campaign_config(samples, directory)
    table = []
    for name, stats in statistics["statistics"].items():
        table.append([label_of(name), str(stats["n"]), *(_fmt(stats[k]) for k in ("mean", "std", "min", "p5", "p50", "p95",
                                                                           "max")), unit_of(name)])  # fmt: skip
    ellipses = []
    groups = [("vehicle, landing", statistics["landing"])]
    groups += [(f"{name.replace('stage', 'stage ')}, impact", found)
               for name, found in (statistics.get("impacts") or {}).items()]  # fmt: skip
    for label, found in groups:
        for e in found.get("ellipses") or []:
            cx, cy = e["centre_m"]
            ellipses.append([label, str(e["sigma"]), f"{e['probability']:.1%}", _fmt(e["semi_major_m"]),
                             _fmt(e["semi_minor_m"]), fixed(e["orientation_deg"]), f"{fixed(cx)}, {fixed(cy)}"])  # fmt: skip
    inputs = []
    for path, entry in (statistics.get("inputs") or {}).items():
        distribution = entry.get("distribution")
        if isinstance(distribution, dict):  # {"normal": 2.0} -> "normal 2"
            distribution = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in distribution.items())
        inputs.append([path, str(distribution), _fmt(entry.get("nominal")), _fmt(entry.get("mean")),
                       _fmt(entry.get("std"))])  # fmt: skip
    figures = []
    with matplotlib.rc_context(STYLE):
        for name in CAMPAIGN_FIGURES:
            make, caption = FIGURES[name]
            figures.append({"name": name, "caption": caption, "src": _png(make(samples, statistics))})
    counts = statistics["counts"]
    title = str(config.get("title") or config.get("launch_site", {}).get("name") or directory.name)
    return {
        "kind": "campaign",
        "title": f"{title}: Monte Carlo campaign",
        "essentials": essentials(config),
        "campaign": [("flights", str(statistics["samples"])), ("seed", str(statistics["seed"])),
                     ("ok", str(counts["ok"])), ("invalid", str(counts["invalid"])), ("failed", str(counts["failed"]))],
        "statistics": table,
        "ellipses": ellipses,
        "convention": statistics["landing"].get("convention", ""),
        "inputs": inputs,
        "failures": [[str(f["sample"]), str(f["status"]), str(f["error"])] for f in statistics.get("failures") or []],
        "figures": figures,
        **range_context(statistics),
    }  # fmt: skip


RANGE_LISTED = 100  # the samples against the range the report lists (dispersion.json has them all)


def range_context(statistics: dict) -> dict:
    """Return the report's failure modes and range containment rows (empty where the campaign has none)."""
    modes = statistics.get("failure_modes") or {}
    failure_modes = [[mode, f"{e['probability']:g}", str(e["samples"]), f"{e['share']:.2%}"]
                     for mode, e in (modes.get("modes") or {}).items()]  # fmt: skip
    section = statistics.get("containment") or {}
    containment = []
    for body, entry in (section.get("bodies") or {}).items():
        figures = ([("outside the boundary", entry["outside_boundary"])] if "outside_boundary" in entry else [])
        figures += [(f"in keep-out {zone}", figure) for zone, figure in entry["keep_out"].items()]
        for where, f in figures:
            low, high = f["interval"]
            containment.append([body, where, f"{f['count']} of {f['n']}", _fmt(f["probability"]), f"{low:.3g} - {high:.3g}"])
    against = [[str(p["sample"]), p["body"], p["where"], f"{p['latitude_deg']:.6f}, {p['longitude_deg']:.6f}"]
               for p in (section.get("samples") or [])[:RANGE_LISTED]]  # fmt: skip
    return {"failure_modes": failure_modes, "nominal_samples": (modes.get("nominal") or {}).get("samples"),
            "containment": containment, "against": against, "against_total": section.get("samples_total", 0)}  # fmt: skip


def hazard_context(directory: Path) -> dict | None:
    """Return the Hazard section's values from DIR/hazard.json (`rtraj hazard -o DIR`), None without one."""
    from rtraj_cli.io.result_sets import HAZARD_FILE
    from rtraj_cli.io.results import read_json
    from rtraj_cli.present.hazard_tables import body_rows, body_title, finding_rows

    path = directory / HAZARD_FILE
    if not path.exists():
        return None
    data = read_json(path, dict)
    try:
        bodies = [{"title": body_title(body), "rows": body_rows(body, data["calm_wind"])} for body in data["bodies"]]
        findings = finding_rows(data)
    except (KeyError, TypeError, ValueError) as error:
        raise InputError(f"{path}: not a hazard.json of rtraj hazard ({error.__class__.__name__}: {error})") from None
    setting = data.get("configured") or {}
    return {
        "bodies": bodies, "findings": findings, "notes": [str(note) for note in data.get("notes") or []],
        "warnings": [str(line) for line in data.get("warnings") or []],
        "wind_column": "calm air (no wind configured)" if data["calm_wind"] else "configured wind behind it",
        "setting": f"azimuth {_fmt(setting.get('rail_azimuth_deg'))} deg (heading {_fmt(setting.get('rail_heading_deg'))} "
                   f"deg), inclination searched from 0 to {_fmt(data.get('search_limit_deg'), 4)} deg",
        "source": " ".join([str(data.get("config", "")), *(f"--set {item}" for item in data.get("overrides") or [])]),
    }  # fmt: skip


def report_html(directory: str | Path) -> str:
    """Return the HTML report of a flight or a campaign directory (one self-contained page)."""
    import jinja2

    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"{directory}: not a directory of rtraj results (`rtraj run` or `rtraj montecarlo`)")
    context = campaign_context(directory) if is_campaign(directory) else flight_context(directory)
    environment = jinja2.Environment(
        loader=jinja2.PackageLoader("rtraj_cli.present", "templates"),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    context["hazard"] = hazard_context(directory)
    return environment.get_template(TEMPLATE).render(version=__version__, source=directory.name, **context)
