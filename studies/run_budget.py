"""An upfront bound on the size of a study's runs: simulated steps and stored samples per case.

A case simulates ``steps = round(duration / dt)`` steps and stores ``steps // store_every + 1``
samples; both are checked when the study is loaded against ``max_steps`` and
``max_stored_samples`` (study keys; defaults :data:`DEFAULT_MAX_STEPS`,
:data:`DEFAULT_MAX_STORED_SAMPLES`, about 100 times the shipped studies' largest), so that a
typo such as ``duration = 1e5`` is refused at once with the memory it would need instead of
running for hours.
"""

from __future__ import annotations

from cgactl.studies.errors import RunTooLargeError

DEFAULT_MAX_STEPS = 1_000_000
DEFAULT_MAX_STORED_SAMPLES = 100_000
#: Rough float64 values a run holds per step and chain (joint values and rates of up to ~7
#: joints, poses, references, errors, measures); the stored samples hold about as many.
FLOATS_PER_STEP_AND_CHAIN = 64


def estimated_bytes(steps: int, samples: int, chains: int) -> int:
    """Rough memory [bytes] one case needs for ``steps`` simulated and ``samples`` stored."""
    per_row = 8 * (1 + FLOATS_PER_STEP_AND_CHAIN * max(chains, 1))
    return (steps + samples) * per_row


def _size(nbytes: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if nbytes >= scale:
            return f"{nbytes / scale:.3g} {unit}"
    return f"{nbytes} B"


def check_run_size(
    file: str,
    dt: float,
    duration: float,
    store_every: int,
    chains: int,
    max_steps: int = DEFAULT_MAX_STEPS,
    max_stored_samples: int = DEFAULT_MAX_STORED_SAMPLES,
) -> tuple[int, int]:
    """``(steps, samples)`` of one case; RunTooLargeError (with the estimated memory) when
    either is above its limit."""
    steps = round(duration / dt)
    samples = steps // store_every + 1
    nbytes = estimated_bytes(steps, samples, chains)
    memory = f"about {_size(nbytes)} of memory per case"
    if steps > max_steps:
        raise RunTooLargeError(
            file, "duration",
            f"duration / dt = {duration:g} s / {dt:g} s = {steps:,} steps per case, above "
            f"max_steps = {max_steps:,} ({memory}); shorten the run, or raise max_steps in the "
            "study file if you mean it",
            steps, samples, nbytes,
        )  # fmt: skip
    if samples > max_stored_samples:
        raise RunTooLargeError(
            file, "store_every",
            f"{samples:,} stored samples per case (store_every = {store_every}), above "
            f"max_stored_samples = {max_stored_samples:,} ({memory}); raise store_every, or "
            "max_stored_samples in the study file",
            steps, samples, nbytes,
        )  # fmt: skip
    return steps, samples
