"""Shared, session-scoped simulator tables (building them dominates the test time)."""

from __future__ import annotations

import pytest

from softinduct_ros.models.bellows import JointInductanceTable
from softinduct_ros.sim.muscle import SEED_MUSCLE_1, SEED_MUSCLE_2, MuscleTables


@pytest.fixture(scope="session")
def muscle_tables() -> MuscleTables:
    """Tables of the seed's two muscles (revolute and continuum beds share them)."""
    return MuscleTables((SEED_MUSCLE_1, SEED_MUSCLE_2))


@pytest.fixture(scope="session")
def bellows_table() -> JointInductanceTable:
    """A coarse (16 x 16) bellows inductance table: enough for signs and the lateral case."""
    return JointInductanceTable(n_grid=16)
