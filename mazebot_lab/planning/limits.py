"""Running a planner program in a child process under a wall-clock, CPU and memory limit.

What the limits protect against: a planner that loops, sleeps, crashes, exits, eats memory
(where the platform has ``resource.RLIMIT_AS``), starts threads or children that outlive it,
or prints without end. What they do not: this is no security sandbox. The program runs as
the user, with the user's files and network; a hostile program can do whatever the user can.
"""

from __future__ import annotations

import contextlib
import math
import os
import selectors
import signal
import subprocess
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

try:
    import resource
except ImportError:  # not on Windows: the wall-clock limit alone holds there
    resource = None  # type: ignore[assignment]

# What the planner prints (stderr, and a student's print()) is kept up to this size.
MAX_OUTPUT_BYTES = 1 << 20
_READ_BYTES = 1 << 16
_CPU_GRACE_S = 1  # the CPU limit is the wall limit rounded up plus this (interpreter start)


@dataclass(frozen=True)
class Limits:
    timeout_s: float  # wall clock per call; the CPU limit is derived from it
    memory_limit_mb: int | None  # address space of the child; None: no limit


@dataclass(frozen=True)
class Outcome:
    """How the child ended: its reply (stdout), and why it failed if it did."""

    stdout: bytes
    returncode: int | None  # None when it was killed for the time limit
    failure: str | None  # None: it exited 0 within the limits
    output_tail: str  # its last line of stderr, for the reason of a failure


def _limit_child(limits: Limits) -> Callable[[], None]:
    def apply() -> None:  # runs in the child, between fork and exec
        if resource is None:
            return
        cpu_s = math.ceil(limits.timeout_s) + _CPU_GRACE_S
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_s, cpu_s + 1))
        if limits.memory_limit_mb is not None:
            size = limits.memory_limit_mb << 20
            resource.setrlimit(resource.RLIMIT_AS, (size, size))

    return apply


def _kill_group(proc: subprocess.Popen[bytes]) -> None:
    """The child and whatever it started (its own session): all of them, now."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)


def run_limited(
    argv: Sequence[str],
    request: bytes,
    limits: Limits,
    max_stdout_bytes: int,
    cwd: Path,
    output_path: Path | None,
    env: dict[str, str] | None = None,
) -> Outcome:
    """Run ``argv`` with ``request`` on stdin; its stderr goes to ``output_path`` (bounded),
    and a reply longer than ``max_stdout_bytes`` is refused."""
    out = bytearray()
    kept = 0
    tail = b""
    timed_out = too_long = False
    log = output_path.open("ab") if output_path is not None else None
    try:
        with tempfile.TemporaryFile() as stdin:
            stdin.write(request)
            stdin.seek(0)
            try:
                proc = subprocess.Popen(
                    list(argv),
                    stdin=stdin,
                    stdout=subprocess.PIPE,
                    stderr=subprocess.PIPE,
                    cwd=cwd,
                    env=env,
                    start_new_session=True,
                    preexec_fn=_limit_child(limits),
                )
            except OSError as exc:
                return Outcome(b"", None, f"cannot start {argv[0]!r}: {exc.strerror}", "")
        deadline = time.monotonic() + limits.timeout_s
        assert proc.stdout is not None and proc.stderr is not None
        with selectors.DefaultSelector() as selector:
            selector.register(proc.stdout, selectors.EVENT_READ)
            selector.register(proc.stderr, selectors.EVENT_READ)
            while selector.get_map() and not (timed_out or too_long):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    timed_out = True
                    break
                for key, _ in selector.select(remaining):
                    chunk = os.read(key.fd, _READ_BYTES)
                    if not chunk:
                        selector.unregister(key.fileobj)
                    elif key.fileobj is proc.stdout:
                        out += chunk
                        too_long = len(out) > max_stdout_bytes
                    else:
                        tail = (tail + chunk)[-_READ_BYTES:]
                        if log is not None and kept < MAX_OUTPUT_BYTES:
                            log.write(chunk[: MAX_OUTPUT_BYTES - kept])
                            kept += min(len(chunk), MAX_OUTPUT_BYTES - kept)
        if not (timed_out or too_long):
            try:  # the pipes are closed; give it what is left of its time to exit
                proc.wait(max(deadline - time.monotonic(), 0.0))
            except subprocess.TimeoutExpired:
                timed_out = True
        _kill_group(proc)  # children it left behind go too
        proc.wait()
        proc.stdout.close()
        proc.stderr.close()
    finally:
        if log is not None:
            log.close()
    last_line = _last_line(tail)
    if timed_out:
        return Outcome(bytes(out), None, f"took longer than {limits.timeout_s:g} s", last_line)
    if too_long:
        return Outcome(b"", None, f"replied with more than {max_stdout_bytes} bytes", last_line)
    return Outcome(bytes(out), proc.returncode, _exit_failure(proc.returncode), last_line)


def _exit_failure(returncode: int) -> str | None:
    if returncode == 0:
        return None
    if returncode > 0:
        return f"exited with status {returncode}"
    signum = -returncode
    if signum == signal.SIGXCPU:
        return "exceeded its CPU time limit"
    try:
        name = signal.Signals(signum).name
    except ValueError:
        name = f"signal {signum}"
    return f"was killed by {name}"


def _last_line(tail: bytes) -> str:
    lines = [line.strip() for line in tail.decode(errors="replace").splitlines() if line.strip()]
    return lines[-1][:200] if lines else ""
