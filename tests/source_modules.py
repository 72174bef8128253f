"""The project's source modules by their importable names, read from the tree (the tests of the
layers and of the module edges read the same list)."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
STUDY_SIDE = ("robots", "baselines", "studies", "reports")


def source_modules() -> dict[str, Path]:
    """module → file for every source file, each once (not again through cgactl's links to the
    study-side folders)."""
    found = {}
    for top in ("cgactl", *STUDY_SIDE):
        for file in sorted((ROOT / top).rglob("*.py")):
            rel = file.relative_to(ROOT)
            if top == "cgactl" and rel.parts[1] in STUDY_SIDE:
                continue
            parts = list(rel.with_suffix("").parts)
            parts = parts[:-1] if parts[-1] == "__init__" else parts
            found[".".join(parts if top == "cgactl" else ["cgactl", *parts])] = file
    return found
