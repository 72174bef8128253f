"""The robot description table: the format of ``robots/*.toml`` and of a study's ``[robot]``.

A robot table names a model and its chains (every key is checked; the shipped
``robots/*.toml`` are examples). Paths are relative to the file the table is in, or
``package://<package>/<path>`` URIs resolved through ``package_dirs`` and the installed
example-robot-data (package ``example-robot-data``):

- the model, one of: ``urdf = "path"`` (a URDF file; Drake's ball / universal / screw joint
  types are read too, :mod:`cgactl.urdf`) or ``example_robot_data = "<name>"`` (any model its
  loaders know: its URDF, SRDF, reference posture and root joint);
- ``package_dirs = [...]`` (directories holding the packages of ``package://`` mesh paths),
  ``srdf`` (SRDF file: reference postures), ``posture`` (the SRDF reference configuration
  every joint starts from; default the example-robot-data loader's, else the neutral one),
  ``free_flyer`` (root the model on a free-flyer joint; default false, or the loader's),
  ``mimic`` (honour ``<mimic>`` tags; default true), ``locked_joints`` (a reduced model: a list
  of joint names locked at the posture, or a table joint → value [rad or m]);
- ``up_axis`` ``"z"`` | ``"y"`` (viewers), ``length_unit`` (default ``"m"``),
  ``root_position`` (the model root's origin in the study's world, default the origin) or
  ``ground_frame`` (a frame: the root is moved along the up axis so that this frame is at height
  0 in the nominal configuration), ``root_chain`` (the chain whose base stays put in the world:
  default the first), ``posture_hook`` (``"module:function"`` computing the posture in code,
  for postures that are not data; gets the model and this spec, returns a configuration);
- ``[chains.<name>]`` (in a study ``[robot.chains.<name>]``, at least one): ``tip`` and
  optional ``base`` (default the model root) frames, each a name or, where several frames
  share the name, ``{ name = "...", type = "body" | "joint" | "fixed" | "op" | "sensor" }``;
  ``q_nominal`` (the start configuration: a list in chain order or a table coordinate → value;
  default the posture), ``lower``, ``upper``, ``velocity_limit`` (a list, a table coordinate →
  value or, for ``velocity_limit``, one number for all; default the model's, i.e. the URDF's).

A free-flyer model (every legged robot of example-robot-data) takes chains whose base is a
body: the trunk or pelvis (``base = "base_link"``); a chain from the world through the
floating base is refused with that advice.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from cgactl.chain.from_pinocchio import FRAME_TYPES
from cgactl.robots.errors import RobotSpecError
from cgactl.robots.table_reader import TableReader, read_toml, type_name

ROBOT_KEYS = (
    "name",
    "description",
    "urdf",
    "example_robot_data",
    "package_dirs",
    "srdf",
    "posture",
    "posture_hook",
    "free_flyer",
    "mimic",
    "locked_joints",
    "up_axis",
    "length_unit",
    "root_position",
    "ground_frame",
    "root_chain",
    "chains",
)
CHAIN_KEYS = ("tip", "base", "q_nominal", "lower", "upper", "velocity_limit", "description")
FRAME_KEYS = ("name", "type")
UP_AXES = ("z", "y")
PER_JOINT = ("q_nominal", "lower", "upper", "velocity_limit")


@dataclass(frozen=True)
class FrameRef:
    """A frame by ``name`` and, where several frames share it, ``type``."""

    name: str
    type: str | None = None


@dataclass(frozen=True)
class PerJoint:
    """Values per chain coordinate: ``values`` in chain order, or ``named`` coordinate →
    value pairs (the others keep their default), or one ``uniform`` value for all."""

    values: tuple[float, ...] = ()
    named: tuple[tuple[str, float], ...] = ()
    uniform: float | None = None


@dataclass(frozen=True)
class ChainTable:
    """One ``[chains.<name>]`` table (``key`` is its dotted key, for messages)."""

    name: str
    key: str
    tip: FrameRef
    base: FrameRef | None
    q_nominal: PerJoint | None = None
    lower: PerJoint | None = None
    upper: PerJoint | None = None
    velocity_limit: PerJoint | None = None
    description: str = ""


@dataclass(frozen=True)
class RobotSpec:
    """A validated robot table (see the module docstring); paths are absolute. ``digest`` is
    the SHA-256 of the model files' contents, so that anything keyed on the spec (a study
    case's fingerprint) changes when the URDF or SRDF does."""

    file: str
    prefix: str
    name: str
    description: str
    urdf: str | None
    example_robot_data: str | None
    package_dirs: tuple[str, ...]
    srdf: str | None
    posture: str | None
    posture_hook: str | None
    free_flyer: bool
    mimic: bool
    locked_joints: tuple[tuple[str, float | None], ...]
    up_axis: str
    length_unit: str
    root_position: tuple[float, ...] | None
    ground_frame: FrameRef | None
    root_chain: str | None
    chains: tuple[ChainTable, ...]
    digest: str

    def key(self, key: str) -> str:
        """``key`` with this table's prefix (``robot.`` in a study file)."""
        return f"{self.prefix}.{key}" if self.prefix else key

    def error(self, key: str | None, reason: str, choices: Any = None) -> RobotSpecError:
        """A RobotSpecError at ``key`` of this table (its own file and prefix)."""
        full = self.key(key) if key is not None else (self.prefix or None)
        return RobotSpecError(self.file, full, reason, choices)

    def identity(self) -> dict[str, Any]:
        """What determines the robot, without where its files are: every key but the paths,
        with the SHA-256 of the model files' contents in their place (a case fingerprint)."""
        values = asdict(self)
        for key in ("file", "urdf", "srdf", "package_dirs"):
            values.pop(key)
        return values


