"""cgactl.baselines.ik_pink: pink's solve_ik iterated reaches Pinocchio-verified targets; a missing
pink is a clear error naming the extra to install."""

from __future__ import annotations

import builtins

import numpy as np
import pytest
from ik_fixtures import assert_reaches, pinocchio_pose, uniform

from cgactl.baselines.errors import MissingDependencyError
from cgactl.baselines.ik_pink import PinkIK, import_pink
from cgactl.studies.ik_benchmark.chains import BASE_FRAME, TIP_FRAME, load_chain


def test_solutions_reach_the_target():
    chain = load_chain("kinova")  # continuous joints: (cos, sin) in pink's configuration
    solver = PinkIK(chain.model, TIP_FRAME, BASE_FRAME, chain.lower, chain.upper)
    rng = np.random.default_rng(10)
    for q_target in uniform(chain, rng, 10):
        target = pinocchio_pose(chain, q_target)
        result = solver.solve(target, chain.mid, uniform(chain, rng, 20))
        assert result.converged
        assert_reaches(chain, target, result.q)


def test_missing_pink_names_the_install_command(monkeypatch):
    real_import = builtins.__import__

    def no_pink(name, *args, **kwargs):
        if name == "pink" or name.startswith("pink."):
            raise ImportError("No module named 'pink'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pink)
    with pytest.raises(MissingDependencyError, match=r"pip install 'cgactl\[bench\]'"):
        import_pink()
