"""The chunks of a run (chain × method × sample range × target family): each one's fingerprint
of everything its rows depend on, and the plan of every chunk in the order a run computes them.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass
from typing import Any

from cgactl.errors import InvalidInputError
from cgactl.studies.ik_benchmark.methods import METHODS
from cgactl.studies.ik_benchmark.primitives import FAMILIES, TARGET_KINDS
from cgactl.studies.ik_benchmark.protocol import PROTOCOL_VERSION, SEED_KINDS, TOLERANCE


@dataclass(frozen=True)
class Chunk:
    """Samples ``start..stop-1`` of ``chain`` solved by ``method`` with ``options``.

    ``seed``: the protocol seed; ``timeout_s``: the wall-time limit of ``within_timeout``;
    ``targets``: ``"pose"`` (the protocol's full poses) or a primitive family; ``revision``:
    the method's :attr:`IKMethod.revision` (a changed algorithm gives new partitions, so a rerun
    never reuses rows the old code wrote)."""

    chain: str
    method: str
    start: int
    stop: int
    seed: int
    timeout_s: float
    options: tuple[tuple[str, Any], ...]
    targets: str = "pose"
    revision: int = 0

    @property
    def solves(self) -> int:
        return (self.stop - self.start) * len(SEED_KINDS)

    def fingerprint(self) -> str:
        """Hash of everything the chunk's rows depend on (12 hex digits)."""
        payload = {**asdict(self), "protocol": PROTOCOL_VERSION, "tolerance": TOLERANCE}
        if self.targets == "pose":  # the fingerprints of pose chunks from before families
            del payload["targets"]
        if self.revision == 0:  # the fingerprints of chunks from before method revisions
            del payload["revision"]
        text = json.dumps(payload, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    @property
    def name(self) -> str:
        """File-safe unique name: chain, method, sample range and fingerprint."""
        family = "" if self.targets == "pose" else f"__{self.targets}"
        return (
            f"{self.chain}__{self.method}{family}__{self.start:08d}-{self.stop:08d}__"
            f"{self.fingerprint()}"
        )


def plan_chunks(
    chains: list[str],
    methods: list[str],
    samples: dict[str, int],
    seed: int,
    timeout_s: float,
    options: dict[str, dict[str, Any]] | None = None,
    targets: str = "pose",
) -> list[Chunk]:
    """Every chunk of a run: method-major, the methods with the largest chunks (the fastest
    per sample) first, so that an interrupted long run has whole tables for them; then chain,
    target family and sample order.

    ``samples``: samples per method; ``options``: per-method option overrides; ``targets``:
    ``"pose"`` or ``"primitives"`` (every family; InvalidInputError for a method that solves
    full poses only)."""
    if targets not in TARGET_KINDS:
        raise InvalidInputError(f"targets must be one of {TARGET_KINDS}, got {targets!r}")
    families = ("pose",) if targets == "pose" else FAMILIES
    chunks = []
    order = sorted(methods, key=lambda m: (-METHODS.get(m).chunk_samples, methods.index(m)))
    for method in order:
        entry = METHODS.get(method)
        if targets != "pose" and entry.build_tasks is None:
            solving = ", ".join(n for n, e in METHODS.items() if e.build_tasks is not None)
            raise InvalidInputError(
                f"method {method!r} solves full poses only; the primitive targets need "
                f"a method with a task solver ({solving})"
            )
        resolved = tuple(sorted(entry.resolved((options or {}).get(method)).items()))
        n, size = samples[method], entry.chunk_samples
        for chain in chains:
            for family in families:
                for start in range(0, n, size):
                    stop = min(n, start + size)
                    chunks.append(
                        Chunk(
                            chain,
                            method,
                            start,
                            stop,
                            seed,
                            timeout_s,
                            resolved,
                            family,
                            entry.revision,
                        )
                    )
    return chunks
