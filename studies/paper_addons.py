"""Runs that ``cgactl study run paper`` adds beside the study cases, by name.

An add-on is study-side work with its own output directory under the run's ``--out`` (today:
``ik-benchmark``, the short run of the IK benchmark into ``<out>/ik_short/``). It returns an
:class:`AddonResult`, which the report writer (``cgactl.report_writers``: ``html``) renders as a
section of the paper's ``index.html``. Plugins add entries through the entry-point group
``cgactl.paper_addons``; ``--no-ik`` skips the IK one.

An add-on with a ``plan`` can instead hand its work to the study cases' local pool
(:class:`AddonWork`: picklable tasks run after the cases on the same workers, then
``finish()``), so the command starts no second pool and no worker idles between the two.
"""

from __future__ import annotations

from cgactl.registry import Registry
from cgactl.studies.paper_addon import AddonContext as AddonContext  # the add-ons' public names
from cgactl.studies.paper_addon import AddonResult as AddonResult
from cgactl.studies.paper_addon import AddonWork as AddonWork
from cgactl.studies.paper_addon import PaperAddon as PaperAddon

PAPER_ADDONS: Registry[PaperAddon] = Registry("paper add-on", "cgactl.paper_addons")


def _ik_short_run(context: AddonContext) -> AddonResult:
    from cgactl.studies.ik_benchmark.paper import paper_short_run

    return paper_short_run(context)


def _ik_short_work(context: AddonContext) -> AddonWork:
    from cgactl.studies.ik_benchmark.paper import paper_short_work

    return paper_short_work(context)


PAPER_ADDONS.register(
    "ik-benchmark",
    PaperAddon(
        "the IK benchmark's short run (TRAC-IK protocol)",
        _ik_short_run,
        "--no-ik",
        plan=_ik_short_work,
    ),
)
