"""``cgactl study run paper | studies/<file>.toml [--out DIR] [--force] [--jobs N]
[--executor local|dask] [--scheduler ADDRESS] [--workers K] [--no-ik]``; ``cgactl study list
[FOLDER...]`` and ``cgactl study show FILE|NAME`` (:mod:`studies.study_commands`).

``paper`` runs every shipped study (``studies/*.toml``) and the paper add-ons
(:mod:`studies.paper_addons`: the IK benchmark's short run, ``--no-ik`` skips it): with
the local executor (and no ``--scheduler``) their tasks go to the cases' pool after the cases
(the printed split then counts them in ``cases``), with ``--executor dask`` to its cluster.
Cases run on the executor ``--executor`` (:mod:`studies.executors`). Finished cases are
reused on a rerun (``--force`` recomputes them); the report (tables, figures, replays,
``index.html``) is rebuilt on every run by the report writer registered under the
entry-point group ``cgactl.report_writers`` (``html``: ``reports.index.write_report``; the
study side never imports the report side); with the local executor each study's figures and
replays go to the cases' pool as soon as its cases are on disk (the plan registered under
``cgactl.report_plans``, ``html``: ``reports.report_plan.ReportPlan``), so ``cases`` in the
printed split counts them. A study file that does not validate (or does not
exist) is listed in the report with its error and the other studies still run. A second run
into the same ``--out`` waits for the first (:mod:`studies.run_lock`).

Exit status: 0 every case finished ok; 1 a case failed or is missing, or a study file did not
validate (each is listed); 2 unusable input (``--jobs``, ``--out``, ``--case-fn``, two studies
with one name) or a Dask scheduler that does not answer or is lost mid-run (one line; Dask's own
log is in ``<out>/dask.log``); 130 interrupted (finished cases are kept; rerun to resume). Also
runnable as ``python -m studies.cli``.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # one BLAS thread per process: results do not depend on it

from cgactl.errors import CgaError  # noqa: E402
from cgactl.registry import Registry  # noqa: E402
from cgactl.robots.moved import moved_hint  # noqa: E402
from cgactl.studies import shipped_study_files  # noqa: E402
from cgactl.studies.errors import CaseFunctionError, OutputDirError, StudySpecError  # noqa: E402
from cgactl.studies.executors import (  # noqa: E402
    EXECUTORS,
    ExecutorOptions,
    executor_session,
    make_executor,
    unused_options,
)
from cgactl.studies.paper_addons import PAPER_ADDONS, AddonContext, AddonResult, AddonWork  # noqa: E402
from cgactl.studies.run_lock import output_lock, prepare_output_dir  # noqa: E402
from cgactl.studies.runner import CaseFn, SideTask, StudyOutcome, run_studies  # noqa: E402
from cgactl.studies.spec import StudySpec, load_study, study_name_key  # noqa: E402

DEFAULT_OUT = Path("reports") / "out"
EXIT_OK, EXIT_CASES, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130
#: The executor of ``--executor`` by default: the faster one for the paper report on 2 cores.
DEFAULT_EXECUTOR = "local"
ReportWriter = Callable[..., Path]
#: ``write(out_dir, outcomes, invalid, *, jobs, cases_time, addons) -> index path``, by name.
REPORT_WRITERS: Registry[ReportWriter] = Registry("report writer", "cgactl.report_writers")
#: ``plan(out_dir)``: the report's tasks put on the cases' pool as each study finishes (its
#: ``prepare()`` before the pool starts, ``tasks(outcome)`` the runner's ``study_done`` hook),
#: handed back to the writer of the same name as ``plan=``.
REPORT_PLANS: Registry[Callable[[Path], Any]] = Registry("report plan", "cgactl.report_plans")


def _parser() -> argparse.ArgumentParser:
    formatter = argparse.ArgumentDefaultsHelpFormatter
    parser = argparse.ArgumentParser(
        prog="cgactl study", formatter_class=formatter,
        description="Run studies ('paper': every shipped one) and write the report; list "
        "studies; show one resolved.",
    )  # fmt: skip
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser(
        "run", help="run studies and write the report", formatter_class=formatter,
        description="Run studies and write the report; finished cases are reused on a rerun.",
    )  # fmt: skip
    run.add_argument("targets", nargs="+", help="'paper' (every shipped study) or study files")
    run.add_argument("--out", type=Path, default=DEFAULT_OUT, help="output directory")
    run.add_argument("--force", action="store_true", help="recompute finished cases")
    run.add_argument("--jobs", type=int, default=2, help="parallel processes")
    run.add_argument("--retry-failed", action="store_true", help="rerun cases that failed")
    run.add_argument("--no-report", action="store_true", help="only run the cases")
    run.add_argument("--quiet", action="store_true", help="no progress output")
    run.add_argument(
        "--executor", choices=EXECUTORS.names(), default=DEFAULT_EXECUTOR,
        help=f"where cases run (default {DEFAULT_EXECUTOR}): "
        + "; ".join(f"{n}: {e.doc}" for n, e in EXECUTORS.items()),
    )  # fmt: skip
    run.add_argument("--scheduler", default=None, help="dask: a running scheduler's address")
    run.add_argument("--workers", type=int, default=None, help="dask: local workers (--jobs)")
    listing = sub.add_parser(
        "list", help="name, robot, cases, methods and title of studies",
        description="List the shipped studies, or the study files of folders (invalid files "
        "with their error).",
    )  # fmt: skip
    listing.add_argument("folders", nargs="*", help="folders or study files (default: shipped)")
    show = sub.add_parser(
        "show", help="a study with every default filled in and its limits' sources",
        description="Print the resolved study: every default filled in, its cases, and where "
        "each robot limit came from.",
    )  # fmt: skip
    show.add_argument("study", help="a study file or a shipped study's name")
    for name, addon in PAPER_ADDONS.items():
        run.add_argument(addon.flag, action="append_const", const=name, dest="skip",
                         default=[], help=f"paper: skip {addon.doc}")  # fmt: skip
    run.add_argument(
        "--case-fn",
        default="cgactl.studies.cases:run_case",
        help="module:function that runs one case (for tests and extensions)",
    )
    defaults = ", ".join(
        f"{a.option_strings[0]} {a.default}"
        for a in run._actions
        if a.option_strings and a.default not in (None, False, argparse.SUPPRESS)
    )
    parser.epilog = f"'cgactl study run --help' lists the options of run; defaults: {defaults}."
    return parser


def study_files(targets: list[str]) -> list[Path]:
    """Expand ``paper`` to the shipped studies; keep other targets as paths (in order)."""
    files: list[Path] = []
    for target in targets:
        found = shipped_study_files() if target == "paper" else [Path(target)]
        files += [f for f in found if f not in files]
    return files


def case_function(spec: str) -> CaseFn:
    """The function ``module:function`` names (CaseFunctionError when it cannot be found)."""
    module, sep, name = spec.partition(":")
    if not (module and sep and name):
        raise CaseFunctionError(spec, "not of the form module:function")
    try:
        fn = getattr(importlib.import_module(module), name)
    except ImportError as exc:
        raise CaseFunctionError(
            spec, f"cannot import {module!r} ({exc}{moved_hint(module)})"
        ) from exc
    except AttributeError:
        raise CaseFunctionError(spec, f"module {module!r} has no {name!r}") from None
    if not callable(fn):
        raise CaseFunctionError(spec, f"{name!r} is a {type(fn).__name__}, not a function")
    checked: CaseFn = fn
    return checked


def _load(files: list[Path]) -> tuple[list[StudySpec], list[tuple[str, str]]]:
    studies: list[StudySpec] = []
    invalid: list[tuple[str, str]] = []
    for file in files:
        try:
            studies.append(load_study(file))
        except StudySpecError as exc:
            invalid.append((str(file), str(exc)))
            print(f"study skipped: {exc}", file=sys.stderr)
    return studies, invalid


def _shared_names(studies: list[StudySpec]) -> list[str]:
    keys = [study_name_key(s.name) for s in studies]
    return sorted({s.name for s in studies if keys.count(study_name_key(s.name)) > 1})


def _addon_context(args: argparse.Namespace, options: ExecutorOptions) -> AddonContext:
    return AddonContext(
        out=args.out, scheduler=options.scheduler, workers=options.workers or options.jobs,
        progress=not args.quiet, report=not args.no_report,
    )  # fmt: skip


class _Finishing:
    """A pooled add-on's work, finished (its page written, here) as soon as its last task is
    back, while the pool still runs the other tasks; else by :meth:`finish` after the run."""

    def __init__(self, work: AddonWork) -> None:
        self.work, self.left = work, len(work.tasks)
        self.result: AddonResult | None = None

    def done(self, index: int, result: Any) -> None:
        self.work.on_result(index, result)
        self.left -= 1
        if self.left == 0:
            self.result = self.work.finish()

    def finish(self) -> AddonResult:
        return self.work.finish() if self.result is None else self.result


def _pooled_addons(
    args: argparse.Namespace, options: ExecutorOptions
) -> tuple[list[SideTask], list[_Finishing], list[str]]:
    """With the local executor and no scheduler, the paper add-ons that can (``plan``) hand
    their tasks to the cases' pool: the side tasks, their works and the add-ons' names."""
    if "paper" not in args.targets or args.executor != "local" or options.scheduler is not None:
        return [], [], []
    context = _addon_context(args, options)
    tasks, works, names = [], [], []
    for name, addon in PAPER_ADDONS.items():
        if name in args.skip or addon.plan is None:
            continue
        work = _Finishing(addon.plan(context))
        tasks += [
            SideTask(fn, fn_args, functools.partial(work.done, i))
            for i, (fn, fn_args) in enumerate(work.work.tasks)
        ]
        works.append(work)
        names.append(name)
    return tasks, works, names


def _run_addons(
    args: argparse.Namespace, options: ExecutorOptions, pooled: list[str]
) -> list[AddonResult]:
    """The paper add-ons not skipped by their flags and not ``pooled``, on the command's Dask
    cluster (or a local one of the same size)."""
    context = _addon_context(args, options)
    return [
        a.run(context) for n, a in PAPER_ADDONS.items() if n not in args.skip and n not in pooled
    ]


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (see the module docstring)."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    if args_list[:1] == ["study"]:
        args_list = args_list[1:]
    args = _parser().parse_args(args_list)
    if args.command in ("list", "show"):
        from cgactl.studies.study_commands import list_main, show_main

        return list_main(args.folders) if args.command == "list" else show_main(args.study)
    if args.jobs < 1 or (args.workers is not None and args.workers < 1):
        print("--jobs and --workers must be at least 1", file=sys.stderr)
        return EXIT_USAGE
    unused = unused_options(args.executor, ExecutorOptions(args.jobs, args.scheduler, args.workers))
    if unused and "paper" not in args.targets:  # the paper's add-ons run on Dask: they read both
        flags = ", ".join(f"--{key}" for key in unused)
        users = [n for n in EXECUTORS.names() if set(unused) <= set(EXECUTORS.get(n).uses)]
        print(f"cgactl study: {flags} does nothing with --executor {args.executor}; it is for "
              f"--executor {' or '.join(users) or '(none)'}", file=sys.stderr)  # fmt: skip
        return EXIT_USAGE
    try:
        case_fn = case_function(args.case_fn)
        prepare_output_dir(args.out)
    except (CaseFunctionError, OutputDirError) as exc:
        print(f"cgactl study: {exc}", file=sys.stderr)
        return EXIT_USAGE
    try:
        with output_lock(args.out):
            return _run(args, case_fn)
    except KeyboardInterrupt:
        print("interrupted: finished cases are kept; rerun the same command to resume",
              file=sys.stderr)  # fmt: skip
        return EXIT_INTERRUPTED
    except CgaError as exc:  # an unreachable or lost scheduler, a failing add-on
        print(f"cgactl study: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as exc:  # disk full, directory removed, ... while writing
        print(f"cgactl study: cannot write under {str(args.out)!r}: {exc}", file=sys.stderr)
        return EXIT_CASES


def _run(args: argparse.Namespace, case_fn: CaseFn) -> int:
    start = time.perf_counter()
    studies, invalid = _load(study_files(args.targets))
    shared = _shared_names(studies)
    if shared:
        print(f"two study files share a name (names are compared ignoring case): {shared}",
              file=sys.stderr)  # fmt: skip
        return EXIT_USAGE
    dask_log = str(args.out / "dask.log")
    options = ExecutorOptions(args.jobs, args.scheduler, args.workers, dask_log)
    local = args.executor == "local"
    # no plan registered (an install older than the entry point): the report after the cases
    planning = local and not args.no_report and "html" in REPORT_PLANS
    plan = REPORT_PLANS.get("html")(args.out) if planning else None
    if plan is not None:
        plan.prepare()
    with executor_session(args.executor, options) as session:
        side_tasks, works, pooled = _pooled_addons(args, session)
        outcomes = run_studies(
            studies, args.out, case_fn=case_fn, jobs=args.jobs, force=args.force,
            retry_failed=args.retry_failed, progress=not args.quiet,
            # the pooled add-ons and the report plan need the runner's own pool (executor None)
            executor=None if pooled or local else make_executor(args.executor, session),
            side_tasks=side_tasks, study_done=None if plan is None else plan.tasks,
        )  # fmt: skip
        addons = [work.finish() for work in works]
        cases_time = time.perf_counter() - start
        if "paper" in args.targets:
            addons += _run_addons(args, session, pooled)
    report_start = time.perf_counter()
    if not args.no_report:
        write_report = REPORT_WRITERS.get("html")
        planned = {} if plan is None else {"plan": plan}
        index = write_report(
            args.out, outcomes, invalid, jobs=args.jobs, cases_time=cases_time, addons=addons,
            **planned,
        )  # fmt: skip
        print(f"report: {index.resolve()}")
    alone = [a for a in addons if a.name not in pooled]
    shared = [*pooled, *(["the report's figures and replays"] if plan else [])]
    times = (
        f"cases {cases_time:.1f} s"
        + (f" (with {' and '.join(shared)} in the same pool)" if shared else "")
        + ", "
        + "".join(f"{a.name} {a.seconds:.1f} s, " for a in alone)
        + f"report {time.perf_counter() - report_start:.1f} s"
    )
    return _summary(outcomes, invalid, len(studies), time.perf_counter() - start, times)


def _summary(
    outcomes: list[StudyOutcome],
    invalid: list[tuple[str, str]],
    studies: int,
    seconds: float,
    times: str,
) -> int:
    """Print the run's counts and every failed or missing case; return the exit status."""
    failed = [(o.study.name, n, r.reason) for o in outcomes for n, r in o.records.items()
              if r.status != "ok"]  # fmt: skip
    missing = [(o.study.name, n, o.unwritten.get(n, "not computed")) for o in outcomes
               for n in o.missing]  # fmt: skip
    computed = sum(len(o.computed) for o in outcomes)
    reused = sum(len(o.reused) for o in outcomes)
    print(
        f"{studies} studies, {computed} cases computed, {reused} reused, "
        f"{len(failed)} failed, {len(missing)} missing, {len(invalid)} invalid study files; "
        f"{seconds:.1f} s ({times})"
    )
    for study, case, reason in failed:
        print(f"  failed {study}/{case}: {reason}")
    for study, case, reason in missing:
        print(f"  missing {study}/{case}: {reason}")
    for file, reason in invalid:
        print(f"  invalid {file}: {reason}")
    if failed or missing or invalid:
        print(f"exit status {EXIT_CASES}: {len(failed)} failed, {len(missing)} missing cases, "
              f"{len(invalid)} invalid study files")  # fmt: skip
        return EXIT_CASES
    return EXIT_OK


def _entry() -> Any:  # pragma: no cover - python -m studies.cli
    raise SystemExit(main())


if __name__ == "__main__":  # pragma: no cover
    _entry()
