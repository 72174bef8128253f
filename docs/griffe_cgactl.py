"""A griffe extension for the API pages of the documentation site (mkdocs.yml loads it).

Two things griffe's static reading of cgactl gets wrong or leaves raw:

- A package that exports a function under the name of its own submodule (``cgactl.entities``
  exports ``line`` from ``cgactl/entities/line.py``; ``cgactl.control`` exports ``simulate``
  and ``metrics``) is, for griffe, the submodule. At run time the name is the function, so the
  exported name becomes an alias of that function here, and the page documents it.
- The docstrings cross-reference with Sphinx roles (``:class:`~cgactl.SerialChain```). Each
  role becomes a cross-reference to the named object, resolved in the scope of the docstring
  it is in; a name the site does not document (a private module) is shown as code.
"""

from __future__ import annotations

import contextlib
import functools
import html
import re
from typing import Any

import griffe

ROLE = re.compile(r":(?:class|func|meth|mod|attr|data|obj|exc|const):`(~?)([\w.]+)(\(\))?`")


class CgactlApi(griffe.Extension):
    """Exported functions over their same-named submodules; Sphinx roles as cross-references."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        """Fix the exports, then rewrite every docstring of the package."""
        modules = _modules(pkg)
        for module in modules:  # resolve every import while the submodules are in the tree
            for member in module.members.values():
                if member.is_alias:  # outside the package (numpy, ...): shown by name
                    with contextlib.suppress(griffe.AliasResolutionError, griffe.CyclicAliasError):
                        member.resolve_target()  # type: ignore[union-attr]
        objects = _objects(pkg)  # before the exports hide their submodules
        for module in modules:
            _exported_over_submodules(module)
        for obj in objects:
            if obj.docstring is not None:
                reference = functools.partial(_reference, obj)
                obj.docstring.value = ROLE.sub(reference, obj.docstring.value)


def _modules(module: griffe.Module) -> list[griffe.Module]:
    """The module and every submodule below it (not aliases)."""
    found = [module]
    for member in module.members.values():
        if not member.is_alias and member.is_module:
            found.extend(_modules(member))  # type: ignore[arg-type]
    return found


def _objects(obj: griffe.Object) -> list[griffe.Object]:
    """The object and every object defined in it (not aliases)."""
    found = [obj]
    for member in obj.members.values():
        if not member.is_alias:
            found.extend(_objects(member))  # type: ignore[arg-type]
    return found


def _exported_over_submodules(module: griffe.Module) -> None:
    """Point each name of ``__all__`` that is a submodule here but an imported object at run
    time (``from .line import line``) at that object."""
    for name in module.exports or ():
        if not isinstance(name, str):
            continue
        member = module.members.get(name)
        target = module.imports.get(name)
        if member is None or member.is_alias or not member.is_module or target is None:
            continue
        inner = target.rsplit(".", 1)[-1]
        if target != f"{member.path}.{inner}" or inner not in member.members:
            continue
        module.set_member(name, griffe.Alias(name, member.members[inner], parent=module))


def _reference(obj: griffe.Object, match: re.Match[str]) -> str:
    """An optional cross-reference (a link when the site documents the name) for one role."""
    short, name, call = match.group(1) == "~", match.group(2), match.group(3) or ""
    head, _, rest = name.partition(".")
    identifier = name
    if head != "cgactl":
        try:
            identifier = obj.resolve(head) + (f".{rest}" if rest else "")
        except griffe.NameResolutionError:
            identifier = name
    title = html.escape((name.rsplit(".", 1)[-1] if short else name) + call)
    target = html.escape(identifier)
    return f'<autoref identifier="{target}" optional><code>{title}</code></autoref>'
