"""The robot's firmware seen from the host: its parameter struct derived from the composed
config, the generated header, and its control core built for the host and loaded by ctypes."""
