"""The one part of the build pyproject.toml cannot declare yet (setuptools calls ext-modules
there experimental): the simulator's inner loops in C, mazebot_lab/sim/_kernels.c."""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "mazebot_lab.sim._kernels",
            sources=["mazebot_lab/sim/_kernels.c"],
            # No fast-math and no fused multiply-add: a seed gives the same numbers on every
            # machine the compiler targets.
            extra_compile_args=["-O2", "-ffp-contract=off", "-fno-fast-math"],
        )
    ]
)
