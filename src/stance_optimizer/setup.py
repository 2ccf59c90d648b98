"""ament_python package stance_optimizer (also pip-installable)."""
from setuptools import find_packages, setup

PACKAGE = "stance_optimizer"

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
    extras_require={"dask": ["distributed>=2024.1"]},   # --backend dask (optional)
    zip_safe=True,
    maintainer="stance developers",
    description="Variable design for the stance controller: objective posture, u_ff search and CMA-ES gain design, with episode workers over ROS 2 services.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "optimize = stance_optimizer.cli:main",
            "stance-optimize = stance_optimizer.cli:main",
            "worker = stance_optimizer.worker_node:main",
            "stance-worker = stance_optimizer.worker_node:main",
            "optimizer = stance_optimizer.optimizer_node:main",
            "stance-optimizer = stance_optimizer.optimizer_node:main",
        ],
    },
)
