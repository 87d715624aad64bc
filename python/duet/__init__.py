"""duet: learn a person's motion and a character's response to it, from Python.

Clips are duet.Clip objects: (frames, points, 3) float64 arrays in millimetres (world frame,
Y up) with point names and a frame rate. Models (GaussianHmm, DualModel) read and write the
same model files as the duet command. See help(duet.DualModel.respond) and the README's
Python section.
"""

from ._duet import (  # noqa: F401
    Clip,
    DimensionError,
    DualModel,
    DuetWarning,
    Error,
    GaussianHmm,
    GeneratedFrame,
    InvalidArgument,
    IoError,
    NumericalError,
    ParseError,
    ResponseStream,
    evaluate_response,
    read_hhi,
    read_motion,
    track,
    write_motion,
)

__all__ = [
    "Clip",
    "DimensionError",
    "DualModel",
    "DuetWarning",
    "Error",
    "GaussianHmm",
    "GeneratedFrame",
    "InvalidArgument",
    "IoError",
    "NumericalError",
    "ParseError",
    "ResponseStream",
    "evaluate_response",
    "read_hhi",
    "read_motion",
    "track",
    "write_motion",
]
