"""Errors the engine raises for the user to read.

Every message names the problem and the fix. The Processing layer turns
:class:`RiverFlowError` into ``QgsProcessingException`` unchanged, so write
them for a hydrologist, not for a programmer.
"""


class RiverFlowError(ValueError):
    """A problem with the user's input or environment, with the fix in the text."""


class MissingDependencyError(RiverFlowError):
    """A Python package the step needs is not installed."""


class Cancelled(Exception):
    """The user cancelled; whatever was half-written has been removed."""


#: GDAL error texts (gdal.UseExceptions raises RuntimeError) that mean a write failed for want of space
_GDAL_DISK_FULL = ("no space left", "tiffappendtostrip", "tiffwritedirectory", "free disk space available",
                   "disk full", "not enough space", "write error", "failed to write", "could not write")


def os_error_message(err, outputs=(), inputs=()):
    """One user message for an ``OSError`` (or a GDAL write ``RuntimeError``): the path and the fix.

    ``outputs`` / ``inputs``: ``[(parameter name, path)]`` of the run, so that
    a partial file's name is reported as the output it stands for and a GDAL
    error without a path still names the outputs. Returns None for a
    ``RuntimeError`` that is no file-system failure.
    """
    import errno
    import os

    from .atomic import destination_of_partial

    def label(path):
        path = destination_of_partial(os.path.abspath(path))
        for name, p in tuple(outputs) + tuple(inputs):
            if p and os.path.abspath(p) == path:
                return f"{name} ({path})"
        return path

    if not isinstance(err, OSError):
        text = str(err).strip()
        low = text.lower()
        where = ", ".join(f"{n} ({p})" for n, p in outputs if p) or "the output"
        if any(k in low for k in _GDAL_DISK_FULL):
            return (f"Writing {where} failed: the disk is full or the write was refused ({text.splitlines()[0]}). "
                    "Free space on that disk, or choose an output on another disk.")
        if "permission denied" in low:
            return (f"Writing {where} failed: permission denied ({text.splitlines()[0]}). "
                    "Choose an output folder you can write to.")
        return None
    path = err.filename if err.filename is not None else (err.filename2 or "")
    what = label(str(path)) if path else ", ".join(f"{n} ({p})" for n, p in outputs if p) or "a file"
    folder = os.path.dirname(destination_of_partial(os.path.abspath(str(path)))) if path else ""
    code = err.errno
    winerror = getattr(err, "winerror", None)
    if code in (errno.ENOSPC, getattr(errno, "EDQUOT", -1)):
        return (f"The disk is full: writing {what} failed ({err.strerror}). Free space on that disk, or "
                "choose an output on another disk.")
    if winerror in (32, 33) or code in (errno.EBUSY, getattr(errno, "ETXTBSY", -1)):
        return (f"{what} is in use by another program (open in QGIS or another application?), so it cannot be "
                "written. Close it there (remove the layer from the project), or write to another file name.")
    if code == errno.EROFS:
        return (f"Cannot write {what}: the disk is read-only. Choose an output on a disk you can write to.")
    if isinstance(err, PermissionError):
        return (f"Cannot access {what}: permission denied. Choose a file in a folder you can write to (or ask "
                f"for access{' to ' + folder if folder else ''}).")
    if isinstance(err, NotADirectoryError) or code == errno.ENOTDIR:
        return (f"Cannot use {what}: a part of its folder path is a file, not a folder. Choose an output inside "
                "an existing folder.")
    if isinstance(err, IsADirectoryError):
        return f"{what} is a folder, not a file. Give a file name."
    if isinstance(err, FileNotFoundError):
        if any(os.path.abspath(p) == os.path.abspath(str(path)) for _, p in inputs if p):
            return f"Cannot find {what}: the file is gone. Check the path, or put the file back."
        return (f"Cannot find {what} or its folder{' ' + folder if folder else ''}. Check the path; create the "
                "folder, or choose an existing one.")
    if code == errno.ENAMETOOLONG:
        return f"The path {what} is too long for the file system. Choose a shorter folder or file name."
    return f"{what}: {err.strerror or err}. Check the path, and that its disk is connected and writable."
