"""The command line: each command parses, calls the library and reports."""

import os

# rtraj's linear algebra is 2x2 and 3x3: BLAS threads give it nothing, and after a call
# they spin, taking a core from the flights of a campaign (2-3 % of a flight's time in a
# perf profile, more with two workers on two cores). Set before numpy is imported; a
# value the user set is kept.
for _variable in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

# pydantic looks for plugins, reading the entry points of every installed package, when it
# builds its first validator: 2-3 ms of every command, for plugins (validation tracing)
# that nothing in rtraj's configuration wants. typer switches them off for its own
# parameters the same way. A value the user set is kept.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "1")

# pyarrow's default memory pool, mimalloc, sets up its arena at the first allocation, in
# huge pages here (five 2 MB pages cleared when rtraj run writes its Parquet files): 5-25 ms
# of the write, which takes 8-10 ms with the C library's allocator; a command's tables are
# a few megabytes, allocated once. Set before pyarrow is imported; a value the user set is
# kept.
os.environ.setdefault("ARROW_DEFAULT_MEMORY_POOL", "system")
