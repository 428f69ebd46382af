"""A Foxglove layout for mazebot_lab logs: open a log, import this, and everything is on.

Left, the 3D panel seen from above with the maze, the robot, its trail and the camera's
pose shown, and below it the overhead camera's frames (in logs that carry them); right,
plots of the side sensors with Table 4's bin edges as reference lines, the front sensors
against the stop threshold, the magnetometer's y and z against the border threshold; a
state-transitions panel of the operation and the Table 4 decision; and the event log. The
edges and thresholds are the controller config's (a log's own, or the shipped paper
controller's). The layout is Foxglove's exported JSON (``configById`` and
a ``layout`` tree); numeric plot paths are Foxglove's horizontal reference lines.
"""

from __future__ import annotations

from importlib import resources
from typing import Any

import yaml

from mazebot_lab.logs.topics import (
    CAMERA_CALIBRATION,
    CAMERA_IMAGE,
    CAMERA_POSE_IN_FRAME,
    CONTROL_STATE,
    EVENT_LOG,
    MAGNETOMETER,
    REFLECTANCE,
    SCENE_MAZE,
    SCENE_ROBOT,
    SCENE_TRAIL,
)

Json = dict[str, Any]
SHIPPED = "foxglove_layout.json"  # beside this module: the layout of the paper controller
EDGE_COLOUR = "#888888"
THRESHOLD_COLOUR = "#d62728"


def paper_controller() -> Json:
    """The shipped paper controller config (plain YAML: its defaults list is ignored)."""
    text = resources.files("mazebot_lab.conf").joinpath("controller", "paper.yaml").read_text()
    config = yaml.safe_load(text)
    assert isinstance(config, dict)
    return config


def _series(topic: str, field: str, label: str) -> Json:
    return {
        "value": f"{topic}.{field}",
        "enabled": True,
        "timestampMethod": "receiveTime",
        "label": label,
    }


def _reference(value: float, label: str, colour: str) -> Json:
    return {
        "value": f"{value:g}",
        "enabled": True,
        "timestampMethod": "receiveTime",
        "label": label,
        "color": colour,
    }


def _plot(title: str, paths: list[Json], max_y: float | None = None) -> Json:
    plot: Json = {
        "foxglovePanelTitle": title,
        "paths": paths,
        "showLegend": True,
        "legendDisplay": "left",  # beside the plot: a floating legend hides its start
        "isSynced": True,
        "xAxisVal": "timestamp",
        "showXAxisLabels": True,
        "showYAxisLabels": True,
    }
    if max_y is not None:
        plot["minYValue"] = 0
        plot["maxYValue"] = max_y
    return plot


def _edges(bins_us: list[list[int]], side: str) -> list[Json]:
    """A reference line at the top of each Table 4 bin but the last (the timeout)."""
    return [_reference(high, f"{side} bin edge {high} us", EDGE_COLOUR) for _, high in bins_us[:-1]]


def layout(controller: Json) -> Json:
    """The layout for logs of a run with this controller config (as logged: a mapping)."""
    linear = controller["linear"]
    left_bins, right_bins = linear["td_left_bins_us"], linear["td_right_bins_us"]
    # Far readings (up to the 2000 us timeout) would flatten the bins: show up to twice the
    # last edge; Foxglove zooms out on a scroll.
    side_top = 2 * max(left_bins[-2][1], right_bins[-2][1])
    front_stop = controller["front_stop_us"]
    y_threshold = controller["border"]["y_threshold_uT"]
    panels: Json = {
        "3D!scene": {
            "foxglovePanelTitle": "maze, robot and trail (from above)",
            "followTf": "maze",
            "followMode": "follow-none",
            "cameraState": {
                "perspective": False,
                "distance": 2.5,
                "phi": 0,
                "thetaOffset": 0,
                "targetOffset": [0.55, 0.55, 0],
                "target": [0, 0, 0],
                "targetOrientation": [0, 0, 0, 1],
                "fovy": 45,
                "near": 0.01,
                "far": 100,
            },
            "scene": {"transforms": {"showLabel": False}},
            "topics": {
                SCENE_MAZE: {"visible": True},
                SCENE_ROBOT: {"visible": True},
                SCENE_TRAIL: {"visible": True},
                # an arrow the robot's size (the 3D panel's default is a metre long)
                CAMERA_POSE_IN_FRAME: {
                    "visible": True,
                    "type": "arrow",
                    "arrowScale": [0.08, 0.015, 0.015],
                },
            },
            "layers": {},
            "transforms": {},
        },
        "Image!camera": {
            "foxglovePanelTitle": "overhead camera (frames logged with image_log_hz)",
            "imageMode": {"imageTopic": CAMERA_IMAGE, "calibrationTopic": CAMERA_CALIBRATION},
        },
        "Plot!sides": _plot(
            "side sensors over Table 4's bins (us)",
            [
                _series(REFLECTANCE, "side_left_us", "tdL"),
                _series(REFLECTANCE, "side_right_us", "tdR"),
                *_edges(left_bins, "tdL"),
                *_edges(right_bins, "tdR"),
            ],
            max_y=side_top,
        ),
        "Plot!front": _plot(
            "front sensors against the stop threshold (us)",
            [
                _series(REFLECTANCE, "front_left_us", "front left"),
                _series(REFLECTANCE, "front_right_us", "front right"),
                _reference(front_stop, f"front stop {front_stop} us", THRESHOLD_COLOUR),
            ],
            max_y=side_top,
        ),
        "Plot!magnetometer": _plot(
            "magnetometer against the border threshold (uT)",
            [
                _series(MAGNETOMETER, "y_uT", "y"),
                _series(MAGNETOMETER, "z_uT", "z"),
                _reference(y_threshold, f"border: y below {y_threshold:g} uT", THRESHOLD_COLOUR),
            ],
        ),
        "StateTransitions!operation": {
            "foxglovePanelTitle": "operation and Table 4 decision",
            "paths": [
                {"value": f"{CONTROL_STATE}.operation", "timestampMethod": "receiveTime"},
                {"value": f"{CONTROL_STATE}.decision", "timestampMethod": "receiveTime"},
                {"value": f"{CONTROL_STATE}.action_index", "timestampMethod": "receiveTime"},
            ],
            "isSynced": True,
        },
        "RosOut!events": {
            "foxglovePanelTitle": "events",
            "topicToRender": EVENT_LOG,
            "searchTerms": [],
            "minLogLevel": 1,
        },
    }
    plots = {
        "direction": "column",
        "first": "Plot!sides",
        "second": {
            "direction": "column",
            "first": "Plot!front",
            "second": "Plot!magnetometer",
            "splitPercentage": 50,
        },
        "splitPercentage": 34,
    }
    right = {
        "direction": "column",
        "first": plots,
        "second": {
            "direction": "row",
            "first": "StateTransitions!operation",
            "second": "RosOut!events",
            "splitPercentage": 55,
        },
        "splitPercentage": 70,
    }
    left = {
        "direction": "column",
        "first": "3D!scene",
        "second": "Image!camera",
        "splitPercentage": 62,
    }
    return {
        "configById": panels,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": {"direction": "row", "first": left, "second": right, "splitPercentage": 45},
    }


def shipped_layout_text() -> str:
    return resources.files("mazebot_lab.logs").joinpath(SHIPPED).read_text()
