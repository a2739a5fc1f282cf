"""The command line: each command parses, calls the library and reports."""

import os

# rtraj's linear algebra is 2x2 and 3x3: BLAS threads give it nothing, and after a call
# they spin, taking a core from the flights of a campaign (2-3 % of a flight's time in a
# perf profile, more with two workers on two cores). Set before numpy is imported; a
# value the user set is kept.
for _variable in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")
