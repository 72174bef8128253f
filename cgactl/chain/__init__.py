"""Serial-chain kinematics by motors (paper section 5, eqs. 23-27), in one place.

- :mod:`cgactl.chain.serial_chain`: :class:`SerialChain`, the chain and its public methods;
- :mod:`cgactl.chain.motor_algebra`: the geometric product on motor coefficients (numba);
- :mod:`cgactl.chain.kernels`: the compiled chain kernels on motor coefficients (numba);
- :mod:`cgactl.chain.multivector_path`: the generic (and casadi-symbolic) Multivector path;
- :mod:`cgactl.chain.result`: :class:`ChainKinematics`, what every kinematics provider returns;
- :mod:`cgactl.chain.validation`: checks of the data a chain is built from;
- :mod:`cgactl.chain.coordinates`: chain coordinates, their screws and the map to Pinocchio's q;
- :mod:`cgactl.chain.from_pinocchio`: a chain from a Pinocchio model (pinocchio imported lazily);
- :mod:`cgactl.chain.model_chain`: :class:`ModelChain`, what every chain built from a model offers.
"""

from cgactl.chain import from_pinocchio as _from_pinocchio  # noqa: F401  (sets SerialChain.from_pinocchio's builder)
from cgactl.chain.result import ChainKinematics
from cgactl.chain.serial_chain import SerialChain

__all__ = ["ChainKinematics", "SerialChain"]
