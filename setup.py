"""Packages: the code (parallel_dyn*) and the data folders at the top of the repository, which the
wheel ships inside parallel_dyn/ (see [tool.setuptools.package-dir] in pyproject.toml)."""
from setuptools import find_packages, setup

setup(packages=find_packages(include=["parallel_dyn", "parallel_dyn.*"])
      + ["parallel_dyn.models", "parallel_dyn.urdf", "parallel_dyn.results"])
