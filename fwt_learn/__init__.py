"""fwt as a learning environment: ``fwt/FloatingTurbine-v0`` for Gymnasium (docs/learning.md).

Importing the package registers the environment (Gymnasium 1.x finds environments by import: ``import fwt_learn``
then ``gymnasium.make('fwt/FloatingTurbine-v0')``, or ``gymnasium.make('fwt_learn:fwt/FloatingTurbine-v0')``
without the import). setup.py also declares :func:`register_envs` in the ``gymnasium.envs`` entry-point group,
which Gymnasium before 1.0 loaded by itself.
"""
from __future__ import annotations

ENV_ID = 'fwt/FloatingTurbine-v0'


def register_envs() -> None:
    """Register fwt/FloatingTurbine-v0 (single: fwt_learn.env, vectorized: fwt_learn.vector) with Gymnasium,
    once per process."""
    import gymnasium
    if ENV_ID in gymnasium.registry:
        return
    # Inside Gymnasium's plugin loader (before 1.0) the namespace comes from the entry point's name, 'fwt'.
    gymnasium.register(id=ENV_ID if gymnasium.envs.registration.current_namespace is None else 'FloatingTurbine-v0',
                       entry_point='fwt_learn.env:FloatingTurbineEnv',
                       vector_entry_point='fwt_learn.vector:FloatingTurbineVectorEnv')


register_envs()
