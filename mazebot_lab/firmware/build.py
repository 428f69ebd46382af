"""The control core built for the host: a shared library from ``firmware/core/*.c``.

Built with the system C compiler on first use into a cache directory, named by a hash of
the sources, the compiler and its flags (the build hash the log's metadata records), so a
changed source builds anew and parallel runs share one build. The sources ship inside the
package (``mazebot_lab.firmware.core``, the repository's ``firmware/core``).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from importlib import resources
from pathlib import Path

from mazebot_lab.errors import BadInputError

CFLAGS = ("-std=c99", "-O2", "-shared", "-fPIC", "-Wall", "-Wextra", "-Werror")
CACHE_ENV = "MAZEBOT_FIRMWARE_CACHE"  # where the built library goes (default below)
COMPILERS = ("cc", "gcc", "clang")


class FirmwareBuildError(BadInputError):
    """No C compiler, or the control core did not compile (exit status 2, one line)."""


def core_sources() -> dict[str, bytes]:
    """The control core's C sources and headers by file name."""
    root = resources.files("mazebot_lab.firmware.core")
    found = {
        entry.name: entry.read_bytes()
        for entry in root.iterdir()
        if entry.name.endswith((".c", ".h"))
    }
    if not any(name.endswith(".c") for name in found):
        raise FirmwareBuildError(f"no control core sources (*.c) in {root}")
    return dict(sorted(found.items()))


def compiler() -> str:
    """$CC, else the first of cc, gcc, clang on the PATH."""
    chosen = os.environ.get("CC")
    if chosen:
        path = shutil.which(chosen)
        if path is None:
            raise FirmwareBuildError(f"$CC {chosen!r} is not an executable on the PATH")
        return path
    for name in COMPILERS:
        path = shutil.which(name)
        if path is not None:
            return path
    raise FirmwareBuildError(
        "controller.implementation=firmware needs a C compiler to build the control core "
        f"and none was found ($CC, {', '.join(COMPILERS)}): install one (Debian: apt install "
        "gcc) or use controller.implementation=python"
    )


def _compiler_version(cc: str) -> bytes:
    try:
        done = subprocess.run([cc, "--version"], capture_output=True, timeout=30, check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise FirmwareBuildError(f"C compiler {cc!r} does not run: {e}") from None
    return done.stdout


def build_hash(sources: dict[str, bytes], cc: str) -> str:
    """sha256 over the sources, the compiler's version and the flags (hex, 16 digits)."""
    digest = hashlib.sha256()
    for name, text in sources.items():
        digest.update(name.encode() + b"\0" + text + b"\0")
    digest.update(_compiler_version(cc) + b"\0" + " ".join(CFLAGS).encode())
    return digest.hexdigest()[:16]


def cache_dir() -> Path:
    configured = os.environ.get(CACHE_ENV)
    if configured:
        return Path(configured)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "mazebot_lab" / "firmware"


def library_suffix() -> str:
    return ".dylib" if sys.platform == "darwin" else ".so"


def build_library() -> tuple[Path, str]:
    """The built library's path and build hash; compiles it unless the cache has it."""
    sources = core_sources()
    cc = compiler()
    digest = build_hash(sources, cc)
    target = cache_dir() / f"libmbcore-{digest}{library_suffix()}"
    if target.exists():
        return target, digest
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise FirmwareBuildError(f"cannot create the cache directory {target.parent}: {e}") from e
    with tempfile.TemporaryDirectory(prefix="mbcore-") as tmp:
        src = Path(tmp)
        for name, text in sources.items():
            (src / name).write_bytes(text)
        partial = target.with_name(f"{target.name}.{os.getpid()}.tmp")
        c_files = [str(src / name) for name in sources if name.endswith(".c")]
        command = [cc, *CFLAGS, "-o", str(partial), *c_files]
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise FirmwareBuildError(f"the control core's build did not run: {e}") from None
        if done.returncode != 0:
            first = (done.stderr.strip().splitlines() or ["(no output)"])[0]
            raise FirmwareBuildError(f"the control core did not compile with {cc}: {first}")
        os.replace(partial, target)  # atomic: a parallel run sees the whole library or none
    return target, digest
