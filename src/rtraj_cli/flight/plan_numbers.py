"""The numbers of a flight plan that its stages' masses and times make, and where each came from.

`plan_numbers` is the arithmetic of a plan's segment and motor numbers; `build_plan`
(`rtraj_cli.flight.plan`) reads one flight's from it, and a campaign's batch path
(`rtraj_cli.campaign.batch`) a chunk of samples', through the `Number` that the plan
records for each (`Plan.number_sources`).
"""

from __future__ import annotations

from typing import NamedTuple


class Number(NamedTuple):
    """Where a number of the plan comes from: entry `index` of `plan_numbers`'s list `name`."""

    name: str
    index: int


# The segment fields (and the motors', ignition_time and burn_time) that plan_numbers gives.
NUMBER_FIELDS = ("mass", "mass_rate", "mass_time", "end_time", "end_level", "burn_per_impulse",
                 "ignition_time", "burn_time")  # fmt: skip


def plan_numbers(initial_mass, propellant_mass, burn_time, ignition_delay, main_deploy_altitude,
                 impulse=None) -> dict:  # fmt: skip
    """Return the numbers of a plan's segments and motors, by name, each a list per stage.

    The stages' initial and propellant masses [kg], burn times and ignition delays [s] (0
    for the first), and the vehicle's main deployment altitude [m] (None: none). The same
    arithmetic serves one flight (floats) and a campaign's chunk of samples (numpy arrays,
    element by element: the same operations, so the same numbers bit for bit).
    impulse : per stage, the motor's total impulse [N s] where its propellant burns with
    the thrust (`propellant_burn = "thrust"`), None where it burns at the constant rate.
    """
    count = len(initial_mass)
    impulse = [None] * count if impulse is None else impulse
    ignition_times, ignition = [], 0.0
    for k in range(count):
        ignition = ignition + ignition_delay[k]
        ignition_times.append(ignition)
        ignition = ignition + burn_time[k]  # now the burnout
    burnout = [ignition_times[k] + burn_time[k] for k in range(count)]
    dry = [initial_mass[k] - propellant_mass[k] for k in range(count)]
    spent = [dry[k] - initial_mass[k + 1] for k in range(count - 1)]
    # the spent stages below stage k that a failed separation leaves on (vehicle.failures)
    attached = [0.0]
    for k in range(count - 1):
        attached.append(attached[-1] + spent[k])
    return {
        "initial_mass": list(initial_mass),
        # seed eq. 2.3.1; or none, the mass following the impulse
        "mass_rate": [
            -propellant_mass[k] / burn_time[k] if impulse[k] is None else 0.0 for k in range(count)
        ],
        "burn_per_impulse": [
            0.0 if impulse[k] is None else propellant_mass[k] / impulse[k] for k in range(count)
        ],
        "dry_mass": dry,
        # a spent stage flies alone with its dry mass less the stack above it
        "spent_mass": spent,
        # the stack with every stage below still on: no stage separated
        "joined_initial_mass": [initial_mass[0], *(initial_mass[k] + attached[k] for k in range(1, count))],
        "joined_dry_mass": [dry[0], *(dry[k] + attached[k] for k in range(1, count))],
        "ignition_time": ignition_times,
        "burn_time": list(burn_time),
        "burnout_time": burnout,
        # the coast after stage k ends at the next stage's ignition
        "coast_end_time": [burnout[k] + ignition_delay[k + 1] for k in range(count - 1)],
        "main_deploy_altitude": [main_deploy_altitude],
    }


def sequence_names(count: int) -> tuple[list[str], list[str]]:
    """Return the names of the boost and staging-coast sequences, and of the events ending them."""
    if count == 2:  # the seed's names
        return ["boost", "coast (stage 1 attached)", "sustainer"], [
            "stage 1 burnout", "stage 2 ignition", "stage 2 burnout",
        ]  # fmt: skip
    names, events = [], []
    for k in range(1, count + 1):
        names.append("boost" if count == 1 else f"boost {k}")
        events.append(f"stage {k} burnout")
        if k < count:
            names.append(f"coast (stage {k} attached)")
            events.append(f"stage {k + 1} ignition")
    return names, events
