"""Run logs: MCAP files of JSON messages with JSON Schemas, pandas-friendly.

``Recorder`` writes one (log time = sim time in ns), ``load_log`` / ``load_topic`` read
topics into DataFrames, ``recover`` repairs a log whose run was killed.
"""

from mazebot_lab.logs.errors import LogError
from mazebot_lab.logs.loader import (
    LogInfo,
    LogReader,
    load_log,
    load_topic,
    read_info,
    read_metadata,
    require_mazebot_log,
)
from mazebot_lab.logs.recorder import Recorder, git_commit, install_signal_close
from mazebot_lab.logs.recover import RecoverReport, recover
from mazebot_lab.logs.topics import TOPICS, Topic

__all__ = [
    "TOPICS",
    "LogError",
    "LogInfo",
    "LogReader",
    "Recorder",
    "RecoverReport",
    "Topic",
    "git_commit",
    "install_signal_close",
    "load_log",
    "load_topic",
    "read_info",
    "read_metadata",
    "recover",
    "require_mazebot_log",
]
