"""ament_python package softinduct_ros (colcon build, ros2 run) and pip-installable in a venv."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "softinduct_ros"

# Node executables (``ros2 run softinduct_ros <name>``) and the umbrella CLI.
NODE_EXECUTABLES: dict[str, str] = {
    "ldc1614_reader": "softinduct_ros.nodes.ldc1614_reader:main",
    "calibration": "softinduct_ros.nodes.calibration:main",
    "joint_estimator": "softinduct_ros.nodes.joint_estimator:main",
    "recorder": "softinduct_ros.nodes.recorder:main",
    "player": "softinduct_ros.nodes.player:main",
    "pneumatics": "softinduct_ros.nodes.pneumatics:main",
    "controller": "softinduct_ros.nodes.controller:main",
    "reference": "softinduct_ros.nodes.reference:main",
    "plant_sim": "softinduct_ros.nodes.plant_sim:main",
    "composed": "softinduct_ros.nodes.composed:main",
}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    package_data={PACKAGE: ["py.typed"]},
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/launch", glob("launch/*.launch.yaml")),
        (f"share/{PACKAGE}/config", glob("config/*.yaml") + glob("config/*.xml")),
        (f"share/{PACKAGE}/config/experiments", glob("config/experiments/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="softinduct developers",
    maintainer_email="dev@softinduct.invalid",
    description="Closed-loop control of soft pneumatic robots from inductance sensors (ROS 2).",
    license="Apache-2.0",
    python_requires=">=3.10",
    entry_points={
        "console_scripts": [
            "softinduct = softinduct_ros.cli.main:main",
            *(f"{name} = {target}" for name, target in NODE_EXECUTABLES.items()),
        ],
    },
)
