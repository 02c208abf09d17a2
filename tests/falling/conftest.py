"""Fixtures of the falling-protection tests."""

from __future__ import annotations

import pytest

from wbcomp.falling.protective_motion import ProtectiveMotion, packaged_path
from wbcomp.robot import Robot, load_robot


@pytest.fixture(scope="session")
def bhr6p() -> Robot:
    return load_robot("bhr6p")


@pytest.fixture(scope="session")
def talos() -> Robot:
    return load_robot("talos")


@pytest.fixture(scope="session")
def packaged_motion() -> ProtectiveMotion:
    """The committed BHR-6P protective motion (loaded, never regenerated here)."""
    return ProtectiveMotion.load(packaged_path("bhr6p"))
