"""``python -m mazebot_lab.camera extract IMAGE [-o MAZE.txt]`` and its companions.

extract    the maze (micromouse text format with -o) and one JSON line with the size and
           the robot's pose in the maze frame (``"robot": null`` when no robot is seen)
overlay    the frame with what the extractor found drawn over it, as a PNG
calibrate  the lens from photos of a chessboard, as a JSON file for --calibration
watch      a camera (device:N) or a video file: the maze from the first frame, then one
           JSON line of the robot's pose per frame
render     a frame of a maze file as the simulated camera sees it (for trials)

Without --calibration the lens is the camera schema's default (conf/camera/webcam.yaml's
values), scaled to the image's size. Exit status 0 on success, 2 for bad input (one
``error: ...`` line).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from mazebot_lab.camera import calibration, overlay, source
from mazebot_lab.camera.extract import ROBOT_HEIGHT_M, extract
from mazebot_lab.camera.marker import MarkerLocator
from mazebot_lab.camera.pinhole import Intrinsics
from mazebot_lab.camera.render import KitRenderer
from mazebot_lab.config.compose import compose_run
from mazebot_lab.errors import BadInputError
from mazebot_lab.geometry import CELL_M, Pose, nearest_cell
from mazebot_lab.maze.load import load_maze_file
from mazebot_lab.maze.text_format import write_text


def read_gray(path: Path) -> npt.NDArray[np.uint8]:
    """A photo as grey levels; a clear error when it is missing or not an image."""
    if not path.is_file():
        raise BadInputError(f"image not found: '{path}'")
    gray = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
    if gray is None:
        raise BadInputError(f"'{path}' is not an image OpenCV can read")
    return np.asarray(gray, dtype=np.uint8)


def _intrinsics(path: Path | None) -> Intrinsics:
    if path is not None:
        return calibration.load(path)
    return Intrinsics.from_config(compose_run().camera)  # conf/camera's shipped lens


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m mazebot_lab.camera",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    commands = parser.add_subparsers(dest="command", required=True)
    ext = commands.add_parser("extract", help="maze and robot pose from an overhead photo")
    ext.add_argument("image", type=Path, metavar="IMAGE")
    ext.add_argument("-o", "--output", type=Path, metavar="MAZE.txt")
    ext.add_argument("--calibration", type=Path, metavar="CAL.json")
    ov = commands.add_parser("overlay", help="draw what the extractor found over the photo")
    ov.add_argument("image", type=Path, metavar="IMAGE")
    ov.add_argument("output", type=Path, metavar="OUT.png")
    ov.add_argument("--calibration", type=Path, metavar="CAL.json")
    cal = commands.add_parser("calibrate", help="the lens from chessboard photos")
    cal.add_argument("images", type=Path, nargs="+", metavar="PHOTO")
    cal.add_argument("-o", "--output", type=Path, required=True, metavar="CAL.json")
    cal.add_argument("--board", default="9x6", help="inner corners, columns x rows (9x6)")
    cal.add_argument("--square-mm", type=float, default=25.0)
    watch = commands.add_parser("watch", help="the robot's pose in each frame of a camera")
    watch.add_argument("source", metavar="SOURCE", help="device:N or a video file")
    watch.add_argument("--calibration", type=Path, metavar="CAL.json")
    watch.add_argument("--frames", type=int, default=None, help="stop after this many")
    ren = commands.add_parser("render", help="a simulated overhead frame of a maze file")
    ren.add_argument("maze", type=Path, metavar="MAZE")
    ren.add_argument("output", type=Path, metavar="OUT.png")
    ren.add_argument("--robot", help="x_m,y_m,theta_rad of the robot (none: no robot)")
    ren.add_argument("--tilt-deg", type=float, default=0.0)
    ren.add_argument("--turn-deg", type=float, default=0.0)
    ren.add_argument("--sun", action="store_true", help="a sunlit patch over the maze's middle")
    ren.add_argument("--seed", type=int, default=0)
    return parser


def _extract(args: argparse.Namespace) -> None:
    gray = read_gray(args.image)
    found = extract(gray, _intrinsics(args.calibration), name=args.image.stem)
    if args.output is not None:
        args.output.write_text(write_text(found.maze))
    pose = json.loads(_pose_json(found.robot))
    print(json.dumps({"width": found.maze.width, "height": found.maze.height, **pose}))


def _pose_json(robot: Pose | None, t_s: float | None = None) -> str:
    line: dict[str, object] = {} if t_s is None else {"frame": t_s}
    if robot is None:
        line["robot"] = None
    else:
        line["robot"] = {
            "x_m": round(robot.x_m, 4),
            "y_m": round(robot.y_m, 4),
            "theta_rad": round(robot.theta_rad, 4),
            "cell": list(nearest_cell(robot.x_m, robot.y_m)),
        }
    return json.dumps(line)


def _watch(args: argparse.Namespace) -> None:
    stream = source.frames(args.source, args.frames)
    first = next(stream, None)
    if first is None:
        raise BadInputError(f"camera.source {args.source!r} gave no frame")
    found = extract(first, _intrinsics(args.calibration), name="camera")
    print(json.dumps({"width": found.maze.width, "height": found.maze.height}), flush=True)
    maze = found.maze
    area = (0.0, 0.0, maze.width * CELL_M, maze.height * CELL_M)
    locator = MarkerLocator(found.pose, found.intrinsics, ROBOT_HEIGHT_M, area)
    last = found.robot
    print(_pose_json(last, 0), flush=True)
    for k, gray in enumerate(stream, start=1):
        fix = locator.locate(gray, last)
        last = None if fix is None else fix.pose
        print(_pose_json(last, k), flush=True)


def _board(text: str) -> tuple[int, int]:
    try:
        cols, rows = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise BadInputError(f"--board {text!r} is not COLSxROWS (e.g. 9x6)") from None
    if cols < 2 or rows < 2:
        raise BadInputError(f"--board {text!r} needs at least 2x2 inner corners")
    return cols, rows


def _render(args: argparse.Namespace) -> None:
    shipped = compose_run()  # the shipped camera and robot (conf/camera, conf/robot)
    cfg = shipped.camera
    maze = load_maze_file(args.maze, camera=cfg)
    cfg.mount.tilt_rad = math.radians(args.tilt_deg)
    cfg.mount.turn_rad = math.radians(args.turn_deg)
    if args.sun:
        cfg.scene.sun_gain = 1.5
        cfg.scene.sun_x_m, cfg.scene.sun_y_m = maze.width * 0.092, maze.height * 0.092
    robot = None
    if args.robot:
        try:
            x_m, y_m, theta = (float(v) for v in args.robot.split(","))
        except ValueError:
            raise BadInputError(f"--robot {args.robot!r} is not x_m,y_m,theta_rad") from None
        robot = Pose(x_m, y_m, theta)
    body = shipped.robot
    size = (body.body_length_m, body.body_width_m, body.body_height_m)
    frame = KitRenderer(maze, cfg, size).render(robot, np.random.default_rng(args.seed))
    if not cv2.imwrite(str(args.output), frame):
        raise BadInputError(f"cannot write '{args.output}'")


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "extract":
            _extract(args)
        elif args.command == "overlay":
            gray = read_gray(args.image)
            found = extract(gray, _intrinsics(args.calibration), name=args.image.stem)
            if not cv2.imwrite(str(args.output), overlay.draw(gray, found)):
                raise BadInputError(f"cannot write '{args.output}'")
        elif args.command == "calibrate":
            photos = [read_gray(p) for p in args.images]
            result = calibration.calibrate(photos, _board(args.board), args.square_mm / 1000)
            calibration.save(result, args.output)
            print(f"{result.views} views, reprojection error {result.rms_px:.3f} px")
        elif args.command == "watch":
            _watch(args)
        else:
            _render(args)
    except BadInputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the reader went away (``... watch device:0 | head``)
        sys.stderr.close()
        return 0
    except OSError as e:
        print(f"error: {e.filename or ''}: {e.strerror or e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
