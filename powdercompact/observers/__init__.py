"""Observers: callables that the Driver hands every converged Increment to.

- :mod:`~powdercompact.observers.history`: rows of history.csv (and the in-memory History);
- :mod:`~powdercompact.observers.checkpoint`: .npz checkpoints after each stage, and restoring a
  Driver from one;
- :mod:`~powdercompact.observers.progress`: a tqdm bar on stderr and one log line per stage;
- :mod:`~powdercompact.observers.vtk`: .vtu frames and .pvd series (pulls in meshio; import it
  only when a scene asks for VTK output).

Nothing is imported here, so ``import powdercompact.observers.history`` stays light.
"""
