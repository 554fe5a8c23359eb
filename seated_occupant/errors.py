"""Exceptions raised by seated_occupant.

Every error message names the object it is about (a parameter key, a file and line, a signal) and the
offending value, so that a user can fix the input without reading a traceback.
"""

from __future__ import annotations


class SeatedOccupantError(Exception):
    """Base class of every error raised on purpose by this package.

    ``parameters``: names of the library arguments that would fix the problem (e.g. ``time_column``),
    so that a command can name its own options for them; the message itself never names options.
    """

    def __init__(self, *args: object, parameters: tuple[str, ...] = ()) -> None:
        super().__init__(*args)
        self.parameters = parameters


class ParameterError(SeatedOccupantError, ValueError):
    """A model or processing parameter is missing, of the wrong type or out of its allowed range."""


class ConfigFileError(ParameterError):
    """A configuration file cannot be read or parsed; the message names the file (and line if known)."""


class InputSignalError(SeatedOccupantError, ValueError):
    """An input signal is unusable: empty, non-finite, too short or with non-monotonic time stamps."""


class RecordFormatError(InputSignalError):
    """A recording file (CSV and similar) is malformed; the message names the file, line and column."""


class SolverError(SeatedOccupantError, RuntimeError):
    """A numerical solver (equilibrium, integration, eigenanalysis) failed to converge."""


class DivergenceError(SolverError):
    """A simulated state left the physically meaningful region or became non-finite."""


class OutputFolderError(SeatedOccupantError, OSError):
    """An output folder cannot be written, or holds files this package did not make (refused without force)."""


class BagError(SeatedOccupantError, ValueError):
    """A bag cannot be read or written as asked (missing topic, unsupported type, truncated or corrupt
    file); the message names the bag or file and the topic or value."""


class OutputExistsError(SeatedOccupantError, FileExistsError):
    """An output path exists already and ``force`` (``--force``) was not given; nothing was changed."""


class ClusterError(SeatedOccupantError, RuntimeError):
    """A compute cluster (Dask scheduler and workers) is unreachable, has no workers or runs another version."""


class ReportFormatError(SeatedOccupantError, ValueError):
    """A report file (``process``'s report.json) cannot be read as one; the message names the file and the
    place in it (a JSON path such as ``locations.floor.axes.z``)."""