def _resolve(r: TableReader, key: str, text: str, base: Path, packages: list[Path]) -> Path:
    """A file path: ``package://pkg/rest`` through the package directories, else relative to
    the directory of the table's file."""
    if text.startswith("package://"):
        rest = text[len("package://") :]
        for directory in packages:
            candidate = directory / rest
            if candidate.exists():
                return candidate.resolve()
        searched = ", ".join(str(d) for d in packages) or "(none)"
        raise r.error(key, f"{text!r} is in none of the package directories {searched}")
    path = (base / text).resolve()
    if not path.is_file():
        folder = path.parent
        nearby = sorted(p.name for p in folder.glob(f"*{path.suffix}")) if folder.is_dir() else []
        raise r.error(key, f"no such file {str(path)!r}", nearby or None)
    return path


def _frame(file: str, value: Any, key: str) -> FrameRef:
    if isinstance(value, str) and value:
        return FrameRef(value)
    if isinstance(value, Mapping):
        r = TableReader(file, value, key, FRAME_KEYS)
        return FrameRef(
            r.string("name"), r.string("type", choices=FRAME_TYPES) if r.has("type") else None
        )
    raise RobotSpecError(
        file, key, f"must be a frame name or a table {{ name, type }}, got {type_name(value)}"
    )


def _per_joint(file: str, value: Any, key: str, allow_uniform: bool) -> PerJoint:
    def number(v: Any, where: str) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise RobotSpecError(file, where, f"must be a number, got {type_name(v)}")
        return float(v)

    if isinstance(value, list) and value:
        return PerJoint(values=tuple(number(v, f"{key}[{k}]") for k, v in enumerate(value)))
    if isinstance(value, Mapping) and value:
        return PerJoint(named=tuple((str(n), number(v, f"{key}.{n}")) for n, v in value.items()))
    if allow_uniform and isinstance(value, int | float) and not isinstance(value, bool):
        return PerJoint(uniform=float(value))
    want = "a list, a table joint → value" + (" or one number" if allow_uniform else "")
    raise RobotSpecError(file, key, f"must be {want}, got {value!r}")


def _chain(file: str, name: str, table: Any, key: str) -> ChainTable:
    r = TableReader(file, table, key, CHAIN_KEYS)
    if not r.has("tip"):
        raise r.error("tip", "is required (the end-effector frame)")
    values = {
        k: _per_joint(file, table[k], r.key(k), k == "velocity_limit")
        for k in PER_JOINT
        if r.has(k)
    }
    return ChainTable(
        name=name,
        key=key,
        tip=_frame(file, table["tip"], r.key("tip")),
        base=_frame(file, table["base"], r.key("base")) if r.has("base") else None,
        description=r.string("description", ""),
        **values,
    )


def _locked(r: TableReader, value: Any) -> tuple[tuple[str, float | None], ...]:
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return tuple((v, None) for v in value)
    if isinstance(value, Mapping):
        sub = TableReader(r.file, value, r.key("locked_joints"), list(value))
        return tuple((str(k), sub.number(str(k))) for k in value)
    raise r.error("locked_joints", "must be a list of joint names or a table joint → value")


