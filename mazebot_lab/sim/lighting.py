"""Ambient infrared at a reflective sensor, as the decay time it causes with the emitter off.

The phototransistor's current is the sum of what each light source gives it and the RC
decay time is inversely proportional to that current, so sources add as 1/td:

    1/td_ambient = gain * (diffuse * (1 + flicker) + direct)

Diffuse light (lamps, the sky through a window) reaches every sensor. Direct sunlight
reaches a sensor that looks toward the window, weighted by its angular response, unless a
wall between it and the window, within the wall's shadow length, blocks the sun.
"""

from __future__ import annotations

import math

import numpy as np
import pymunk

from mazebot_lab.config.schema import LightingConfig
from mazebot_lab.sim.rays import NO_MATERIAL, boxes_of


def in_wall_shadow(
    space: pymunk.Space,
    sensor_xy: tuple[float, float],
    sensor_height_m: float,
    lighting: LightingConfig,
) -> bool:
    """Is a sensor at this height shadowed from the sun by a maze wall?"""
    if lighting.window_azimuth_rad is None:
        return False
    tan_elevation = math.tan(lighting.window_elevation_rad)
    if tan_elevation <= 0.0:
        return True
    shadow_m = max(0.0, lighting.wall_height_m - sensor_height_m) / tan_elevation
    if shadow_m == 0.0:
        return False
    x0, y0 = sensor_xy
    traced = boxes_of(space).trace(
        np.array([x0]), np.array([y0]), np.array([lighting.window_azimuth_rad]), shadow_m
    )
    return bool(traced.material[0] != NO_MATERIAL)


def direct_response(lighting: LightingConfig, beam_angle_rad: float) -> float:
    """The share (0..1) of the direct light a sensor gets, from its angle to the window.

    A cosine-power lobe: 1 looking straight at the window, 0.5 at direct_half_power_rad.
    """
    if lighting.window_azimuth_rad is None or lighting.direct_td_us is None:
        return 0.0
    cos_off = math.cos(beam_angle_rad - lighting.window_azimuth_rad)
    if cos_off <= 0.0:
        return 0.0
    exponent = math.log(0.5) / math.log(math.cos(lighting.direct_half_power_rad))
    return float(cos_off**exponent)


def ambient_td_us(
    lighting: LightingConfig,
    sensor_origin_xy: tuple[float, float],
    beam_angle_rad: float,
    t_s: float,
    space: pymunk.Space,
    sensor_gain: float,
    sensor_height_m: float = 0.02,
) -> float:
    """The emitter-off decay time (us) of one sensor; ``inf`` in total darkness.

    ``beam_angle_rad`` is the sensor's maze-frame viewing direction, ``sensor_gain`` its
    relative sensitivity (1 = nominal).
    """
    diffuse = 1.0 / lighting.ambient_td_us if lighting.ambient_td_us > 0 else math.inf
    if lighting.flicker_hz > 0.0:
        diffuse *= 1.0 + lighting.flicker_depth * math.cos(
            2.0 * math.pi * lighting.flicker_hz * t_s
        )
    direct = 0.0
    response = direct_response(lighting, beam_angle_rad)
    if (
        response > 0.0
        and lighting.direct_td_us is not None
        and not in_wall_shadow(space, sensor_origin_xy, sensor_height_m, lighting)
    ):
        direct = response / lighting.direct_td_us
    current = sensor_gain * (diffuse + direct)
    return 1.0 / current if current > 0.0 else math.inf
