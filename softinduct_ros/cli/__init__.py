"""The ``softinduct`` umbrella command (argparse; see :mod:`softinduct_ros.cli.main`)."""
