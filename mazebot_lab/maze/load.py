"""Loading a maze from a file or from a maze config, validated against the kit's rules."""

from __future__ import annotations

from pathlib import Path

from mazebot_lab.camera.photo import IMAGE_EXTENSIONS, maze_from_photo
from mazebot_lab.config.schema import MazeConfig, OverheadCameraConfig
from mazebot_lab.errors import ConfigError, MazeFormatError
from mazebot_lab.maze.maz_format import parse_maz
from mazebot_lab.maze.model import Maze
from mazebot_lab.maze.num_format import parse_num
from mazebot_lab.maze.text_format import POSTS, parse_text

FORMATS = ("text", "num", "maz")
# A 2048 x 2048 maze in the text format is about 34 MB; anything far larger is not a maze.
MAX_FILE_BYTES = 64 * 2**20
EXTENSIONS = {".txt": "text", ".map": "text", ".num": "num", ".maz": "maz"}
# Names a maze config carries when it does not name the maze itself: the schema default and
# the `file` and `image` options' own names. A maze read from a path then takes the file's stem.
PLACEHOLDER_NAMES = frozenset({MazeConfig().name, "file", "image"})


def _sniff(data: bytes, path: Path) -> str:
    """The format of a file whose extension does not tell it."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = None
    is_text = text is not None and all(c.isprintable() or c in "\t\r\n" for c in text)
    if not is_text:
        if len(data) == 256:
            return "maz"
    elif text is not None:
        first = text.lstrip()[:1]
        if first and first in POSTS:
            return "text"
        if first.isdigit():
            return "num"
    raise MazeFormatError(
        f"cannot tell the format of maze file '{path}' (extension {path.suffix!r}, "
        f"known: {', '.join(EXTENSIONS)}): set the format to one of {', '.join(FORMATS)}"
    )


def _decode_text(data: bytes, path: Path) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        raise MazeFormatError(
            f"maze file '{path}' is not UTF-8 text: byte 0x{data[err.start]:02x} "
            f"at offset {err.start}"
        ) from None


def load_maze_file(
    path: str | Path,
    format: str = "auto",
    byte_order: str = "auto",
    name: str | None = None,
    camera: OverheadCameraConfig | None = None,
) -> Maze:
    """Read a maze file (.txt/.map text, .num, 256-byte .maz) and check that it is closed.

    ``format`` is ``auto`` (by extension, else by content; a photo by its image extension)
    or one of text, num, maz;
    ``byte_order`` applies to .maz only. The maze's name is ``name`` or the file's stem. A
    photo is read through ``camera``'s lens (the run's ``camera`` config).
    """
    path = Path(path)
    if format != "auto" and format not in FORMATS:
        raise MazeFormatError(f"maze format {format!r} is not one of auto, {', '.join(FORMATS)}")
    if not path.exists():
        raise MazeFormatError(f"maze file not found: '{path}'")
    if not path.is_file():
        kind = "a directory" if path.is_dir() else "not a regular file"
        raise MazeFormatError(f"maze file '{path}' is {kind}, expected a file")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise MazeFormatError(
                f"maze file '{path}' is {size} bytes, more than the {MAX_FILE_BYTES} a maze "
                "file can be"
            )
        data = path.read_bytes()
    except OSError as err:
        raise MazeFormatError(f"cannot read maze file '{path}': {err.strerror}") from None

    if format == "auto" and path.suffix.lower() in IMAGE_EXTENSIONS:
        if camera is None:
            raise MazeFormatError(f"maze photo '{path}': no camera config to read it with")
        return maze_from_photo(data, path, name or path.stem, camera)  # an overhead photo
    if format == "auto":
        format = EXTENSIONS.get(path.suffix.lower()) or _sniff(data, path)
    maze_name = name or path.stem
    if format == "maz":
        maze = parse_maz(data, maze_name, byte_order)
    elif format == "num":
        maze = parse_num(_decode_text(data, path), maze_name)
    else:
        maze = parse_text(_decode_text(data, path), maze_name)
    maze.validate()
    return maze


def load_maze(cfg: MazeConfig, base_dir: Path, camera: OverheadCameraConfig | None = None) -> Maze:
    """The maze a config describes: its inline ``layout`` or the file at ``path``.

    A relative path is taken from ``base_dir``; a photo is read through ``camera``'s lens.
    The maze is checked to be closed.
    """
    if cfg.layout is not None and cfg.path is None:
        maze = parse_text(cfg.layout, cfg.name)
        maze.validate()
        return maze
    if cfg.path is not None and cfg.layout is None:
        path = Path(cfg.path).expanduser()
        if not path.is_absolute():
            path = base_dir / path
        name = None if cfg.name in PLACEHOLDER_NAMES else cfg.name
        return load_maze_file(path, cfg.format, cfg.byte_order, name, camera)
    got = "both" if cfg.layout is not None else "neither"
    raise ConfigError(
        f"maze {cfg.name!r}: set exactly one of maze.layout (inline text) and "
        f"maze.path (a maze file); got {got}"
    )
