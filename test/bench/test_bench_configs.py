"""Which graph configurations a bench run measures (no graph is started)."""

from __future__ import annotations

import pytest

from softinduct_ros.bench.graph import Deployment
from softinduct_ros.bench.suite import QUICK_GRAPH_KEYS, SuiteOptions, graph_configs
from softinduct_ros.errors import ConfigurationError


def test_quick_runs_one_configuration_per_required_figure_with_short_windows() -> None:
    quick = graph_configs(SuiteOptions(quick=True))
    assert tuple(quick) == QUICK_GRAPH_KEYS
    deployments = {config.deployment for config in quick.values()}
    assert {Deployment.ALL_IN_ONE, Deployment.PER_PROCESS} <= deployments  # both deployments measured
    assert {config.executor for config in quick.values()} >= {"events", "single"}  # the executor figure
    assert all(config.duration_s == 5.0 for config in quick.values())


def test_the_full_run_measures_every_quick_configuration_and_the_same_run_baselines() -> None:
    full = graph_configs(SuiteOptions())
    assert set(QUICK_GRAPH_KEYS) < set(full)
    assert {"all_in_one_events_threads", "composed_events_dds", "launch_all_in_one_500hz"} <= set(full)
    assert all(config.duration_s == 60.0 for config in full.values())


def test_named_configurations_are_available_in_quick_mode_too() -> None:
    chosen = graph_configs(SuiteOptions(quick=True, graph_keys=("all_in_one_events_threads",)))
    assert list(chosen) == ["all_in_one_events_threads"]
    with pytest.raises(ConfigurationError, match="unknown"):
        graph_configs(SuiteOptions(quick=True, graph_keys=("no_such_graph",)))
