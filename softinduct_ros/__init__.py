"""softinduct: closed-loop control of soft pneumatic robots from inductance sensors (ROS 2).

Layout: the pure cores (``ldc1614``, ``models``, ``sim``, ``estimation``, ``control``, ``bags``,
``experiments``) never use rclpy; ``nodes`` holds the thin rclpy shells and ``cli`` the
``softinduct`` command.
"""

__all__ = ["PACKAGE", "__version__"]

__version__ = "0.1.0"
#: The ROS package (and Python distribution) name.
PACKAGE = "softinduct_ros"
