"""The four commands read their options alike: every option explained, none abbreviated."""
import importlib

import pytest

from rods_common.cli import options_without_help, subparsers

COMMANDS = {"rods-bounce": "bouncing3d.cli", "rods-calibrate": "calibration.cli",
            "rods-collective": "reduced2d.cli", "rods-reproduce": "reproduction.cli"}


def parser(module):
    m = importlib.import_module(module)
    return m.build_parser() if hasattr(m, "build_parser") else m._parser()


@pytest.mark.parametrize("module", COMMANDS.values())
def test_every_option_of_every_subcommand_has_help(module):
    assert options_without_help(parser(module)) == []


@pytest.mark.parametrize("module", COMMANDS.values())
def test_no_option_may_be_abbreviated(module):
    assert all(not p.allow_abbrev for p in subparsers(parser(module)))


def test_an_abbreviation_is_refused_and_the_declared_alias_taken():
    p = parser("bouncing3d.cli")
    with pytest.raises(SystemExit):
        p.parse_args(["sweep", "--out", "x.h5", "--aspect-rat", "3"])
    assert p.parse_args(["sweep", "--out", "x.h5", "--aspect", "3"]).aspect_ratio == 3.0
    assert p.parse_args(["wall", "--gamma", "2", "--out", "x.h5", "--aspect", "3"]).aspect_ratio == 3.0


def test_json_is_strict_json_with_nan_as_null():
    import json
    import numpy as np
    from rods_common.cli import json_text
    text = json_text({"a": float("nan"), "b": [np.float64(1.5), np.inf], "c": np.arange(2), "d": np.int64(3)})
    assert json.loads(text) == {"a": None, "b": [1.5, None], "c": [0, 1], "d": 3}


def test_an_interrupt_exits_130_and_bad_input_2_in_one_line(capsys):
    from rods_common.cli import guarded

    def interrupted():
        raise KeyboardInterrupt

    def bad():
        raise ValueError("--n must be >= 1\n(and more lines)")

    def refused():
        raise FileNotFoundError(2, "No such file or directory", "/no/such.h5")
    assert guarded("rods-x run", interrupted) == 130
    assert guarded("rods-x run", bad) == 2
    assert guarded("rods-x run", refused) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[1] == "rods-x run: error: --n must be >= 1"
    assert err[2] == "rods-x run: error: /no/such.h5: No such file or directory"


@pytest.mark.parametrize("module", COMMANDS.values())
def test_one_spelling_of_the_aspect_ratio_and_of_time(module):
    """Every aspect-ratio option is --aspect-ratio (with --aspect as its declared alias) and
    --t-end (time in t0) belongs to rods-collective run and resume only."""
    for name, p in _named_subparsers(parser(module)):
        for action in p._actions:
            flags = set(action.option_strings)
            if flags & {"--aspect", "--aspect-ratio"}:
                assert "--aspect-ratio" in flags, (name, flags)
            if "--t-end" in flags:
                assert module == "reduced2d.cli" and name in ("run", "resume"), (module, name)


def _named_subparsers(p, name=""):
    import argparse
    yield name, p
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub, sp in action.choices.items():
                yield from _named_subparsers(sp, sub)


def test_a_library_names_the_parameter_and_the_command_prints_its_flag(capsys):
    """Libraries name the parameter an error is about; each command prints its own flag."""
    from reduced2d.cli import main as collective
    from reduced2d.window import analysis_window
    from rods_common.cli import error_line, flags
    with pytest.raises(ValueError, match=r"^from_time must be within the run"):
        analysis_window([0.0, 1.0, 2.0, 3.0], -5.0, None)
    assert flags(parser("reduced2d.cli"))["from_time"] == "--from-time"
    assert error_line(ValueError("n_rods=0 is bad"), {"n_rods": "--n"}) == "--n (n_rods)=0 is bad"
    assert error_line(ValueError("t_end is bad"), {"t_end": "--t-end"}) == "--t-end is bad"
    assert error_line(ValueError("the n_rods are bad"), {"n_rods": "--n"}) == "the n_rods are bad"
    assert collective(["run", "--n", "0", "--no-figures", "--no-progress"]) == 2
    assert capsys.readouterr().err.strip() == "rods-collective run: error: --n (n_rods) must be in [1, inf] (got 0)"


@pytest.mark.parametrize("experiment, required", [("wall", ["--gamma", "2"]), ("collide", ["--gamma", "2"])])
def test_the_twins_of_an_experiment_share_their_options_and_defaults(experiment, required):
    """rods-bounce and rods-collective read the shared options of the wall and collision
    experiments alike (rods_common.cli.twin_options): same flags, same defaults."""
    three = parser("bouncing3d.cli").parse_args([experiment, *required, "--out", "x.h5"])
    two = parser("reduced2d.cli").parse_args([experiment, *required])
    shared = {"wall": ("angles", "seeds", "duration", "distance_l"),
              "collide": ("angles", "pairs", "duration", "separation_l")}[experiment]
    assert {k: getattr(three, k) for k in shared} == {k: getattr(two, k) for k in shared}
