"""Writing results so that a crash leaves the old file or the new one, never a torn one,
and never replacing a result unless asked."""
from __future__ import annotations

import contextlib
import json
import os


def check_output(path, flag: str, folder: bool = False) -> None:
    """ValueError naming ``flag`` unless ``path`` can be written: not empty, its parent an
    existing folder, and ``path`` itself not a folder (unless ``folder``, then not a file)."""
    if not str(path):
        raise ValueError(f"{flag} must name a {'folder' if folder else 'file'} (got an empty string)")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        what = "is a file, not a folder" if os.path.exists(parent) else "does not exist"
        raise ValueError(f"{flag}: folder {parent} {what}")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"{flag}: folder {parent} is not writable")
    if folder and os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"{flag} must be a folder; {path} is a file")
    if not folder and os.path.isdir(path):
        raise ValueError(f"{flag} must be a file; {path} is a folder")


def refuse_existing(path, overwrite: bool = False) -> None:
    """FileExistsError naming ``path`` if it exists and not ``overwrite``."""
    if os.path.exists(path) and not overwrite:
        raise FileExistsError(f"output {path} exists; pass --overwrite to replace it")


@contextlib.contextmanager
def atomic_path(path, suffix: str = ".part", fsync: bool = False):
    """Yield a temporary path beside ``path`` to write; on success it is (fsynced and)
    renamed onto ``path``, on an error removed."""
    tmp = f"{path}{suffix}"
    try:
        yield tmp
        if fsync:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def write_text(path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        fh.write(text)


def write_json(path, data, **dump_kw) -> None:
    """Write ``data`` as JSON to ``path`` atomically (``json.dump`` keywords as given)."""
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        json.dump(data, fh, **dump_kw)
