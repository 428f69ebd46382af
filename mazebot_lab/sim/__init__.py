"""The simulated robot and maze: pymunk body, motors, encoders, sensors, lighting, landmarks.

The inner loops are a C extension (``_kernels.c``) that installing the package builds."""

try:
    from mazebot_lab.sim import _kernels as _kernels
except ImportError as error:  # a checkout used without installing it
    raise ImportError(
        "mazebot_lab's simulator kernels (mazebot_lab/sim/_kernels.c) are not built: install "
        "the package (make setup, or pip install -e .), which compiles them with the C compiler"
    ) from error
