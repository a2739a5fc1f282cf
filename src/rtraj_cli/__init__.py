"""rtraj: two-stage rocket trajectory simulation from TOML configurations."""

# The one place the version is written: pyproject.toml reads it from here
# ([tool.setuptools.dynamic]), so the package needs no importlib.metadata lookup at start-up
# (34 ms, a tenth of `rtraj --help`).
__version__ = "0.1.0"
