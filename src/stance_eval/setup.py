"""ament_python package stance_eval (also pip-installable)."""
from setuptools import find_packages, setup

PACKAGE = "stance_eval"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    include_package_data=True,
    package_data={PACKAGE: ["data/*.yaml"]},
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="stance developers",
    description="Evaluation of simulated stance: rosbag2 recording and replay, sway, coordination and EMG metrics against human data, reports.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "record = stance_eval.recorder_node:main",
            "stance-record = stance_eval.recorder_node:main",
            "replay = stance_eval.replay:main",
            "stance-replay = stance_eval.replay:main",
            "eval = stance_eval.cli:main",
            "stance-eval = stance_eval.cli:main",
            "evaluator = stance_eval.evaluator_node:main",
            "stance-evaluator = stance_eval.evaluator_node:main",
        ],
    },
)
