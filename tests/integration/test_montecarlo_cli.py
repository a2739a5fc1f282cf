"""`rtraj montecarlo`: its files, reproducibility whatever the workers, faults survived.

Campaigns here are small (N <= 16) and, where the stochastic force is on, use a 1 s noise
interval so that a flight takes about 0.3 s.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from rtraj_cli.campaign.samples import BODY_COLUMNS, RESULT_COLUMNS, flatten_summary
from rtraj_cli.campaign.store import samples_schema
from rtraj_cli.cli.app import app
from rtraj_cli.cli.montecarlo import register
from rtraj_cli.flight.simulate import simulate
from rtraj_cli.io.model_inputs import load_model
from rtraj_cli.io.results import is_campaign
from rtraj_cli.present.campaign_plots import FIGURES, landing_figure, write_campaign_plots
from rtraj_cli.vehicle.config_files import validate_config
from tests.conftest import spaceport_raw, write_config

register(app)  # until cli.py wires it; register() adds the command once
runner = CliRunner()
# `rtraj` with the montecarlo command, for the tests that signal or kill the process
# The console script's own entry (cli/start.py): its SIGINT handler notes an interrupt that
# code swallows (a finalizer, a callback: rtraj_cli.interrupts), as a user's Ctrl-C meets
# it. Run through app() alone, Python's default handler lost such an interrupt now and then
# on a busy machine, and the campaign ran to its end (exit 0).
MAIN = "from rtraj_cli.cli.start import main; main()"
DISPERSION = {
    "stage1.thrust_scale": {"normal": 0.02},
    "stage2.thrust_scale": {"normal": 0.02},
    "stage1.drag_scale": {"normal": 0.05},
    "stage2.initial_mass_kg": {"normal": 0.5},
    "launch_site.ground_temperature_K": {"uniform": [290, 300]},
    "initial_conditions.rail_inclination_deg": {"normal": 0.5},
    "initial_conditions.rail_azimuth_deg": {"normal": 2.0},
    "staging.delay_s": {"normal": 0.2},
    "recovery.main_deploy_altitude_m": {"normal": 20},
}
STOCHASTIC = {"enabled": True, "bound": 0.02, "interval_s": 1.0}
N_STOCHASTIC = 8
N = 16


# Campaigns here fly on the reference solver: its ~0.1 s flights leave time to interrupt
# a campaign half-way. The compiled path has tests of its own at the end of this file.
SOLVER = ("--solver", "reference")


def invoke(*args):
    extra = SOLVER if args[0] == "montecarlo" and "--solver" not in args else ()
    return runner.invoke(app, [str(a) for a in (*args, *extra)])


def campaign_config(
    directory: Path, stochastic: bool, dispersion: dict | None = None, name="campaign.toml"
) -> Path:
    raw = spaceport_raw()
    raw["dispersion"] = DISPERSION if dispersion is None else dispersion
    if stochastic:
        raw["stochastics"] = dict(STOCHASTIC)
    return write_config(directory, raw, name)


@pytest.fixture(scope="module")
def stochastic_campaign(tmp_path_factory):
    """A campaign with dispersed inputs and the stochastic force, flown in this process."""
    directory = tmp_path_factory.mktemp("stochastic")
    config = campaign_config(directory, stochastic=True)
    out = directory / "w1"
    result = invoke(
        "montecarlo", config, "-n", N_STOCHASTIC, "--seed", 11, "--workers", 1, "-o", out
    )
    assert result.exit_code == 0, result.output
    return config, out, result


@pytest.fixture(scope="module")
def dispersed_campaign(tmp_path_factory):
    """A campaign with dispersed inputs only (faster flights), the reference of the fault tests."""
    directory = tmp_path_factory.mktemp("dispersed")
    config = campaign_config(directory, stochastic=False)
    out = directory / "reference"
    result = invoke("montecarlo", config, "-n", N, "--seed", 3, "--workers", 1, "-o", out, "-q")
    assert result.exit_code == 0, result.output
    return config, out


def same_files(a: Path, b: Path) -> None:
    for name in ("samples.parquet", "dispersion.json"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def test_the_campaign_writes_samples_and_dispersion_and_no_parts(stochastic_campaign):
    _, out, result = stochastic_campaign
    assert sorted(p.name for p in out.iterdir()) == ["dispersion.json", "samples.parquet"]
    table = pq.read_table(out / "samples.parquet")
    columns = (*RESULT_COLUMNS, *(f"stage1_{key}" for key in BODY_COLUMNS))  # and the spent booster's
    assert table.schema.equals(samples_schema(sorted(DISPERSION), columns), check_metadata=False)
    assert table.column("sample").to_pylist() == list(range(N_STOCHASTIC))
    assert set(table.column("status").to_pylist()) == {"ok"}
    seeds = table.column("stochastic_seed").to_pylist()
    assert len(set(seeds)) == N_STOCHASTIC
    metadata = table.schema.metadata
    assert metadata[b"seed"] == b"11" and metadata[b"samples"] == str(N_STOCHASTIC).encode()
    resolved = tomllib.loads(metadata[b"config"].decode())
    assert resolved["dispersion"]["stage1.thrust_scale"] == {"normal": 0.02}
    # the progress bar with its ETA, then the statistics
    assert f"{N_STOCHASTIC}/{N_STOCHASTIC}" in result.stderr and "ETA" in result.stderr
    assert "Landing ellipses" in result.stdout and "flights/s" in result.stdout


def test_dispersion_json_holds_the_statistics_and_the_ellipses(stochastic_campaign):
    _, out, _ = stochastic_campaign
    stats = json.loads((out / "dispersion.json").read_text())
    assert stats["samples"] == N_STOCHASTIC and stats["counts"] == {
        "ok": N_STOCHASTIC,
        "invalid": 0,
        "failed": 0,
    }
    table = pq.read_table(out / "samples.parquet")
    for name in ("apogee_m", "landing_x_m", "landing_y_m", "landing_range_m", "max_mach",
                 "drogue_descent_rate_m_s", "main_descent_rate_m_s"):  # fmt: skip
        values = np.array(table.column(name).to_pylist())
        s = stats["statistics"][name]
        assert s["n"] == N_STOCHASTIC
        assert s["mean"] == pytest.approx(values.mean(), rel=1e-12)
        assert s["std"] == pytest.approx(values.std(ddof=1), rel=1e-12)
        assert s["p5"] <= s["p50"] <= s["p95"]
    landing = stats["landing"]
    assert [e["sigma"] for e in landing["ellipses"]] == [1, 2, 3]
    assert landing["ellipses"][2]["semi_major_m"] == pytest.approx(
        3 * landing["ellipses"][0]["semi_major_m"]
    )
    assert landing["ellipses"][1]["probability"] == pytest.approx(1 - np.exp(-2))
    assert "1 - exp(-k^2/2)" in landing["convention"]
    assert stats["inputs"]["stage1.thrust_scale"]["distribution"] == {"normal": 0.02}
    assert stats["inputs"]["stage1.thrust_scale"]["nominal"] == 1.0


@pytest.mark.slow  # some 10 s: the slow tier (README, "Run the tests"), CI runs it
def test_two_workers_give_the_same_files_as_one(stochastic_campaign, tmp_path):
    config, reference, _ = stochastic_campaign
    result = invoke(
        "montecarlo", config, "-n", N_STOCHASTIC, "--seed", 11, "--workers", 2, "-o", tmp_path, "-q"
    )
    assert result.exit_code == 0, result.output
    same_files(tmp_path, reference)


def test_another_seed_gives_another_campaign(stochastic_campaign, tmp_path):
    config, reference, _ = stochastic_campaign
    result = invoke(
        "montecarlo", config, "-n", 2, "--seed", 12, "--workers", 1, "-o", tmp_path, "-q"
    )
    assert result.exit_code == 0, result.output
    ours = pq.read_table(tmp_path / "samples.parquet").column("apogee_m").to_pylist()
    theirs = pq.read_table(reference / "samples.parquet").column("apogee_m").to_pylist()[:2]
    assert ours[0] != theirs[0] and ours[1] != theirs[1]


def test_a_sample_is_reproduced_on_its_own_by_rtraj_run(stochastic_campaign):
    config, out, _ = stochastic_campaign
    row = pq.read_table(out / "samples.parquet").to_pylist()[5]
    settings = [item for path in DISPERSION for item in ("--set", f"{path}={row[path]!r}")]
    # the campaign's solver path (compiled where numba is installed), as its manifest says
    solver = json.loads(pq.read_schema(out / "samples.parquet").metadata[b"campaign"])["solver"]
    result = invoke(
        "run",
        config,
        "-o",
        out.parent / "sample5",
        "--json",
        "--seed",
        row["stochastic_seed"],
        "--solver",
        solver,
        *settings,
    )
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    flat = flatten_summary(summary)
    for name in RESULT_COLUMNS:
        assert flat[name] == row[name], name


def test_flatten_summary_keeps_every_scalar_of_summary_json():
    summary = simulate(load_model(validate_config(spaceport_raw()))).summary
    row = flatten_summary(summary)
    assert row["burnout_altitude_m_1"] == summary["burnout_altitude_m"][0]
    assert row["burnout_altitude_m_2"] == summary["burnout_altitude_m"][1]
    assert row["delta_v_m_s_staging_delay"] == summary["delta_v_m_s"]["staging_delay"]
    assert row["solver_steps"] == summary["solver"]["steps"]
    # every scalar is there; the terrain's height at impact only with a [launch_site] terrain
    assert all(row[name] is not None for name in RESULT_COLUMNS if not name.endswith("_terrain_m"))
    assert row["landing_terrain_m"] is None
    booster = summary["bodies"][0]
    assert all(row[f"stage1_{key}"] == booster[key] for key in BODY_COLUMNS)


def test_failed_and_invalid_samples_are_recorded_and_the_campaign_goes_on(tmp_path):
    config = campaign_config(
        tmp_path,
        stochastic=False,
        dispersion={
            "stage1.thrust_scale": {"uniform": [0.02, 0.35]},
            "initial_conditions.rail_inclination_deg": {"uniform": [-2.0, 3.0]},
        },
    )
    out = tmp_path / "out"
    result = invoke("montecarlo", config, "-n", 10, "--seed", 3, "--workers", 1, "-o", out)
    assert result.exit_code == 0, result.output
    table = pq.read_table(out / "samples.parquet").to_pylist()
    statuses = {row["status"] for row in table}
    assert statuses == {"ok", "invalid", "failed"}, statuses
    for row in table:
        if row["status"] == "invalid":
            assert row["initial_conditions.rail_inclination_deg"] < 0
            assert "rail_inclination_deg" in row["error"] and row["apogee_m"] is None
        elif row["status"] == "failed":
            assert row["error"].startswith("sequence 1 (rail)") and row["apogee_m"] is None
        else:
            assert row["error"] is None and row["apogee_m"] > 0
    stats = json.loads((out / "dispersion.json").read_text())
    assert sum(stats["counts"].values()) == 10
    assert len(stats["failures"]) == stats["counts"]["invalid"] + stats["counts"]["failed"]
    assert stats["statistics"]["apogee_m"]["n"] == stats["counts"]["ok"]
    assert "samples failed" in result.stderr


def test_a_campaign_where_no_flight_flies_exits_1(tmp_path):
    config = campaign_config(tmp_path, False, {"stage1.thrust_scale": {"uniform": [0.01, 0.02]}})
    result = invoke("montecarlo", config, "-n", 2, "--workers", 1, "-o", tmp_path / "out", "-q")
    assert result.exit_code == 1
    assert "no sample of the campaign could be flown" in result.stderr
    assert "never leaves the rail" in result.stderr
    assert (tmp_path / "out" / "samples.parquet").exists()


def test_a_flight_over_the_computing_time_limit_is_recorded_as_failed(tmp_path):
    config = campaign_config(tmp_path, stochastic=False)
    out = tmp_path / "out"
    result = invoke(
        "montecarlo", config, "-n", 2, "--workers", 1, "-o", out, "--flight-timeout", 1e-4, "-q"
    )
    assert result.exit_code == 1, result.output
    assert "stopped after 0.0001 s of computing time" in result.stderr
    assert pq.read_table(out / "samples.parquet").column("status").to_pylist() == [
        "failed",
        "failed",
    ]


def test_trajectories_are_a_partitioned_parquet_dataset(tmp_path):
    config = campaign_config(tmp_path, stochastic=False)
    out = tmp_path / "out"
    result = invoke(
        "montecarlo", config, "-n", 3, "--workers", 1, "-o", out, "--trajectories", "-q"
    )
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (out / "trajectories").iterdir()) == [
        "sample=0",
        "sample=1",
        "sample=2",
    ]
    dataset = pq.read_table(out / "trajectories", partitioning="hive")
    samples = pq.read_table(out / "samples.parquet")
    for index in range(3):
        rows = dataset.filter(dataset.column("sample").to_numpy() == index)
        assert max(rows.column("z").to_pylist()) == samples.column("apogee_m")[index].as_py()
    assert (
        pq.read_schema(out / "trajectories" / "sample=0" / "trajectory.parquet")
        .field("z")
        .metadata[b"unit"]
        == b"m"
    )


def test_rtraj_run_and_check_accept_a_config_with_a_dispersion_table(dispersed_campaign, tmp_path):
    config, _ = dispersed_campaign
    assert invoke("check", config).exit_code == 0
    result = invoke("run", config, "-o", tmp_path, "-q")
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(
    ("dispersion", "message"),
    [
        ({"stage1.thrust_scale": {"normal": -0.1}}, "the standard deviation must be >= 0"),
        ({"staging.delay_s": {"uniform": [8, 6]}}, "low <= high"),
        (
            {"stage1.thrust": {"normal": 0.1}},
            "unknown key (did you mean stage1.thrust_scale?); dispersible keys:",
        ),
        ({"stage1.initial_mass_lb": {"normal": 1}}, "use the key stage1.initial_mass_kg"),
    ],
)
def test_bad_dispersion_specifications_exit_2_with_one_clear_line(tmp_path, dispersion, message):
    config = campaign_config(tmp_path, False, dispersion)
    result = invoke("montecarlo", config, "-n", 2, "-o", tmp_path / "out")
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert f'[dispersion] "{next(iter(dispersion))}"' in result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("-n", 0), "-n 0: the number of flights must be 1..1,000,000"),
        (("-n", 2, "--workers", 0), "--workers 0: must be 1.."),
        (("-n", 2, "--seed", -1), "--seed: must be an integer >= 0"),
        (
            ("-n", 2, "--workers", 2, "--scheduler", "tcp://127.0.0.1:1"),
            "--workers and --scheduler",
        ),
    ],
)
def test_bad_options_exit_2(dispersed_campaign, tmp_path, args, message):
    config, _ = dispersed_campaign
    result = invoke("montecarlo", config, *args, "-o", tmp_path / "out")
    assert result.exit_code == 2, result.output
    assert message in result.stderr


# --------------------------------------------------------------------------------------
# Interruptions: Ctrl-C, a killed worker, a killed process; then --resume


def start(config: Path, out: Path, workers: int, seed: int = 3) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-c", MAIN, "montecarlo", str(config), "-n", str(N), "--seed", str(seed),
         "--workers", str(workers), "-o", str(out), "-q", *SOLVER],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def wait_for_parts(out: Path, count: int, process: subprocess.Popen) -> None:
    deadline = time.monotonic() + 120
    while len(list((out / ".parts").glob("part-*.parquet"))) < count:
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline, "no part file appeared"
        time.sleep(0.02)


def workers_of(process: subprocess.Popen) -> list[int]:
    children = Path(f"/proc/{process.pid}/task/{process.pid}/children")
    if not children.exists():
        pytest.skip("needs /proc/PID/task/PID/children (Linux) to find the worker processes")
    pids = [int(pid) for pid in children.read_text().split()]
    # spawned workers run multiprocessing's spawn_main; forked ones (Linux) the parent's
    # own command line; multiprocessing's resource tracker is neither
    parent = Path(f"/proc/{process.pid}/cmdline").read_bytes()
    return [
        pid for pid in pids
        if (command := Path(f"/proc/{pid}/cmdline").read_bytes()) == parent or b"spawn_main" in command
    ]  # fmt: skip


def alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except FileNotFoundError:
        return False


def resume_and_compare(config: Path, out: Path, reference: Path) -> None:
    parts = sorted((out / ".parts").glob("part-*.parquet"))
    kept = sum(pq.read_metadata(p).num_rows for p in parts)
    assert 0 < kept < N, kept
    result = invoke(
        "montecarlo", config, "-n", N, "--seed", 3, "--workers", 2, "-o", out, "--resume"
    )
    assert result.exit_code == 0, result.output
    assert f"({N - kept} flights in" in result.stdout, "the kept samples are not flown again"
    same_files(out, reference)
    assert not (out / ".parts").exists()


def test_ctrl_c_keeps_the_finished_samples_and_resume_completes_them(dispersed_campaign, tmp_path):
    config, reference = dispersed_campaign
    out = tmp_path / "out"
    process = start(config, out, workers=2)
    wait_for_parts(out, 2, process)
    workers = workers_of(process)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr and "--resume" in stderr and "Traceback" not in stderr
    assert not any(alive(pid) for pid in workers), "the workers are stopped with the campaign"
    resume_and_compare(config, out, reference)


@pytest.mark.slow  # some 10 s: the slow tier (README, "Run the tests"), CI runs it
def test_a_killed_worker_keeps_the_finished_samples_and_resume_completes_them(
    dispersed_campaign, tmp_path
):
    config, reference = dispersed_campaign
    out = tmp_path / "out"
    process = start(config, out, workers=2)
    wait_for_parts(out, 2, process)
    os.kill(workers_of(process)[0], signal.SIGKILL)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 1, stderr
    assert "a worker process died" in stderr and "--resume" in stderr
    resume_and_compare(config, out, reference)


@pytest.mark.slow  # some 10 s: the slow tier (README, "Run the tests"), CI runs it
def test_a_killed_process_keeps_the_finished_samples_and_resume_completes_them(
    dispersed_campaign, tmp_path
):
    config, reference = dispersed_campaign
    out = tmp_path / "out"
    process = start(config, out, workers=2)
    wait_for_parts(out, 2, process)
    workers = workers_of(process)
    process.kill()
    process.communicate(timeout=60)
    deadline = time.monotonic() + 10
    while any(alive(pid) for pid in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(pid) for pid in workers), "orphaned workers stop by themselves"
    resume_and_compare(config, out, reference)


def test_resume_of_a_finished_campaign_flies_nothing_and_changes_nothing(
    dispersed_campaign, tmp_path
):
    config, reference = dispersed_campaign
    out = tmp_path / "out"
    out.mkdir()
    for name in ("samples.parquet", "dispersion.json"):
        (out / name).write_bytes((reference / name).read_bytes())
    result = invoke("montecarlo", config, "-n", N, "--seed", 3, "-o", out, "--resume")
    assert result.exit_code == 0, result.output
    assert "(0 flights in" in result.stdout
    same_files(out, reference)


def test_resume_with_another_seed_is_refused(dispersed_campaign, tmp_path):
    config, _ = dispersed_campaign
    out = tmp_path / "out"
    process = start(config, out, workers=1)
    wait_for_parts(out, 1, process)
    process.send_signal(signal.SIGINT)
    process.communicate(timeout=60)
    result = invoke("montecarlo", config, "-n", N, "--seed", 4, "-o", out, "--resume")
    assert result.exit_code == 2
    assert "another seed" in result.stderr and "resuming would mix two campaigns" in result.stderr
    fresh = invoke("montecarlo", config, "-n", N, "--seed", 3, "-o", out)
    assert fresh.exit_code == 2
    assert "holds an unfinished campaign" in fresh.stderr and "--resume" in fresh.stderr


# --------------------------------------------------------------------------------------
# Dask


@pytest.mark.slow
def test_the_dask_path_on_a_local_cluster_gives_the_same_files(stochastic_campaign, tmp_path):
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is an optional dependency"
    )
    config, reference, _ = stochastic_campaign
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        result = invoke("montecarlo", config, "-n", N_STOCHASTIC, "--seed", 11, "-o", tmp_path,
                        "--scheduler", cluster.scheduler_address, "-q")  # fmt: skip
    assert result.exit_code == 0, result.output
    same_files(tmp_path, reference)


@pytest.mark.slow  # dask: the validation extra (the slow tier)
def test_an_unreachable_scheduler_exits_2(dispersed_campaign, tmp_path):
    dask = pytest.importorskip("dask", reason="dask.distributed is an optional dependency")
    pytest.importorskip("distributed", reason="dask.distributed is an optional dependency")
    config, _ = dispersed_campaign
    with dask.config.set({"distributed.comm.timeouts.connect": "1s"}):
        result = invoke(
            "montecarlo", config, "-n", 2, "-o", tmp_path, "--scheduler", "tcp://127.0.0.1:9", "-q"
        )
    assert result.exit_code == 2, result.output
    assert "cannot connect to the Dask scheduler" in result.stderr


# --------------------------------------------------------------------------------------
# Plots


def test_campaign_plots_are_written_from_the_campaign_files(stochastic_campaign, tmp_path):
    _, out, _ = stochastic_campaign
    assert is_campaign(out) and not is_campaign(tmp_path)
    paths = write_campaign_plots(out, tmp_path)
    assert [p.name for p in paths] == [f"{name}.png" for name in FIGURES]
    for path in paths:
        assert path.read_bytes().startswith(b"\x89PNG")
    samples = pq.read_table(out / "samples.parquet")
    stats = json.loads((out / "dispersion.json").read_text())
    axes = landing_figure(samples, stats).axes[0]
    ellipses = [p for p in axes.patches if type(p).__name__ == "Ellipse"]
    assert len(ellipses) == 6, "the vehicle's three and the spent booster's three"
    solid = [e for e in ellipses if e.get_linestyle() == "-"]
    assert len(solid) == 3, "the vehicle's drawn solid, the booster's dashed"
    labels = [text.get_text() for text in axes.get_legend().get_texts()]
    assert "launch site" in labels and any("3-sigma" in label for label in labels)
    assert any(label.startswith("stage 1, impact points") for label in labels)
    booster = stats["impacts"]["stage1"]
    x = samples.column("stage1_impact_x_m").to_numpy()
    assert booster["centre_m"][0] == pytest.approx(np.nanmean(x))


def test_campaign_plots_have_the_pixels_of_savefig(stochastic_campaign, tmp_path):
    # laid out once and drawn once (plot_axes.write_png); matplotlib's savefig at the
    # same dpi is the reference for every pixel
    from matplotlib.image import imread

    from rtraj_cli.present.plot_axes import DPI, drawing

    _, out, _ = stochastic_campaign
    written = {path.stem: path for path in write_campaign_plots(out, tmp_path / "plots")}
    samples = pq.read_table(out / "samples.parquet")
    stats = json.loads((out / "dispersion.json").read_text())
    for name, (make, _) in FIGURES.items():
        reference = tmp_path / f"{name}-savefig.png"
        with drawing():
            make(samples, stats).savefig(reference, format="png", dpi=DPI)
        ours, theirs = imread(written[name]), imread(reference)
        assert ours.shape == theirs.shape, name
        assert np.array_equal(ours, theirs), name


# --------------------------------------------------------------------------------------
# The compiled path (issue 6: campaigns fly on the kernel where numba is installed)


def test_compiled_campaign_is_the_same_for_one_and_two_workers_and_reproduced_by_run(tmp_path):
    pytest.importorskip("numba", reason="the compiled solver needs numba (pip install 'rtraj[fast]')")
    config = campaign_config(tmp_path, stochastic=False)
    outs = []
    for workers in (1, 2):
        out = tmp_path / f"w{workers}"
        result = invoke("montecarlo", config, "-n", 30, "--seed", 9, "--workers", workers, "-o", out,
                        "-q", "--solver", "auto")  # fmt: skip
        assert result.exit_code == 0, result.output
        outs.append(out)
    same_files(*outs)
    schema = pq.read_schema(outs[0] / "samples.parquet")
    assert json.loads(schema.metadata[b"campaign"])["solver"] == "compiled"
    row = pq.read_table(outs[0] / "samples.parquet").to_pylist()[7]
    settings = [item for path in DISPERSION for item in ("--set", f"{path}={row[path]!r}")]
    run = invoke("run", config, "-o", tmp_path / "one", "--json", "--solver", "compiled",
                 "--seed", row["stochastic_seed"], *settings)  # fmt: skip
    assert run.exit_code == 0, run.output
    flat = flatten_summary(json.loads(run.stdout))
    for name in RESULT_COLUMNS:
        assert flat[name] == row[name], name


def test_a_campaign_in_a_wind_moves_its_landing_ellipse_downwind(tmp_path):
    """Issue 12: the wind's speed and direction dispersed; the landing ellipse of a campaign
    in a west wind lies east of the calm campaign's (downwind). The one-stage example under
    one large canopy from apogee: the drift of a slow descent outweighs the upwind turn of
    the ascent (a fast descent may land upwind: docs/wind.md). The same samples otherwise
    (the same seed, the same dispersed thrust)."""
    from tests.conftest import one_stage_raw

    def campaign(name: str, wind: dict, extra: dict) -> dict:
        raw = one_stage_raw(**wind)
        raw["recovery"] = {"main_cd_area_m2": 6.0}
        raw["dispersion"] = {"stage1.thrust_scale": {"normal": 0.02}, **extra}
        out = tmp_path / name
        result = invoke("montecarlo", write_config(tmp_path, raw, f"{name}.toml"), "-n", 16, "--seed", 5,
                        "--workers", 1, "-o", out, "-q")  # fmt: skip
        assert result.exit_code == 0, result.output
        return json.loads((out / "dispersion.json").read_text())

    calm = campaign("calm", {"model": "none"}, {})
    windy = campaign(
        "windy", {"model": "constant", "speed_m_s": 8.0, "from_deg": 270.0},
        {"wind.speed_m_s": {"normal": 1.5}, "wind.from_deg": {"normal": 15.0}},
    )  # fmt: skip
    assert windy["counts"]["ok"] == 16 and calm["counts"]["ok"] == 16
    calm_x, calm_y = calm["landing"]["centre_m"]
    windy_x, windy_y = windy["landing"]["centre_m"]
    # ten minutes under the canopy at about 8 m/s: kilometres east of the calm
    assert windy_x - calm_x > 1000.0
    assert abs(windy_y - calm_y) < 0.5 * (windy_x - calm_x)
    # the dispersed wind spreads the landing points more than the thrust alone does
    assert np.trace(windy["landing"]["covariance_m2"]) > 10.0 * np.trace(calm["landing"]["covariance_m2"])
