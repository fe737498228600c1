"""Exceptions a user can act on; the CLI prints their message without a traceback."""


class PowderCompactError(Exception):
    """Base of every error powdercompact reports to a user."""


class SolverFailure(PowderCompactError):
    """The solver could not converge after the allowed cut-backs; the last converged state is kept.

    ``last`` holds whatever the failing driver could save (converged state, history so far).
    """

    def __init__(self, message: str, last=None):
        super().__init__(message)
        self.last = last
