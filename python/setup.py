"""The parts of python/pyproject.toml that need code: the version (CMakeLists.txt's project
version, the one place it is written) and the navforge_sim module, a built shared object that is
copied beside navforge_data rather than compiled here.

Where the module is looked for: $NAVFORGE_BUILD/python (an error if that has none), else
../build/python; without one the package installs navforge_data alone and says so."""
import glob
import os
import re
import shutil
import sys

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))


def navforge_version():
    with open(os.path.join(HERE, "..", "CMakeLists.txt")) as f:
        return re.search(r"project\(navforge VERSION ([0-9.]+)", f.read()).group(1)


def sim_modules():
    build = os.environ.get("NAVFORGE_BUILD")
    found = sorted(glob.glob(os.path.join(build or os.path.join(HERE, "..", "build"), "python", "navforge_sim*.so")))
    if build and not found:
        sys.exit(f"setup.py: NAVFORGE_BUILD={build}: no python/navforge_sim*.so there (build it: make build)")
    if not found:
        print("setup.py: no navforge build beside python/ (../build/python/navforge_sim*.so): "
              "installing navforge_data without navforge_sim", file=sys.stderr)
    return found


SIM_MODULES = sim_modules()


class BuildPyWithSim(build_py):
    """build_py, and the built navforge_sim module copied to the top of the package tree."""

    def run(self):
        super().run()
        for module in SIM_MODULES:
            shutil.copy2(module, os.path.join(self.build_lib, os.path.basename(module)))


class SimDistribution(Distribution):
    """A platform wheel (not py3-none-any) when it carries the compiled module."""

    def has_ext_modules(self):
        return bool(SIM_MODULES)


setup(version=navforge_version(), cmdclass={"build_py": BuildPyWithSim}, distclass=SimDistribution)
