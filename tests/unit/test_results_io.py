"""Atomic writes: an interrupted write leaves the old file whole and no temporary behind."""

from __future__ import annotations

import pytest

from rtraj_cli.errors import InputError
from rtraj_cli.io.results import read_results, write_atomic


def test_interrupted_write_keeps_the_previous_file(tmp_path):
    target = tmp_path / "summary.json"
    target.write_text("old and complete")

    def fails_halfway(path):
        path.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, fails_halfway)
    assert target.read_text() == "old and complete"
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


def test_completed_write_replaces_the_file(tmp_path):
    target = tmp_path / "sub" / "x.txt"
    write_atomic(target, lambda p: p.write_text("new"))
    assert target.read_text() == "new"


def test_reading_a_directory_without_results_is_input_error(tmp_path):
    with pytest.raises(InputError, match=r"trajectory\.parquet: not found"):
        read_results(tmp_path)
    (tmp_path / "trajectory.parquet").write_text("not parquet")
    with pytest.raises(InputError, match="not a readable Parquet file"):
        read_results(tmp_path)


def test_written_files_follow_the_umask_not_mkstemps_private_mode(tmp_path):
    import os

    old = os.umask(0o022)
    try:
        write_atomic(tmp_path / "x.txt", lambda p: p.write_text("x"))
    finally:
        os.umask(old)
    assert (tmp_path / "x.txt").stat().st_mode & 0o777 == 0o644


def test_parquet_floats_are_written_plain_and_read_back_bit_for_bit(tmp_path):
    """write_parquet: float columns without a dictionary page (their values hardly repeat:
    it cost most of a trajectory's write), nor the columns named unique (a campaign's sample
    numbers: the pages of a dictionary-encoded column wait in memory for its dictionary), the
    others dictionary-encoded; values, types, units and metadata as given."""
    import numpy as np
    import pyarrow.parquet as pq

    from rtraj_cli.io.results import arrow_table, write_parquet

    rng = np.random.default_rng(1)
    columns = {"t": rng.random(500), "seq": np.repeat(np.arange(1, 6, dtype=np.int8), 100),
               "name": np.array(["launch", "apogee"] * 250), "sample": np.arange(500)}  # fmt: skip
    table = arrow_table(columns, {"t": "s", "seq": "1", "name": "", "sample": "1"}, {"rtraj_version": "x"})
    write_parquet(table, tmp_path / "t.parquet", unique=("sample",))
    back = pq.read_table(tmp_path / "t.parquet")
    assert back.equals(table) and back.schema.metadata[b"rtraj_version"] == b"x"
    assert back.schema.field("t").metadata == {b"unit": b"s"}
    chunks = pq.read_metadata(tmp_path / "t.parquet").row_group(0)
    dictionary = {chunks.column(i).path_in_schema: chunks.column(i).has_dictionary_page for i in range(4)}
    assert dictionary == {"t": False, "seq": True, "name": True, "sample": False}


def test_a_parquet_files_bytes_do_not_depend_on_how_its_table_is_chunked(tmp_path):
    # A campaign writes its parts as they came, one chunk each, without merging them into
    # one (campaign/store.py, finish): samples.parquet is then the same file for one worker
    # and for two, whose chunks differ, only if the writer's bytes ignore the chunking.
    import numpy as np
    import pyarrow as pa

    from rtraj_cli.io.results import write_parquet

    rng = np.random.default_rng(7)
    n = 20_000
    table = pa.table({
        "sample": np.arange(n), "status": ["ok"] * (n - 3) + ["failed"] * 3,
        "error": [None] * (n - 3) + ["sequence 2 (boost): a message"] * 3,
        "apogee_m": rng.normal(1e4, 50.0, n), "steps": rng.integers(100, 3000, n),
    })  # fmt: skip
    write_parquet(table, tmp_path / "one.parquet", unique=("sample",))
    cuts = np.sort(rng.choice(np.arange(1, n), size=57, replace=False))
    pieces = [table.slice(a, b - a) for a, b in zip([0, *cuts], [*cuts, n], strict=True)]
    chunked = pa.concat_tables(pieces)
    assert chunked.column("apogee_m").num_chunks == 58
    write_parquet(chunked, tmp_path / "chunked.parquet", unique=("sample",))
    assert (tmp_path / "one.parquet").read_bytes() == (tmp_path / "chunked.parquet").read_bytes()
