"""The version is written once (rtraj_cli.__version__) and the installed package says the same."""

import importlib.metadata

import rtraj_cli


def test_the_installed_version_is_the_package_s():
    assert importlib.metadata.version("rtraj") == rtraj_cli.__version__
