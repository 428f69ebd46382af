"""The control core's C sources, shipped as package data (mazebot_lab.firmware.build)."""
