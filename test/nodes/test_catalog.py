"""docs/nodes.md is generated from the nodes' parameter declarations and must be up to date."""

from __future__ import annotations

from ros_testing import REPO, console_scripts

from softinduct_ros.nodes.catalog import NODES, nodes_markdown


def test_docs_nodes_md_is_what_the_declarations_generate() -> None:
    assert (REPO / "docs" / "nodes.md").read_text(encoding="utf-8") == nodes_markdown(), (
        "docs/nodes.md is stale: run .venv/bin/python -m softinduct_ros.nodes.catalog")


def test_every_node_executable_is_in_the_catalog() -> None:
    # composed is the container that runs catalogued nodes together (docs/performance.md)
    assert console_scripts() - {"softinduct", "composed"} == {entry.executable for entry in NODES}
