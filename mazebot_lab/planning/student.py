"""Loading a student's planner routine from planner.entry: PATH.py:function or module:function.

A file entry is loaded on its own under a fresh module name, so two students' files with the
same name never share a module; its directory is not put on sys.path.
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
import inspect
import itertools
import re
import sys
import traceback
from pathlib import Path
from types import ModuleType
from typing import cast

from mazebot_lab.errors import PlannerLoadError
from mazebot_lab.planning.adjacency import PlanFn

_module_numbers = itertools.count()


def load_entry(entry: str, base_dir: Path) -> PlanFn:
    """The routine named by ``entry``; a relative file path is taken from ``base_dir``."""
    source, sep, name = entry.rpartition(":")
    if not sep or not source or not name:
        raise _error(entry, "expected PATH.py:function or module:function")
    if not name.isidentifier():
        raise _error(entry, f"{name!r} is not a function name")
    if source.endswith(".py") or "/" in source or "\\" in source:
        module, kind = _load_file(entry, base_dir / source), "file"
    else:
        module, kind = _import_module(entry, source, base_dir), "module"
    return _routine(entry, module, name, kind)


def _error(entry: str, what: str) -> PlannerLoadError:
    return PlannerLoadError(f"planner entry {entry!r}: {what}")


def describe_exception(exc: BaseException) -> str:
    """'ZeroDivisionError: division by zero', on one line whatever the message holds."""
    return f"{type(exc).__name__}: {' '.join(str(exc).split()) or '(no message)'}"


def where_raised(exc: BaseException) -> str:
    """' (my_plan.py line 7)': the innermost frame of the traceback outside mazebot_lab and
    the installed libraries, so the student's own line; '' when there is none."""
    package_dir = str(Path(__file__).resolve().parents[1])
    libraries = tuple({sys.prefix, sys.base_prefix, sys.exec_prefix})
    found = ""
    for frame, line in traceback.walk_tb(exc.__traceback__):
        file = str(Path(frame.f_code.co_filename).resolve())
        if not file.startswith((package_dir, *libraries)) and not file.startswith("<"):
            found = f" ({Path(file).name} line {line})"
    return found


def _load_file(entry: str, path: Path) -> ModuleType:
    if not path.is_file():
        raise _error(entry, f"file {path} not found")
    stem = re.sub(r"\W", "_", path.stem)
    module_name = f"mazebot_student_{next(_module_numbers)}_{stem}"
    spec = importlib.util.spec_from_file_location(module_name, path)
    if spec is None or spec.loader is None:
        raise _error(entry, f"{path} is not a Python file (expected PATH.py)")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module  # dataclasses and pickling look modules up here
    try:
        spec.loader.exec_module(module)
    except SyntaxError as exc:
        del sys.modules[module_name]
        raise _error(entry, f"syntax error in {path.name} line {exc.lineno}: {exc.msg}") from None
    except (Exception, SystemExit) as exc:
        del sys.modules[module_name]
        raise _error(entry, f"importing {path.name} raised {describe_exception(exc)}") from exc
    return module


def _import_module(entry: str, source: str, base_dir: Path) -> ModuleType:
    if not all(part.isidentifier() for part in source.split(".")):
        raise _error(entry, f"{source!r} is neither a PATH.py file nor a module name")
    try:
        return importlib.import_module(source)
    except ModuleNotFoundError as exc:
        if exc.name is not None and (source == exc.name or source.startswith(exc.name + ".")):
            file = f"{source.replace('.', '/')}.py"
            hint = f" (for the file, write {file}:{entry.rpartition(':')[2]})"
            found = (base_dir / file).is_file()
            raise _error(entry, f"no module named {exc.name!r}{hint if found else ''}") from None
        raise _error(entry, f"importing {source} raised {describe_exception(exc)}") from exc
    except SyntaxError as exc:
        where = Path(exc.filename).name if exc.filename else source
        raise _error(entry, f"syntax error in {where} line {exc.lineno}: {exc.msg}") from None
    except (Exception, SystemExit) as exc:
        raise _error(entry, f"importing {source} raised {describe_exception(exc)}") from exc


def _routine(entry: str, module: ModuleType, name: str, kind: str) -> PlanFn:
    if not hasattr(module, name):
        callables = [k for k, v in vars(module).items() if callable(v) and not k.startswith("_")]
        close = difflib.get_close_matches(name, callables, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise _error(entry, f"{kind} has no function {name!r}{hint}")
    routine = getattr(module, name)
    if not callable(routine):
        raise _error(entry, f"{name!r} is a {type(routine).__name__}, not a function")
    try:
        signature = inspect.signature(routine)
    except (TypeError, ValueError):
        signature = None  # some builtins have none; the call itself will tell
    if signature is not None:
        try:
            signature.bind(None, 0, 0)
        except TypeError:
            raise _error(
                entry,
                f"{name}{signature} cannot be called as {name}(adjacency, start, target)",
            ) from None
    return cast(PlanFn, routine)
