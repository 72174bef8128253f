"""The Euclidean twin of every task type, on Pinocchio's kinematics: the ``pinocchio``
method's own implementation of the tasks (distances and cross products, no cgactl algebra).

One file per type holds its record (:class:`~.record.EuclideanTwin`): the ``njit`` kernel,
written once, its type code and its packer. The compiled task-list step calls the kernels
through one generated dispatch (:mod:`.dispatch`); the Python path calls the same kernel for
one task (:func:`evaluate_twin`). Kernels read the tool point x, the tool line (n, m), J_x and
J_w = ω (Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame Jacobian moved to the tool point).
"""

from __future__ import annotations

from cgactl.baselines.twins.dispatch import compiled_twins, twin_of, twin_rows
from cgactl.baselines.twins.python_path import evaluate_twin
from cgactl.baselines.twins.record import EUCLIDEAN_TWINS, EuclideanTwin, PythonTwin
from cgactl.registry import import_files

#: The folder's files that hold no twin (the shared pieces, the record, the dispatch, the
#: Python path); every other file is one task type's twin and registers it when imported.
SUPPORT_FILES = ("dispatch", "parts", "python_path", "record")
#: The twin files found in this folder, each imported (a new type's twin needs only its file).
TWIN_FILES = import_files(__name__, __path__, SUPPORT_FILES)

__all__ = ["EUCLIDEAN_TWINS", "EuclideanTwin", "PythonTwin", "compiled_twins", "evaluate_twin",
           "twin_of", "twin_rows"]  # fmt: skip
