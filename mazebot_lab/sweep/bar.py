"""A sweep's progress bar on a terminal: jobs finished of the total, and the success rate.

The bar lives in the sweep's own process and counts the job directories' ``summary.json``
files (as ``sweep_progress`` does), so it moves for jobs that end in this process (Hydra's
basic launcher) and in worker processes (joblib) alike. While it is shown it also writes the
``[done/total] ...`` lines, above itself, and this process's prints and log lines go above it
too; without a terminal there is no bar and the jobs print their lines as before.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
from pathlib import Path
from typing import IO, Any

from tqdm import tqdm

from mazebot_lab.sweep.progress import Progress, sweep_progress

POLL_S = 0.5  # how often the sweep directory is counted while the bar is shown
# Set while a bar is shown: the jobs (in this process or in workers started after it) leave
# their progress lines to the bar.
BAR_ENV = "MAZEBOT_LAB_SWEEP_BAR"


def bar_is_shown() -> bool:
    return os.environ.get(BAR_ENV) == "1"


class SweepBar:
    """The bar of the sweep in ``sweep_dir`` (``total`` jobs, None: not known in advance),
    drawn on ``stream`` (stderr) when that is a terminal; ``close`` ends it."""

    def __init__(self, sweep_dir: Path, total: int | None, stream: IO[str] | None = None) -> None:
        self._dir = sweep_dir
        self._stdout, self._stderr = sys.stdout, sys.stderr
        self._bar = tqdm(
            total=total,
            unit="job",
            desc="sweep",
            file=stream or self._stderr,
            disable=None,  # None: only on a terminal
            leave=True,
            dynamic_ncols=True,
            bar_format="{desc}: {n}/{total} jobs |{bar}| [{elapsed}<{remaining}]{postfix}",
        )
        self._last_done = -1
        self._lock = threading.RLock()  # the bar and the lines above it, one writer at a time
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._streams: list[tuple[logging.StreamHandler[Any], IO[str]]] = []
        if not self.shown:
            return
        os.environ[BAR_ENV] = "1"
        # This process's prints and log lines go above the bar, not through it: the streams,
        # and the console handlers already writing to them, clear it and draw it again.
        sys.stdout = AboveBar(self._stdout, self._bar, self._lock)
        sys.stderr = AboveBar(self._stderr, self._bar, self._lock)
        for handler in logging.getLogger().handlers:
            if isinstance(handler, logging.StreamHandler) and handler.stream in (
                self._stdout,
                self._stderr,
            ):
                self._streams.append((handler, handler.stream))
                handler.setStream(sys.stdout if handler.stream is self._stdout else sys.stderr)
        self._thread = threading.Thread(target=self._poll, name="sweep-bar", daemon=True)
        self._thread.start()

    @property
    def shown(self) -> bool:
        return not self._bar.disable

    def _poll(self) -> None:
        while not self._stop.wait(POLL_S):
            self.update()

    def update(self) -> Progress:
        """Count the finished jobs; move the bar and write the line when the count changed."""
        progress = sweep_progress(self._dir)
        with self._lock:
            self._show(progress)
        return progress

    def _show(self, progress: Progress) -> None:
        if progress.done != self._last_done:
            self._last_done = progress.done
            self._bar.n = progress.done
            if progress.done:
                self._bar.set_postfix_str(postfix(progress), refresh=False)
                print(progress.line(), file=sys.stdout, flush=True)  # above the bar
        self._bar.refresh()  # each count: drawn again after a worker's lines

    def forget(self) -> None:
        """In a process forked from the one that shows the bar: write to the streams the
        bar found, and leave the bar, its thread and its lock to that process."""
        sys.stdout, sys.stderr = self._stdout, self._stderr
        for handler, stream in self._streams:
            handler.setStream(stream)
        self._thread = None

    def close(self) -> None:
        if self._thread is None:
            self._bar.close()
            return
        self._stop.set()
        self._thread.join()
        self._thread = None
        self.update()  # the jobs that ended since the last count
        self._bar.close()
        # the streams as they were before the bar
        sys.stdout, sys.stderr = self._stdout, self._stderr
        for handler, stream in self._streams:
            handler.setStream(stream)
        os.environ.pop(BAR_ENV, None)


class AboveBar:
    """A text stream whose whole lines are written above the bar: the bar is cleared, the
    lines written, the bar drawn again (a partial line waits for its end)."""

    def __init__(self, stream: IO[str], bar: tqdm[Any], lock: threading.RLock) -> None:
        self._stream = stream
        self._bar = bar
        self._lock = lock
        self._pending = ""

    def write(self, text: str) -> int:
        head, newline, tail = (self._pending + text).rpartition("\n")
        self._pending = tail
        if newline:
            with self._lock:
                self._bar.clear()
                self._stream.write(head + newline)
                self._stream.flush()
                self._bar.refresh()
        return len(text)

    def flush(self) -> None:
        self._stream.flush()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)  # isatty, fileno, encoding, ...


class ClearingLines:
    """A worker's text stream while its sweep's bar is shown in another process: each line
    first clears the terminal line it starts on (the bar's), which the bar draws again."""

    CLEAR = "\r\x1b[K"

    def __init__(self, stream: IO[str]) -> None:
        self._stream = stream
        self._line_start = True

    def write(self, text: str) -> int:
        if text:
            lines = text.split("\n")
            head = [self.CLEAR + lines[0] if self._line_start and lines[0] else lines[0]]
            rest = [self.CLEAR + line if line else line for line in lines[1:]]
            self._stream.write("\n".join(head + rest))
            self._line_start = text.endswith("\n")
        return len(text)

    def flush(self) -> None:
        self._stream.flush()

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


class WorkerStreams:
    """In a worker process (joblib) while the sweep's bar is shown by the parent: this
    process's prints and console log lines clear the bar's line before they are written."""

    def __init__(self) -> None:
        self._saved: tuple[IO[str], IO[str]] | None = None
        self._handlers: list[tuple[logging.StreamHandler[Any], IO[str]]] = []

    def enter(self) -> None:
        if self._saved is not None or not sys.stderr.isatty():
            return
        self._saved = (sys.stdout, sys.stderr)
        wrapped = {id(s): ClearingLines(s) for s in self._saved}
        sys.stdout, sys.stderr = (wrapped[id(s)] for s in self._saved)
        for handler in logging.getLogger().handlers + [
            h for logger in _named_loggers() for h in logger.handlers
        ]:
            if isinstance(handler, logging.StreamHandler) and id(handler.stream) in wrapped:
                self._handlers.append((handler, handler.stream))
                handler.setStream(wrapped[id(handler.stream)])

    def exit(self) -> None:
        if self._saved is None:
            return
        sys.stdout, sys.stderr = self._saved
        for handler, stream in self._handlers:
            handler.setStream(stream)
        self._saved, self._handlers = None, []


def _named_loggers() -> list[logging.Logger]:
    return [
        logger
        for logger in logging.Logger.manager.loggerDict.values()
        if isinstance(logger, logging.Logger) and logger.handlers
    ]


def postfix(progress: Progress) -> str:
    """``6 reached (86 %)``, or ``3 planned`` for a dry sweep, and the errors."""
    line = progress.line()
    return line.split("] ", 1)[1] if "] " in line else line
