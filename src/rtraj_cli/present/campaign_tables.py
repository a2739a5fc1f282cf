"""The tables ``rtraj montecarlo`` prints at the end: the statistics and the landing ellipses."""

from __future__ import annotations

from rich.table import Table

from rtraj_cli.present.run_tables import fixed

# (summary key, label, unit) of the statistics table printed at the end
PRINTED = (
    ("apogee_m", "apogee (above the site)", "m"),
    ("max_mach", "max Mach", ""),
    ("landing_range_m", "landing range", "m"),
    ("landing_x_m", "landing x", "m"),
    ("landing_y_m", "landing y", "m"),
    ("drogue_descent_rate_m_s", "drogue descent rate", "m/s"),
    ("main_descent_rate_m_s", "main descent rate", "m/s"),
    ("flight_time_s", "flight time", "s"),
)


def _fmt(value) -> str:
    return "-" if value is None else f"{value:.6g}"


def statistics_tables(statistics: dict) -> list[Table]:
    """Return the table of dispersion.json's statistics and, if any, of the landing ellipses."""
    counts = statistics["counts"]
    table = Table(
        title=f"Dispersion: {counts['ok']} of {statistics['samples']} flights", title_justify="left"
    )
    for name in ("quantity", "mean", "std", "p5", "p50", "p95", "unit"):
        table.add_column(name, justify="left" if name in ("quantity", "unit") else "right")
    for key, label, unit in PRINTED:
        s = statistics["statistics"][key]
        table.add_row(label, *(_fmt(s[k]) for k in ("mean", "std", "p5", "p50", "p95")), unit)
    tables = [table]
    bodies = [("vehicle", statistics["landing"]),
              *((name, impacts) for name, impacts in statistics.get("impacts", {}).items())]  # fmt: skip
    bodies = [(name, landing) for name, landing in bodies if landing.get("ellipses")]
    if bodies:
        landing = Table(title="Landing ellipses (the vehicle's, and each spent stage's impact)", title_justify="left")
        for name in ("body", "sigma", "contains", "semi-major [m]", "semi-minor [m]", "orientation [deg]",
                     "centre x [m]", "centre y [m]"):  # fmt: skip
            landing.add_column(name, justify="left" if name == "body" else "right")
        for name, body in bodies:
            x, y = body["centre_m"]
            for e in body["ellipses"]:
                landing.add_row(
                    name if e is body["ellipses"][0] else "", str(e["sigma"]), f"{e['probability']:.1%}",
                    _fmt(e["semi_major_m"]), _fmt(e["semi_minor_m"]), fixed(e["orientation_deg"]),
                    fixed(x), fixed(y),
                )  # fmt: skip
        landing.caption = "orientation: of the major axis from +x toward +y"
        tables.append(landing)
    if "failure_modes" in statistics:
        tables.append(failure_table(statistics["failure_modes"]))
    if "containment" in statistics:
        tables.append(containment_table(statistics["containment"]))
    return tables


def failure_table(section: dict) -> Table:
    """Return the table of the failure modes drawn: probability, samples, share."""
    table = Table(title=f"Failure modes ({section['nominal']['samples']} samples flew none)", title_justify="left")
    for name in ("mode", "probability", "samples", "share"):
        table.add_column(name, justify="left" if name == "mode" else "right")
    for mode, entry in section["modes"].items():
        table.add_row(mode, f"{entry['probability']:g}", str(entry["samples"]), f"{entry['share']:.2%}")
    table.caption = "statistics and ellipses above: every sample; dispersion.json has the nominal samples' too"
    return table


def containment_table(section: dict) -> Table:
    """Return the table of the landing points against the range: count, probability, 95 % interval."""
    table = Table(title="Range containment (landing points against the [range] areas)", title_justify="left")
    for name in ("body", "where", "count", "probability", "95 % interval"):
        table.add_column(name, justify="left" if name in ("body", "where") else "right")
    for body, entry in section["bodies"].items():
        rows = ([("outside the boundary", entry["outside_boundary"])] if "outside_boundary" in entry else [])
        rows += [(f"in keep-out {zone}", figure) for zone, figure in entry["keep_out"].items()]
        for k, (where, figure) in enumerate(rows):
            low, high = figure["interval"]
            table.add_row(body if k == 0 else "", where, f"{figure['count']} of {figure['n']}",
                          _fmt(figure["probability"]), f"{low:.3g} - {high:.3g}")  # fmt: skip
    table.caption = f"{section['samples_total']} landing points count against the range (listed in dispersion.json)"
    return table
