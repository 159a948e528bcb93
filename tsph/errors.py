"""What can go wrong: the errors a user fixes, whose `str` is the one line `tsph` prints
(`tsph: error: <line>`), never a traceback, and the kind says what to fix; and `BlowUp`, a run
whose state stopped being physical (exit code 1, with the last state's snapshot)."""


class TsphError(Exception):
    """An error a user reads as one line."""


class CaseError(TsphError, ValueError):
    """Bad input: a case field, an override or an option out of its range, named with it."""


class FolderError(TsphError, OSError):
    """An output folder that cannot be made, written, or is in use (nothing is overwritten)."""


class ArchError(TsphError, RuntimeError):
    """The requested accelerator is not available here."""


class SchedulerError(TsphError, RuntimeError):
    """A Dask scheduler that cannot be used: the package missing, the address wrong or silent."""


class DisplayError(TsphError, RuntimeError):
    """A live window asked for where there is no display or no Vulkan."""


class BlowUp(RuntimeError):
    """The simulation state is no longer physical; `str()` says what and where."""
