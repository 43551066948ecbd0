"""Readers and writers. Every file enginelab writes is written atomically."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import threading
from pathlib import Path

import yaml

from ..errors import ParameterError, Problem


class _UniqueKeyLoader(yaml.SafeLoader):
    """YAML's safe loader, refusing a key written twice in one mapping (YAML says keys are unique;
    PyYAML would keep the last silently)."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is written twice",
                                                        key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def load_yaml(text: str):
    """The data of a YAML text (safe types only); a key written twice raises ``yaml.YAMLError``."""
    return yaml.load(text, Loader=_UniqueKeyLoader)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write(path: str | Path, data: bytes | str) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename,
    so that a reader never sees a half-written file and an interrupted run leaves no debris."""
    path = Path(path)
    with _WRITING:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as handle:
                handle.write(data.encode() if isinstance(data, str) else data)
            os.chmod(tmp, 0o666 & ~_umask())  # as a file opened for writing would be, not mkstemp's 0600
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
    return path


#: folders no result belongs in (device files, the kernel's views)
_SYSTEM_FOLDERS = (Path("/dev"), Path("/proc"), Path("/sys"))


def check_output_place(parent: Path, name: str, overwrite: bool, option: str = "--out") -> list:
    """Problems with writing the run folder ``parent/name``: a parent that is a file or a device,
    one that cannot be written, or a run folder that exists (unless ``overwrite``)."""
    parent = Path(parent)
    resolved = parent.resolve()
    if any(resolved == folder or folder in resolved.parents for folder in _SYSTEM_FOLDERS):
        return [Problem(option, str(parent), "is a device or system folder; results need an ordinary folder")]
    if parent.exists() and not parent.is_dir():
        return [Problem(option, str(parent), "is a file (or a device), not a folder")]
    existing = next(p for p in (resolved, *resolved.parents) if p.exists())
    if not existing.is_dir():
        return [Problem(option, str(parent), f"cannot be made: {existing} is a file")]
    if not os.access(existing, os.W_OK | os.X_OK):
        return [Problem(option, str(parent), f"cannot be written ({existing}: permission denied)")]
    target = parent / name
    if target.exists() and not overwrite:
        return [Problem(option, str(parent), f"already holds the results {name}/ of an earlier run; give "
                        "--overwrite to replace them, or another --out")]
    if target.exists() and not target.is_dir():
        return [Problem(option, str(parent), f"holds a file {name}, where the run folder {name}/ belongs")]
    return []


@contextlib.contextmanager
def run_folder(parent: str | Path, name: str, overwrite: bool = False, option: str = "--out"):
    """The folder ``parent/name`` of one run, written as one unit: the run writes into a staging
    folder beside it, which replaces the old folder (with ``overwrite``) only once the run has
    finished, so that no folder mixes the files of two runs and a failed run leaves the old results
    as they were. The place is checked on entry, before the run: a ParameterError names the problem."""
    parent = Path(parent)
    if problems := check_output_place(parent, name, overwrite, option):
        raise ParameterError(problems)
    made = [p for p in (parent, *parent.parents) if not p.exists()]
    parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=parent, prefix=f".{name}.", suffix=".partial"))
    _UNFINISHED.add(staging)
    try:
        yield staging
        with _WRITING:
            os.chmod(staging, 0o777 & ~_umask())
            target = parent / name
            if target.exists():
                aside = Path(tempfile.mkdtemp(dir=parent, prefix=f".{name}.", suffix=".replaced"))
                os.replace(target, aside / name)
                os.replace(staging, target)
                shutil.rmtree(aside)
            else:
                os.replace(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        for folder in made:  # the folders made for a run that did not finish, if they stayed empty
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise
    finally:
        _UNFINISHED.discard(staging)


#: the staging folders of the runs now being written
_UNFINISHED: set[Path] = set()
#: held while a file is written or a run folder is put in place; for good once unfinished runs are
#: discarded, so that no write can bring back a folder just removed
_WRITING = threading.Lock()


def discard_unfinished() -> None:
    """Remove the staging folders of unfinished runs, for a process about to end at once (from
    another thread than the one writing): a write under way finishes first, and any later write
    waits until the process has ended."""
    _WRITING.acquire()
    for staging in list(_UNFINISHED):
        shutil.rmtree(staging, ignore_errors=True)
