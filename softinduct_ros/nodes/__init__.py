"""rclpy node shells: each node declares parameters, converts messages and calls the pure core.

Nodes are classes constructible several to a process (no module-level state); ``rclpy.init``,
spinning and shutdown happen only in :func:`softinduct_ros.nodes.runtime.run_nodes`, called by
each executable's ``main``.
"""
