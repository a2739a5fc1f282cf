"""The choices `rtraj compare` offers, in a module of their own: its options name them in
``--help``, which should not have to import numpy and the readers to say so."""

TAU_CHOICES = ("1", "t", "t1")
"""The reference times tau of eq. 3.4.3 that the seed discusses: 1, the time t itself,
and t1, the final time of the compared interval."""

COMPARABLE = ("z", "x", "v", "vz", "az", "a", "Ma", "FT", "FD", "m", "Cd")
"""The time series ``rtraj compare`` can compare, in the order it shows them."""

FORMATS = ("auto", "rtraj", "rasaero", "openrocket", "rocketpy")
"""The formats of a reference solution (rtraj_cli.io.references)."""
