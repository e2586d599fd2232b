"""Estimation core: calibration fits, streaming filters, lengths, joint estimators, faults.

Pure numpy/scipy/filterpy; never imports rclpy (the nodes in :mod:`softinduct_ros.nodes` wrap it).
"""

from softinduct_ros.estimation.errors import (
    CalibrationFitError,
    EstimationConfigError,
    EstimationError,
)

__all__ = ["CalibrationFitError", "EstimationConfigError", "EstimationError"]