def _digest(paths: list[Path]) -> str:
    sha = hashlib.sha256()
    for path in paths:
        sha.update(path.read_bytes())
    return sha.hexdigest()


def parse_robot(table: Any, file: str, prefix: str = "", name: str | None = None) -> RobotSpec:
    """Validate a robot table read from ``file`` (keys reported under ``prefix``); ``name``
    is the default of its ``name`` key (else the example-robot-data name or the URDF's stem).

    Raises RobotSpecError naming the file, the key and the valid choices.
    """
    from cgactl.robots import erd

    r = TableReader(file, table, prefix, ROBOT_KEYS)
    base = Path(file).resolve().parent
    has_urdf, has_erd = r.has("urdf"), r.has("example_robot_data")
    if has_urdf == has_erd:
        raise RobotSpecError(
            file,
            prefix or None,
            'give exactly one model: urdf = "path" or example_robot_data = "<name>"',
        )
    dirs = table.get("package_dirs", [])
    if not isinstance(dirs, list) or not all(isinstance(d, str) for d in dirs):
        raise r.error("package_dirs", "must be a list of directory paths")
    packages = [(base / d).resolve() for d in dirs] + [erd.package_dir()]
    source = None
    urdf = None
    if has_erd:
        erd_name = r.string("example_robot_data", choices=erd.names())
        source = erd.source(erd_name)
        urdf = None if source.custom else source.urdf
    else:
        urdf = _resolve(r, "urdf", r.string("urdf"), base, packages)
    srdf = None
    if r.has("srdf"):
        srdf = _resolve(r, "srdf", r.string("srdf"), base, packages)
    elif source is not None:
        srdf = source.srdf
    posture = source.posture if source is not None else None
    if r.has("posture"):
        posture = r.string("posture")
    if posture is not None and srdf is None and (source is None or not source.custom):
        raise r.error("posture", f"needs an srdf file holding the reference posture {posture!r}")
    hook = r.string("posture_hook") if r.has("posture_hook") else None
    if hook is not None and ":" not in hook:
        raise r.error("posture_hook", f"must be 'module:function', got {hook!r}")
    root_position = tuple(r.vector("root_position", (3,))) if r.has("root_position") else None
    ground = (
        _frame(file, table["ground_frame"], r.key("ground_frame"))
        if r.has("ground_frame")
        else None
    )
    if root_position is not None and ground is not None:
        raise r.error("ground_frame", "give root_position or ground_frame, not both")
    chains_table = table.get("chains")
    if not isinstance(chains_table, Mapping) or not chains_table:
        raise r.error("chains", "needs at least one [chains.<name>] table with a tip frame")
    chains = tuple(_chain(file, str(n), t, r.key(f"chains.{n}")) for n, t in chains_table.items())
    root_chain = (
        r.string("root_chain", choices=[c.name for c in chains]) if r.has("root_chain") else None
    )
    files = [p for p in (urdf, srdf) if p is not None]
    if source is not None and source.custom and source.urdf is not None:
        files.append(source.urdf)
    free_default = source.free_flyer if source is not None else False
    default_name = name or (source.name if source else urdf.stem if urdf else Path(file).stem)
    return RobotSpec(
        file=file,
        prefix=prefix,
        name=r.string("name", default_name),
        description=r.string("description", ""),
        urdf=str(urdf) if urdf is not None else None,
        example_robot_data=source.name if source is not None else None,
        package_dirs=tuple(str(p) for p in packages),
        srdf=str(srdf) if srdf is not None else None,
        posture=posture,
        posture_hook=hook,
        free_flyer=r.boolean("free_flyer", free_default),
        mimic=r.boolean("mimic", True),
        locked_joints=_locked(r, table["locked_joints"]) if r.has("locked_joints") else (),
        up_axis=r.string("up_axis", "z", UP_AXES),
        length_unit=r.string("length_unit", "m"),
        root_position=root_position,
        ground_frame=ground,
        root_chain=root_chain,
        chains=chains,
        digest=_digest(files),
    )


def read_robot_file(path: str | Path, name: str | None = None) -> RobotSpec:
    """Read and validate a robot TOML file (RobotSpecError on any problem); ``name``: the
    default name (else the file's stem)."""
    path = Path(path)
    return parse_robot(read_toml(path), str(path), name=name or path.stem)
