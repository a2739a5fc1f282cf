"""The flight plan: the sequences of a flight described once, as data, from the model.

This is the one place where the flight's sequences are listed. A plan is a main line of
segments (the vehicle from the rail to touchdown) plus branches, one per body that
leaves the vehicle and flies on by itself; the chain driver (`rtraj_cli.flight.driver`)
walks it with either segment engine. A segment says its sequence number, which body
flies, which aerodynamic configuration and which motor (if any), its mass law, the
canopies open and the ones it deploys, whether it is on the rail, and the event that
ends it (`rtraj_cli.flight.events`).

The numbers the engines read are numpy structured arrays (the compiled engine reads them
as they are); the names and the roles the summary needs (which segment ends at which
burnout, which ones make up a stage's delta-v) are Python values beside them. The tables
the segments index are filled in `rtraj_cli.flight.plan_tables`; the numbers the stages'
masses and times make, in `rtraj_cli.flight.plan_numbers`.

For two stages the sequences are the seed's seven (spec notes §1):

====  ==========================  =========  =======  ==========================
 seq  name                        configur.  motor    ended by
====  ==========================  =========  =======  ==========================
   1  rail                        stage 1    stage 1  rail exit
   2  boost                       stage 1    stage 1  stage 1 burnout (time)
   3  coast (stage 1 attached)    stage 1    -        stage 2 ignition (time)
   4  sustainer                   stage 2    stage 2  stage 2 burnout (time)
   5  coast to apogee             stage 2    -        apogee
   6  drogue descent              stage 2    -        main deployment altitude
   7  main descent                stage 2    -        touchdown
====  ==========================  =========  =======  ==========================

For n stages the scheme is the same: rail 1, boost k at 2k, the coast after it (stage k
attached) at 2k + 1 for k < n, then coast to apogee 2n + 1, drogue 2n + 2, main 2n + 3. A
failure mode (vehicle.failures) leaves out what does not happen: a canopy, a stage's boost.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from rtraj_cli.flight.events import ALTITUDE, APOGEE, RAIL_EXIT, TIME, TOUCHDOWN
from rtraj_cli.flight.plan_numbers import NUMBER_FIELDS, Number, plan_numbers, sequence_names
from rtraj_cli.flight.plan_tables import PlanTables
from rtraj_cli.physics.stochastic import StochasticFactors
from rtraj_cli.physics.terrain import NO_TERRAIN, Terrain
from rtraj_cli.physics.weather import AtmosphereParameters, WindParameters
from rtraj_cli.vehicle.curves import DragCurve
from rtraj_cli.vehicle.model import FlightModel

SEGMENT = np.dtype(
    [
        ("number", np.int64),  # sequence number, the seq column of the results
        ("body", np.int64),  # 0: the vehicle; k: spent stage k
        ("configuration", np.int64),  # the aerodynamic configuration flying, into CONFIGURATION rows
        ("motor", np.int64),  # the motor firing, into MOTOR rows; -1 while coasting
        ("mass", np.float64),  # [kg] at mass_time
        ("mass_rate", np.float64),  # dm/dt [kg/s]
        ("mass_time", np.float64),  # [s]
        ("on_rail", np.bool_),
        ("end", np.int64),  # the event kind that ends it
        ("end_time", np.float64),  # [s]: TIME's end, or the burnout a RAIL_EXIT must precede
        ("end_level", np.float64),  # [m] of an ALTITUDE end
        ("touchdown_ends", np.bool_),  # a landing ends it early (free flight)
        ("watch_apogee", np.bool_),  # an apogee during it is recorded (powered and staging)
        ("open_canopies", np.int64),  # bit c set: canopy c is open during it
        ("deploys", np.int64),  # bit c set: canopy c deploys at its start
        ("burn_per_impulse", np.float64),  # [kg/(N s)]: propellant burned with the thrust; 0: linear
        ("attitude", np.bool_),  # the body axis and rate move (rtraj_cli.physics.attitude)
    ]
)
LINE = np.dtype(
    [
        ("body", np.int64),
        ("first", np.int64),  # its first segment
        ("count", np.int64),  # its number of segments
        ("origin", np.int64),  # the main-line segment at whose start it leaves; -1: the main line
    ]
)
CONFIGURATION = np.dtype(
    [
        ("reference_area", np.float64),  # A [m^2] of the drag
        ("length", np.float64),  # [m]
        ("drag_curve", np.int64),
        ("drag_curve_power_on", np.int64),  # flown while a motor fires: drag_curve if none given
        # the attitude model's aerodynamics (curves against Mach; -1: none, the point mass)
        ("cn_alpha_curve", np.int64),  # [1/rad]
        ("center_of_pressure_curve", np.int64),  # [m from the nose tip]
        ("slope_moment_curve", np.int64),  # sum CN_alpha,i x_i [m]
        ("slope_square_curve", np.int64),  # sum CN_alpha,i x_i^2 [m^2]
        ("aero_area", np.float64),  # pi/4 d^2 [m^2]
        ("aero_diameter", np.float64),  # d [m]
        ("center_of_mass_loaded", np.float64),  # [m from the nose tip]
        ("center_of_mass_dry", np.float64),
        ("inertia_loaded", np.float64),  # pitch, about the centre of mass [kg m^2]
        ("inertia_dry", np.float64),
        ("nozzle", np.float64),  # [m from the nose tip]
    ]
)
# the CONFIGURATION fields of the force law's BodyAerodynamics, in its order
AERODYNAMICS = list(CONFIGURATION.names[4:])
MOTOR = np.dtype(
    [("thrust_curve", np.int64), ("ignition_time", np.float64), ("burn_time", np.float64)]
)
CANOPY = np.dtype(
    [("area", np.float64), ("cd", np.float64), ("inflation_time", np.float64), ("lag", np.float64)]
)


LIFTOFF_NUDGE = 1e-9
"""[s] The reference engine starts the rail segment this long after the located liftoff,
where thrust exceeds the along-rail weight by a margin that round-off cannot undo; the
compiled engine starts at the located root (each as before the flight plan: moving either
would move its flights by up to 1e-4 relative, through the solvers' first step). Should
round-off leave the vehicle short of the weight there, it stalls at once and the driver
lifts it off again a moment later."""


class FlightConstants(NamedTuple):
    """The numbers of a flight that no segment changes, SI units."""

    elevation: float  # h [m]
    radius: float  # R [m]
    sea_level_gravity: float  # g_phi [m/s^2]
    temperature_offset: float  # delT [K]
    ground_density: float  # rho0 [kg/m^3]
    rail_length: float  # Ltower [m]
    rail_x: float  # the rail's unit axis u []
    rail_y: float
    rail_z: float
    x0: float  # the initial position, eq. 2.3.11 [m]
    y0: float
    z0: float
    initial_speed: float  # veps [m/s]
    liftoff_nudge: float  # [s] after the located liftoff that the vehicle starts moving
    seed_drag: bool
    stochastic: bool
    horizon: float  # the longest an event-ended segment may last [s]
    relative_tolerance: float
    absolute_tolerance: float
    max_step: float  # [s]
    refine: int  # output points per solver step
    state_size: int  # 6 (position, velocity); 12 with the attitude model (axis, angular rate)


class FlightInputs(NamedTuple):
    """Everything the chain driver reads: the plan's arrays, the constants, curves and noise."""

    constants: FlightConstants
    segments: np.ndarray  # SEGMENT rows, the main line then each branch
    lines: np.ndarray  # LINE rows, the main line first
    configurations: np.ndarray  # CONFIGURATION rows
    motors: np.ndarray  # MOTOR rows
    canopies: np.ndarray  # CANOPY rows
    curves: object  # every curve the flight reads, by index (Pchip objects or compiled arrays)
    factors: object  # the stochastic factors, or None (their compiled form on that engine)
    wind: WindParameters  # the wind against altitude (tuples, or arrays on the compiled engine)
    atmosphere: AtmosphereParameters  # a measured atmosphere; no levels: the standard one
    terrain: Terrain  # the ground's heights in the frame; NO_TERRAIN: the site's level


@dataclass(frozen=True)
class Body:
    """A spent stage flying alone: the line of the plan after the main line with its number."""

    name: str  # the stage's name, stage1 ...
    line: int
    mass: float  # [kg] its dry mass: initial_mass - propellant_mass - the stack above
    drag_source: str  # the drag curve it flies
    spent_drag_given: bool  # that is its spent_drag_curve (else its drag_curve)


@dataclass(frozen=True)
class Plan:
    """A flight's plan: the driver's inputs and what the summary needs to word its results."""

    inputs: FlightInputs
    names: tuple[str, ...]  # each segment's name
    event_names: tuple[str, ...]  # the name of the event that ends each segment
    stage_names: tuple[str, ...]
    canopy_names: tuple[str, ...]
    drag_curves: tuple[DragCurve, ...]  # each configuration's, for the Mach-range warnings
    rail: int  # the rail segment
    burnouts: tuple[int, ...]  # per stage, the segment that ends at its burnout
    delta_v: tuple[tuple[str, tuple[int, ...]], ...]  # summary key, the segments of that delta-v
    ideal_delta_v: tuple[tuple[str, tuple[int, ...]], ...]
    drogue_descent: int  # the vehicle's segment under the drogue alone, -1 if none
    main_descent: int  # the vehicle's segment under the main, -1 if none
    bodies: tuple[Body, ...] = ()  # the spent stages, by line 1, 2, ...
    wind_top: float | None = None  # [m] above the site where the wind profile ends (held above)
    air_top: float | None = None  # [m] above the site where the measured atmosphere ends
    weather_source: str = ""  # the wind's file or model, for messages
    canopy_bodies: tuple[int, ...] = ()  # each canopy's body: 0, the vehicle's [recovery]; k, spent stage k
    # per NUMBER_FIELDS name, each segment's (or motor's) Number, None for a constant: where
    # a campaign's batch path sets each sample's numbers (rtraj_cli.campaign.batch)
    number_sources: dict = dataclasses.field(default_factory=dict)
    failures: tuple[str, ...] = ()  # the failure modes flown (rtraj_cli.vehicle.failures)
    terrain_source: str = ""  # the [launch_site] terrain file, for messages; "": none

    @property
    def segments(self) -> np.ndarray:
        return self.inputs.segments

    @property
    def lines(self) -> np.ndarray:
        return self.inputs.lines

    @functools.cached_property
    def columns(self) -> dict[str, list]:
        """Return the segments' fields as Python lists (for the summary, read once)."""
        return {name: self.inputs.segments[name].tolist() for name in SEGMENT.names}

    @functools.cached_property
    def line_ranges(self) -> tuple[range, ...]:
        """Return each line's segment indices."""
        return tuple(
            range(first, first + count)
            for first, count in zip(self.inputs.lines["first"].tolist(), self.inputs.lines["count"].tolist())
        )

    def line_segments(self, line: int) -> range:
        """Return the indices of a line's segments."""
        return self.line_ranges[line]


def stochastic_factors(model: FlightModel) -> StochasticFactors | None:
    """Return the model's stochastic factors, or None where the force is off or zero."""
    if not (model.stochastic_enabled and (model.stochastic_bound or model.stochastic_max_bound)):
        return None
    return StochasticFactors(
        model.stochastic_bound,
        model.stochastic_max_bound,
        model.stochastic_random_bound,
        model.stochastic_seed,
        model.stochastic_interval,
    )


class _Draft:
    """A plan's segments being listed: their rows, names and ending events, the tables they
    index, and where each of their numbers came from (a Number of `numbers`, or None)."""

    def __init__(self, numbers: dict, tables: PlanTables):
        self.numbers, self.tables = numbers, tables
        self.rows, self.names, self.event_names = [], [], []
        self.sources = {name: [] for name in NUMBER_FIELDS}

    def number(self, source, field: str):
        """Return a number of the plan: a Number of `numbers`, or a constant; record which."""
        self.sources[field].append(source if isinstance(source, Number) else None)
        return self.numbers[source.name][source.index] if isinstance(source, Number) else source

    def segment(self, name, event, configuration, motor, mass, rate, mass_time, end,
                end_time=math.inf, level=0.0, on_rail=False, watch=False, open_=0, deploys=0,
                body=0) -> int:  # fmt: skip
        """Add a segment (its numbers Numbers or constants); return its index."""
        number, rows = self.number, self.rows
        burn = Number("burn_per_impulse", motor) if motor >= 0 else 0.0
        cn_alpha = self.tables.cn_alpha_curves[configuration]
        moving = cn_alpha >= 0 and not on_rail and not open_ and body == 0
        rows.append(
            (len(rows) + 1, body, configuration, motor, number(mass, "mass"),
             number(rate, "mass_rate"), number(mass_time, "mass_time"), on_rail, end,
             number(end_time, "end_time"), number(level, "end_level"), not on_rail, watch, open_,
             deploys, number(burn, "burn_per_impulse"), moving)
        )  # fmt: skip
        self.names.append(name)
        self.event_names.append(event)
        return len(rows) - 1

    def descent(self, body, suffix, configuration, mass, mass_time, recovery,
                level) -> tuple[int, int]:  # fmt: skip
        """Add a body's coast to apogee and its descent; return its drogue and main segments.

        level : its main deployment altitude, a Number or a constant."""
        fall = functools.partial(self.segment, configuration=configuration, motor=-1, mass=mass,
                                 rate=0.0, mass_time=mass_time, body=body)  # fmt: skip
        fall(f"coast to apogee{suffix}", "apogee", end=APOGEE)
        drogue = main = 0
        if recovery is not None:
            drogue, main = self.tables.canopy(recovery.drogue, body), self.tables.canopy(recovery.main, body)
        if not drogue and not main:
            fall(f"ballistic descent{suffix}", "touchdown", end=TOUCHDOWN)
            return -1, -1
        under_drogue = -1
        if drogue and not main:
            under_drogue = fall(f"drogue descent{suffix}", "touchdown", end=TOUCHDOWN,
                                open_=drogue, deploys=drogue)  # fmt: skip
            return under_drogue, -1
        if drogue:
            under_drogue = fall(f"drogue descent{suffix}", "main deployment", end=ALTITUDE,
                                level=level, open_=drogue, deploys=drogue)  # fmt: skip
        elif recovery.main_deploy_altitude is not None:  # a main alone, after a ballistic fall
            fall(f"ballistic descent{suffix}", "main deployment", end=ALTITUDE, level=level)
        under_main = fall(f"main descent{suffix}", "touchdown", end=TOUCHDOWN,
                          open_=drogue | main, deploys=main)  # fmt: skip
        return under_drogue, under_main


def _constants(model: FlightModel, stochastic: bool, attitude: bool) -> FlightConstants:
    """Return a model's flight constants (with the attitude model: a state of 12)."""
    site = model.site
    ux, uy, uz = model.rail_axis
    x0, y0, z0 = model.initial_position
    return FlightConstants(
        site.elevation, site.radius, site.sea_level_gravity, site.temperature_offset,
        site.ground_density, site.rail_length, ux, uy, uz, x0, y0, z0, model.initial_speed,
        LIFTOFF_NUDGE, model.drag_model == "seed", stochastic, model.max_sequence_time,
        model.relative_tolerance, model.absolute_tolerance, model.max_step, model.refine,
        12 if attitude else 6,
    )  # fmt: skip


def _powered(draft: _Draft, stages, model: FlightModel, rail: int):
    """Add the powered flight's segments after the rail: each stage's boost and the coast after
    it; return the burnout segments (-1: a stage that does not fire), the delta-v and ideal
    delta-v groups, the count of stages that fire and the mass numbers' prefix ("joined_": the
    stages stay together)."""
    count = len(stages)
    powered_names, powered_events = sequence_names(count)
    # the stages that fire: all, or those below the first that does not ignite (vehicle.failures);
    # with a failed separation the stack flies as one body, the bottom stage's configuration
    fired = count if model.unlit_stage < 0 else model.unlit_stage
    joined = "" if model.separates else "joined_"
    burnouts, delta_v, ideal = [], [], []
    for k in range(count):
        configuration = 0 if joined else k
        if k >= fired:  # it does not fire: no burnout, no delta-v
            burnouts.append(-1)
            delta_v.append((stages[k].name, ()))
            ideal.append((stages[k].name, ()))
            if k + 1 < count:
                delta_v.append((f"coast{k + 1}", ()))
            continue
        boost = draft.segment(powered_names.pop(0), powered_events.pop(0), configuration, k,
                              Number(f"{joined}initial_mass", k), Number("mass_rate", k),
                              Number("ignition_time", k), TIME, end_time=Number("burnout_time", k),
                              watch=True)  # fmt: skip
        burnouts.append(boost)
        powered = (rail, boost) if k == 0 else (boost,)
        delta_v.append((stages[k].name, powered))
        ideal.append((stages[k].name, powered))
        if k + 1 < count:
            ending = powered_events.pop(0) + (" time (no ignition)" if k + 1 == fired else "")
            coast = draft.segment(powered_names.pop(0), ending, configuration, -1,
                                  Number(f"{joined}dry_mass", k), 0.0, Number("burnout_time", k), TIME,
                                  end_time=Number("coast_end_time", k), watch=True)  # fmt: skip
            delta_v.append(("staging_delay" if count == 2 else f"coast{k + 1}", (coast,)))
    return burnouts, delta_v, ideal, fired, joined


def build_plan(model: FlightModel) -> Plan:
    """Return the plan of a model's flight: the main line numbered as above, then each spent
    stage's line (its sequences numbered on from the main line's)."""
    stages = model.stages
    count = len(stages)
    attitude = model.attitude_model != "point_mass" and any(
        stage.aerodynamics is not None for stage in stages
    )
    numbers = plan_numbers(
        [stage.initial_mass for stage in stages], [stage.propellant_mass for stage in stages],
        [stage.burn_time for stage in stages], [stage.ignition_delay for stage in stages],
        model.recovery.main_deploy_altitude,
        [stage.thrust.pchip.integrals[-1] if stage.propellant_burn == "thrust" else None
         for stage in stages],
    )  # fmt: skip
    tables = PlanTables(attitude)
    for stage in stages:
        tables.configuration(stage)
    draft = _Draft(numbers, tables)
    for k, stage in enumerate(stages):
        tables.motor(stage, draft.number(Number("ignition_time", k), "ignition_time"),
                     draft.number(Number("burn_time", k), "burn_time"))

    rail = draft.segment("rail", "rail exit", 0, 0, Number("initial_mass", 0),
                         Number("mass_rate", 0), 0.0, RAIL_EXIT, end_time=Number("burnout_time", 0),
                         on_rail=True)  # fmt: skip
    burnouts, delta_v, ideal, fired, joined = _powered(draft, stages, model, rail)
    descent_start = len(draft.rows)  # where a stage below an unlit one leaves
    if fired < count:  # the unlit stack coasts on from the ignition that did not happen
        descent_numbers = (Number(f"{joined}initial_mass", fired), Number("ignition_time", fired))
    else:
        descent_numbers = (Number(f"{joined}dry_mass", count - 1), Number("burnout_time", count - 1))
    drogue_descent, main_descent = draft.descent(
        0, "", 0 if joined else min(fired, count - 1), *descent_numbers,
        model.recovery, Number("main_deploy_altitude", 0),
    )  # fmt: skip
    lines = [(0, 0, len(draft.rows), -1)]

    # each spent stage leaves at the next stage's ignition with its dry mass, and flies alone
    bodies = []
    for k, stage in enumerate(stages[: min(fired, count - 1)] if not joined else ()):
        # the next stage's boost: the body leaves at its start (or at the descent's, unlit)
        separation = burnouts[k + 1] if k + 1 < fired else descent_start
        configuration = tables.spent_configuration(stage)
        first_segment = len(draft.rows)
        recovery = stage.spent_recovery
        draft.descent(k + 1, f" (stage {k + 1})", configuration, Number("spent_mass", k),
                      Number("ignition_time", k + 1), recovery,
                      recovery.main_deploy_altitude if recovery is not None else None)  # fmt: skip
        lines.append((k + 1, first_segment, len(draft.rows) - first_segment, separation))
        bodies.append(Body(stage.name, k + 1, numbers["spent_mass"][k], stage.spent_drag.source,
                           stage.spent_drag_given))  # fmt: skip

    factors = stochastic_factors(model)
    inputs = FlightInputs(
        constants=_constants(model, factors is not None, attitude),
        segments=np.array(draft.rows, dtype=SEGMENT),
        lines=np.array(lines, dtype=LINE),
        configurations=np.array(tables.configurations, dtype=CONFIGURATION),
        motors=np.array(tables.motors, dtype=MOTOR),
        canopies=np.array(tables.canopies, dtype=CANOPY),
        curves=tuple(tables.curves),
        factors=factors,
        wind=model.weather.wind,
        atmosphere=model.weather.atmosphere,
        terrain=NO_TERRAIN if model.terrain is None else model.terrain,
    )
    levels = model.weather.atmosphere.table[:, 0]
    return Plan(
        inputs=inputs,
        names=tuple(draft.names),
        event_names=tuple(draft.event_names),
        stage_names=tuple(stage.name for stage in stages),
        canopy_names=tuple(tables.canopy_names),
        canopy_bodies=tuple(tables.canopy_bodies),
        drag_curves=tuple(tables.drag_curves),
        rail=rail,
        burnouts=tuple(burnouts),
        delta_v=tuple(delta_v),
        ideal_delta_v=tuple(ideal),
        drogue_descent=drogue_descent,
        main_descent=main_descent,
        bodies=tuple(bodies),
        wind_top=model.weather.top,
        air_top=float(levels[-1]) - model.site.elevation if len(levels) else None,
        weather_source=model.weather.source,
        number_sources={name: tuple(values) for name, values in draft.sources.items()},
        failures=model.failures,
        terrain_source=model.terrain_source,
    )
