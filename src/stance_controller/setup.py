"""ament_python package stance_controller (also pip-installable)."""
from setuptools import find_packages, setup

PACKAGE = "stance_controller"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    include_package_data=True,
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="stance developers",
    description="Delayed neural stance controller (feed-forward + muscle-length PD feedback), presets, direct-mode episodes and ROS 2 controller nodes.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "controller = stance_controller.controller_node:main",
            "stance-controller = stance_controller.controller_node:main",
            "pd_controller = stance_controller.pd_node:main",
            "stance-pd-controller = stance_controller.pd_node:main",
            "graph = stance_controller.graph:main",
            "stance-graph = stance_controller.graph:main",
            "episode = stance_controller.episode_cli:main",
            "stance-episode = stance_controller.episode_cli:main",
        ],
    },
)
