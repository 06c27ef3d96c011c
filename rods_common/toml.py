"""Configuration files: one TOML reader for every command."""
from __future__ import annotations

import tomllib


def load_tables(path, allowed) -> dict:
    """The tables of the TOML file at ``path``, each a dict; ValueError with one line naming
    the file if it is missing, a folder, not TOML, or holds a table not in ``allowed`` (or a
    value that is not a table at the top level)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"config file {path} does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"config file {path} is a folder") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"config file {path} is not valid TOML: {err}") from None
    for table in data:
        if table not in allowed:
            names = ", ".join(f"[{t}]" for t in allowed)
            raise ValueError(f"unknown table [{table}] in {path} (allowed: {names})")
        if not isinstance(data[table], dict):
            raise ValueError(f"{table} in {path} must be a table")
    return data
