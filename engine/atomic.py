"""Atomic file outputs: a failed or cancelled run leaves nothing behind.

Writers create ``<dir>/.<stem>.partial-<pid>-<random><ext>`` next to the
destination (same file system, so the final ``os.replace`` is atomic) and
rename it only when everything was written. On any exception the partial file
is removed and the destination is untouched.

A process killed outright (SIGKILL, power cut) cannot clean up; the process
id in the name lets the next run to the same destination recognise such
leftovers (:func:`remove_stale_partials`) without touching the partial file
of a run that is still going.
"""

import contextlib
import os
import re
import shutil
import tempfile
import time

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
    remove_stale_partials(destination, time.time())
    fd, tmp = tempfile.mkstemp(prefix=f".{stem}.partial-{os.getpid()}-", suffix=ext, dir=folder)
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
    remove_stale_partials(destination, time.time())
    tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(destination)}.partial-{os.getpid()}-", dir=parent)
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


def _partial_pattern(destination):
    """Regex of the partial names of ``destination`` (files, folders and their side-cars)."""
    base = os.path.basename(os.path.abspath(destination))
    stem, ext = os.path.splitext(base)
    # <pid>- is absent in names written before the process id was added; the random part is tempfile's
    tail = r"\.partial-(?:(?P<pid>\d+)-)?[a-z0-9_]{8}"
    names = rf"\.{re.escape(stem)}{tail}{re.escape(ext)}"  # atomic_path: the extension stays last
    if ext:  # atomic_directory keeps the whole name before .partial
        names = rf"(?:{names}|\.{re.escape(base)}{tail.replace('?P<pid>', '?P<dpid>')})"
    return re.compile(rf"^{names}(?:\.aux\.xml|\.ovr|\.msk|-journal|-wal|-shm)?$")


def partials_of(destination):
    """``[(path, pid or None)]`` of the partial files and folders beside ``destination``."""
    folder = os.path.dirname(os.path.abspath(destination))
    pattern = _partial_pattern(destination)
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    out = []
    for name in names:
        match = pattern.match(name)
        if match:
            pid = match.group("pid") or match.groupdict().get("dpid")
            out.append((os.path.join(folder, name), int(pid) if pid else None))
    return out


def process_alive(pid):
    """Whether process ``pid`` still runs (without signalling it)."""
    if pid == os.getpid():
        return True
    if os.name == "nt":  # os.kill(pid, 0) would terminate the process on Windows
        import ctypes

        kernel32 = ctypes.windll.kernel32
        handle = kernel32.OpenProcess(0x1000, False, pid)  # PROCESS_QUERY_LIMITED_INFORMATION
        if not handle:
            return False
        code = ctypes.c_ulong()
        kernel32.GetExitCodeProcess(handle, ctypes.byref(code))
        kernel32.CloseHandle(handle)
        return code.value == 259  # STILL_ACTIVE
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # exists, owned by someone else
    return True


def remove_stale_partials(destination, older_than):
    """Remove partial files / folders of ``destination`` left by a killed run; returns their paths.

    Only names of the exact partial pattern for this destination, last
    modified before ``older_than`` (seconds since the epoch), whose process
    no longer runs (or, for names without a process id, any).
    """
    return _remove_partials(destination, lambda pid, mtime: (pid is None or not process_alive(pid))
                            and mtime < older_than)


def remove_own_partials(destination, since):
    """Remove the partial files / folders this process wrote for ``destination`` since ``since``."""
    return _remove_partials(destination, lambda pid, mtime: pid == os.getpid() and mtime >= since - 1.0)


def _remove_partials(destination, remove):
    """Remove the partials of ``destination`` for which ``remove(pid, mtime)`` holds; returns their paths."""
    removed = []
    for path, pid in partials_of(destination):
        try:
            mtime = os.path.getmtime(path)
        except OSError:
            continue  # gone meanwhile
        if remove(pid, mtime):
            _remove_path(path)
            removed.append(path)
    return removed


def destination_of_partial(path):
    """The destination a partial path stands for (``/d/.out.partial-12-abcdefgh.tif`` -> ``/d/out.tif``)."""
    folder, name = os.path.split(path)
    match = re.match(r"^\.(?P<stem>.+?)\.partial-(?:\d+-)?[a-z0-9_]{8}(?P<ext>.*)$", name)
    if not match:
        return path
    ext = re.sub(r"(\.aux\.xml|\.ovr|\.msk|-journal|-wal|-shm)$", "", match.group("ext"))
    return os.path.join(folder, match.group("stem") + ext)


def _remove_path(path):
    if os.path.isdir(path) and not os.path.islink(path):
        shutil.rmtree(path, ignore_errors=True)
    else:
        _remove_quietly(path)


def _remove_quietly(path):
    with contextlib.suppress(FileNotFoundError):
        os.remove(path)
