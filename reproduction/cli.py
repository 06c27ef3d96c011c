"""Run the whole pipeline of the paper (3D single rod, calibration, collective runs) and write its report and claims."""
from __future__ import annotations

import argparse
import contextlib
import os
import sys

from reduced2d.drive_table import CalibrationError
from rods_common.cli import error_line, flags, json_text, strict
from rods_common.files import check_output
from reduced2d.params import ParameterError

from . import pipeline, plan as plans


def _parser():
    p = argparse.ArgumentParser(prog="rods-reproduce", description=__doc__)
    p.add_argument("--out", required=True, help="output folder (a rerun continues what it holds)")
    p.add_argument("--quick", action="store_true",
                   help="smaller and shorter runs (about 15 minutes on two cores) instead of the paper's")
    p.add_argument("--plan", default=None,
                   help="a plan as JSON (for example an edited plan.json of an earlier run) instead of "
                        "the full or --quick one")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: all cores)")
    p.add_argument("--scheduler", default=None, help="address of a dask.distributed scheduler to run on")
    p.add_argument("--overwrite", action="store_true", help="replace the results of another plan in --out")
    p.add_argument("--json", action="store_true", help="print the claims as JSON")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    return strict(p)


@contextlib.contextmanager
def _executors(args):
    """(3D executor, 2D executor): dask's client executor for both if --scheduler, else local
    processes (the 3D ones fresh for every world, as pybullet settings are process-wide);
    all closed on exit."""
    from rods_common.executors import executor
    if args.scheduler:
        with executor(scheduler=args.scheduler) as ex:
            yield ex, ex
        return
    with executor(args.workers, fresh=True) as ex3, executor(args.workers) as ex2:
        yield ex3, ex2


def run(args) -> list:
    """The pipeline on the plan the flags choose; returns the claims."""
    if args.workers is not None and args.workers < 1:
        raise ParameterError(f"--workers must be >= 1 (got {args.workers})")
    if args.plan and args.quick:
        raise ParameterError("--plan and --quick exclude each other")
    plan = plans.load(args.plan) if args.plan else plans.PLANS["quick" if args.quick else "full"]()
    try:
        check_output(args.out, "--out", folder=True)
    except ValueError as err:
        raise ParameterError(str(err)) from None
    pipeline.prepare(args.out, plan, args.overwrite)
    with _executors(args) as (ex3, ex2):
        return pipeline.reproduce(args.out, plan, ex3, ex2, progress=not args.no_progress)


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    try:
        found = run(args)
    except KeyboardInterrupt:
        print("rods-reproduce: interrupted; every finished step is kept and a rerun resumes", file=sys.stderr)
        return 130
    except (ParameterError, CalibrationError, FileExistsError, ValueError, OSError) as err:
        print(f"rods-reproduce: error: {error_line(err, flags(parser))}", file=sys.stderr)
        return 2
    if args.json:
        print(json_text(found))
    else:
        for c in found:
            mark = {True: "holds", False: "fails", None: "n/a"}[c["holds"]]
            print(f"{mark:>6}  {c['claim']}")
        print(f"report: {os.path.join(args.out, 'report.md')}")
    return 0
