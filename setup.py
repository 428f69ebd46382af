"""The one part of the build pyproject.toml cannot declare yet (setuptools calls ext-modules
there experimental): the simulator's inner loops in C, mazebot_lab/sim/_kernels.c."""

from pathlib import Path

import numpy
from setuptools import Extension, setup

# numpy's distributions over its bit generators, shipped with numpy for extensions
NUMPY_RANDOM_LIB = Path(numpy.__file__).parent / "random" / "lib"

setup(
    ext_modules=[
        Extension(
            "mazebot_lab.sim._kernels",
            sources=["mazebot_lab/sim/_kernels.c"],
            include_dirs=[numpy.get_include()],
            library_dirs=[str(NUMPY_RANDOM_LIB)],
            libraries=["npyrandom"],
            # No fast-math and no fused multiply-add: a seed gives the same numbers on every
            # machine the compiler targets. -O3 runs the slab test's loop over several boxes
            # at once, each box's operations as they would run alone (no reassociation).
            extra_compile_args=["-O3", "-ffp-contract=off", "-fno-fast-math"],
        )
    ]
)
