"""Errors of the controllers: unusable training data, infeasible trajectories."""

from cosim.errors import CosimError


class TrajectoryInfeasibleError(CosimError):
    """A requested desired trajectory cannot be met; names the violated constraint group(s)."""

    def __init__(self, message: str, constraints: tuple[str, ...]) -> None:
        self.constraints = constraints
        super().__init__(message)


class TrainingDataError(CosimError):
    """Data given to train a learned map is unusable (NaN, wrong shape, too few samples, constant
    input column); the message names the array, column and problem."""
