"""Atomic file outputs: a failed or cancelled run leaves nothing behind.

Writers create ``<dir>/.<name>.partial-<random><ext>`` next to the destination
(same file system, so the final ``os.replace`` is atomic) and rename it only
when everything was written. On any exception the partial file is removed and
the destination is untouched.
"""

import contextlib
import os
import shutil
import tempfile

from .errors import RiverFlowError


@contextlib.contextmanager
def atomic_path(destination):
    """Yield a temporary path; move it onto ``destination`` on success."""
    if not destination or os.path.isdir(destination):
        raise RiverFlowError(
            f"The output '{destination}' is {'empty' if not destination else 'a folder'}: give a file name "
            "(or leave the output as a temporary file).")
    destination = os.path.abspath(destination)
    folder = os.path.dirname(destination) or "."
    os.makedirs(folder, exist_ok=True)
    base = os.path.basename(destination)
    stem, ext = os.path.splitext(base)
    fd, tmp = tempfile.mkstemp(prefix=f".{stem}.partial-", suffix=ext, dir=folder)
    os.close(fd)
    os.remove(tmp)  # writers (GDAL, OpenCV) want to create the file themselves
    try:
        yield tmp
        os.replace(tmp, destination)
    except BaseException:
        _remove_quietly(tmp)
        raise
    finally:
        # GDAL side-car files (.aux.xml) of the temporary name
        _remove_quietly(tmp + ".aux.xml")


@contextlib.contextmanager
def atomic_directory(destination):
    """Yield a temporary folder; it becomes ``destination`` on success.

    An existing ``destination`` is replaced only once the new one is complete.
    """
    destination = os.path.abspath(destination)
    parent = os.path.dirname(destination)
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(destination)}.partial-", dir=parent)
    try:
        yield tmp
        if os.path.isdir(destination):
            old = destination + ".old-" + os.path.basename(tmp)
            os.replace(destination, old)
            os.replace(tmp, destination)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(tmp, destination)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def _remove_quietly(path):
    with contextlib.suppress(FileNotFoundError):
        os.remove(path)
