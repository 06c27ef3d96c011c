"""What the four commands share in how they read their options."""
from __future__ import annotations

import argparse


def subparsers(parser: argparse.ArgumentParser):
    """Every parser under ``parser`` (itself first)."""
    out = [parser]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out += subparsers(sub)
    return out


def strict(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """``parser`` with abbreviations of long options refused in it and every subcommand (an
    option is its full name or a declared alias, never a prefix that may later mean another)."""
    for p in subparsers(parser):
        p.allow_abbrev = False
    return parser


def options_without_help(parser: argparse.ArgumentParser) -> list:
    """(command, option) of every option or argument under ``parser`` that has no help text."""
    return [(p.prog, a.option_strings[0] if a.option_strings else a.dest)
            for p in subparsers(parser) for a in p._actions
            if not isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)) and not a.help]


def _plain(value):
    """``value`` with NaN and infinities as None and numpy scalars and arrays as Python values."""
    import math
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return _plain(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(obj, indent: int = 1) -> str:
    """``obj`` as JSON, NaN and infinities as null (they are not JSON), numpy values as numbers."""
    import json
    return json.dumps(_plain(obj), indent=indent, allow_nan=False, default=str)


def flags(parser: argparse.ArgumentParser) -> dict:
    """{parameter (an option's dest): its first long flag} over ``parser`` and its subcommands."""
    out = {}
    for p in subparsers(parser):
        for action in p._actions:
            long = [o for o in action.option_strings if o.startswith("--")]
            if long and action.dest not in out:
                out[action.dest] = long[0]
    return out


def error_line(err: BaseException, flags_of=None) -> str:
    """One line for an error: the first line of its message (h5py's hold several), with the
    path a file-system error names.  Libraries name the parameter a message is about (its
    first word); with ``flags_of`` ({parameter: flag}, :func:`flags`) the command's flag is
    printed for it (and the parameter's name beside it where the two differ)."""
    import re
    where = getattr(err, "filename", None) if isinstance(err, OSError) else None
    text = (err.strerror if isinstance(err, OSError) and err.strerror else str(err)) or repr(err)
    text = text.splitlines()[0]
    if flags_of:
        text = re.sub(r"^([a-z][a-z_0-9]*)(?=[ =])", lambda m: _flag_for(m.group(1), flags_of), text)
    return f"{where}: {text}" if where and str(where) not in text else text


def _flag_for(name: str, flags_of: dict) -> str:
    """The flag of parameter ``name`` as an error prints it: the flag, with the parameter's
    own name beside it where they differ (the name a configuration file uses)."""
    flag = flags_of.get(name)
    if flag is None:
        return name
    return flag if flag[2:].replace("-", "_") == name else f"{flag} ({name})"


def guarded(prog: str, body, errors=(ValueError, OSError), flags_of=None) -> int:
    """Run ``body()``; 0 when it returns, 2 with one line on stderr for ``errors`` (bad input,
    a file-system fault; :func:`error_line` with ``flags_of``), 130 for an interrupt (what was
    written stays written)."""
    import sys
    try:
        body()
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; the files written so far are kept", file=sys.stderr)
        return 130
    except errors as err:
        print(f"{prog}: error: {error_line(err, flags_of)}", file=sys.stderr)
        return 2
    return 0


def twin_options(parser: argparse.ArgumentParser, experiment: str) -> None:
    """The options the 3D and 2D twins of the wall (``"wall"``) or collision (``"collide"``)
    experiment share, with the defaults and limits both take (rods_common.wall / .collision):
    the angles, the rods or pairs per angle, the simulated seconds of each, the release."""
    from . import collision as meet, wall as stay
    seconds = "(default %(default)s; the 2D twin converts them with its calibration's t0)"
    options = {
        "wall": (("--angles", str, "0:80:10", "angles of incidence [deg]: start:stop:step or a,b,c"),
                 ("--seeds", int, 8, f"rods per angle (1 to {stay.MAX_RODS})"),
                 ("--duration", float, 20.0, f"simulated seconds per rod {seconds}"),
                 ("--distance-l", float, stay.START_DISTANCE_L,
                  "start distance of the centres from the wall, in rod lengths")),
        "collide": (("--angles", str, "0:150:30",
                     f"approach angles [deg] (0 head on, at most {meet.MAX_ANGLE_DEG:g}): start:stop:step or a,b,c"),
                    ("--pairs", int, 8, f"pairs per angle (1 to {meet.MAX_PAIRS})"),
                    ("--duration", float, 5.0, f"simulated seconds per pair {seconds}"),
                    ("--separation-l", float, meet.SEPARATION_L,
                     "distance between the released rods' centres, in rod lengths"))}
    if experiment not in options:
        raise ValueError(f"experiment must be wall or collide (got {experiment!r})")
    for flag, kind, default, text in options[experiment]:
        parser.add_argument(flag, type=kind, default=default,
                            help=text if "%(default)s" in text else f"{text} (default %(default)s)")
