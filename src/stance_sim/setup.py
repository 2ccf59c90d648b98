"""ament_python package stance_sim (also pip-installable)."""
from setuptools import find_packages, setup

PACKAGE = "stance_sim"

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
    description="Musculoskeletal stance plant: OpenSim-to-MuJoCo model converter, Millard muscles, Hunt-Crossley feet, batched plant and its ROS 2 node.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "plant = stance_sim.plant_node:main",
            "stance-plant = stance_sim.plant_node:main",
            "topic = stance_sim.topic_tool:main",
            "stance-topic = stance_sim.topic_tool:main",
            "convert_model = stance_sim.osim.cli:main",
            "stance-convert-model = stance_sim.osim.cli:main",
        ],
    },
)
