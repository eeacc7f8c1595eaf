r"""The optional compiled core (the ``tlfm-control[fast]`` extra, numba).

The same arithmetic as the numpy path, compiled once per machine: the
model's :math:`N(q)` and :math:`g(q, \dot q)` (`tlfm._compiled.model`), the
tracking laws (`~tlfm._compiled.laws`), the references and disturbances
(`~tlfm._compiled.signals`), the fused closed loop's right-hand side
(`~tlfm._compiled.loop`), its integrators (`~tlfm._compiled.solvers`), the
sampled loop's arm step (`~tlfm._compiled.sampled`) and the Kalman filters'
steps (`~tlfm._compiled.kalman`).

The core is a leaf of the package
---------------------------------
Its kernels take arrays and return arrays; they import numba, numpy, each
other and the package's bottom-layer modules only.  This module is the
switch every layer reads: `enabled` says whether the core is used (numba is
importable and the environment variable ``TLFM_COMPILED`` is not ``0``,
``false``, ``no`` or ``off``), and every caller runs the numpy path when it
is False.  The glue that packs the package's objects into the kernels'
arrays sits above them: a model packs itself (`tlfm.TLFMModel.pack_kernel`),
so does each tracking law (``law.pack_kernel``, see
`tlfm.controllers.base`), and `tlfm.loops.bridge` packs references,
disturbances, events and whole loops.  What is compiled is decided per loop:
a block without a kernel (a user's law, a callable trajectory, a noise
block) runs its loop on the numpy path, whole, and a law that cannot be
compiled says so (`tlfm.loops.bridge.NumpyPathWarning`).

Compilation
-----------
Kernels are compiled with ``cache=True`` when first called (numba's lazy
compilation), and written to numba's cache (``__pycache__`` beside these
modules, or ``NUMBA_CACHE_DIR``); later processes load them in well under a
second.  numba checks only each kernel's own file, so the cache is dropped
whenever any kernel's source changes (`refresh_cache`).
`tlfm.loops.prepare_compiled` compiles (or loads) them all ahead of
use, as the commands and studies do before they start; a first use that
takes more than a second is announced on stderr with its duration
(`announced`), so no user waits without being told.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import sys
import threading
import time
from pathlib import Path

__all__ = ["ENV_VAR", "CACHE_STAMP", "enabled", "decided", "disabled_reason", "jit",
           "announced", "refresh_cache"]

#: The environment variable that switches the compiled core off (``0``).
ENV_VAR = "TLFM_COMPILED"

_OFF = ("0", "false", "no", "off")
# Seconds of preparation after which the wait is announced.
_NOTICE_AFTER = 1.0
_state = {"checked": False, "reason": None}
_decision = threading.local()       # see `decided`


def disabled_reason():
    """Why the compiled core is not used, or None when it is.

    Returns
    -------
    str or None
        ``"TLFM_COMPILED=0"`` (the variable's value) or ``"numba is not
        installed"``; None if the core is enabled.

    Examples
    --------
    >>> from tlfm import _compiled
    >>> _compiled.disabled_reason() in (None, "numba is not installed",
    ...                                 f"{_compiled.ENV_VAR}=0")
    True
    """
    value = os.environ.get(ENV_VAR, "").strip().lower()
    if value in _OFF:
        return f"{ENV_VAR}={value}"
    if not _state["checked"]:
        try:
            import numba  # noqa: F401
        except ImportError:
            _state["reason"] = "numba is not installed"
        _state["checked"] = True
    return _state["reason"]


def enabled():
    """Whether the compiled core is used (numba importable, not switched off).

    The variable is read at every call, so that a process (or a test) may
    switch the core off at any time, except within a `decided` block.

    Returns
    -------
    bool
    """
    pinned = getattr(_decision, "enabled", None)
    return disabled_reason() is None if pinned is None else pinned


@contextlib.contextmanager
def decided():
    """Within the block, `enabled` answers from one reading of the variable.

    A digital loop asks `enabled` several times per sample (its filter, its
    arm step, its Jacobian), ten thousand samples a run; reading the
    environment each time costs a few per cent of the run.  The loop decides
    once, when its simulation starts.  Blocks nest (the outermost decides)
    and are per thread.

    Yields
    ------
    bool
        The decision, `enabled` within the block.

    Examples
    --------
    >>> import os
    >>> from tlfm import _compiled
    >>> with _compiled.decided() as on:
    ...     os.environ[_compiled.ENV_VAR] = "0"
    ...     same = _compiled.enabled() == on
    ...     del os.environ[_compiled.ENV_VAR]
    >>> same
    True
    """
    outer = getattr(_decision, "enabled", None)
    if outer is None:
        _decision.enabled = disabled_reason() is None
    try:
        yield _decision.enabled
    finally:
        if outer is None:
            _decision.enabled = None


#: The file beside numba's cache of these kernels that records the digest
#: of the kernels' sources the cache was compiled from.
CACHE_STAMP = "tlfm-kernels.sha256"


def _sources_digest(folder):
    digest = hashlib.sha256()
    for path in sorted(folder.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def refresh_cache(folder=None):
    """Drop numba's cached kernels if any kernel's source has changed.

    numba keys each cached function by its own file's time stamp only, so a
    kernel whose callee (in another file) changed would load the callee's
    old code; an edited record layout then makes the loop read the wrong
    fields.  The cache beside these modules is therefore kept for one digest
    of all of their sources (`CACHE_STAMP`), and cleared when it changes.
    Nothing happens when the cache is elsewhere (``NUMBA_CACHE_DIR``) or the
    folder cannot be written: numba then keeps its own rule.

    Parameters
    ----------
    folder : pathlib.Path, optional
        The kernels' package folder; this module's if None.

    Returns
    -------
    bool
        Whether cached kernels were dropped.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from tlfm._compiled import refresh_cache
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "kernel.py").write_text("x = 1")
    >>> (folder / "__pycache__").mkdir()
    >>> _ = (folder / "__pycache__" / "kernel.f-1.py311.nbi").write_bytes(b"")
    >>> refresh_cache(folder), refresh_cache(folder)   # dropped, then kept
    (True, False)
    >>> _ = (folder / "__pycache__" / "kernel.f-1.py311.nbi").write_bytes(b"")
    >>> _ = (folder / "kernel.py").write_text("x = 2")    # a kernel edited
    >>> refresh_cache(folder), (folder / "__pycache__" / "kernel.f-1.py311.nbi").exists()
    (True, False)
    """
    folder = Path(__file__).resolve().parent if folder is None else Path(folder)
    cache = folder / "__pycache__"
    if os.environ.get("NUMBA_CACHE_DIR") or not cache.is_dir():
        return False
    digest = _sources_digest(folder)
    stamp = cache / CACHE_STAMP
    try:
        if stamp.is_file() and stamp.read_text().strip() == digest:
            return False
        stale = [p for pattern in ("*.nbi", "*.nbc") for p in cache.glob(pattern)]
        for path in stale:
            path.unlink(missing_ok=True)
        temporary = cache / f".{CACHE_STAMP}.{os.getpid()}"
        temporary.write_text(digest + "\n")
        os.replace(temporary, stamp)
    except OSError:
        return False
    return bool(stale)


def jit(function):
    """``numba.njit(cache=True)``: a kernel compiled once per machine.

    The first call clears a cache compiled from other sources
    (`refresh_cache`).
    """
    import numba
    if not _state.get("refreshed"):
        _state["refreshed"] = True
        refresh_cache()
    return numba.njit(cache=True, nogil=True)(function)


@contextlib.contextmanager
def announced(what, stream=None):
    """Announce on ``stream`` a compilation that takes more than a second.

    Wraps the first call of a group of kernels (numba compiles on first use,
    or loads from its cache): if the block is still running after
    ``_NOTICE_AFTER`` seconds, a notice says what is being prepared, and
    when it ends, how long it took.  Nothing is printed for a fast load, nor
    for a block within another (the outer one speaks for both).

    Parameters
    ----------
    what : str
        What is compiled, for the notice (e.g. ``"the compiled core"``).
    stream : file, optional
        Where the notice goes; ``sys.stderr`` if None.

    Yields
    ------
    dict
        Filled when the block ends: ``seconds`` (its duration) and
        ``announced`` (whether the notice was printed).

    Examples
    --------
    >>> import io
    >>> from tlfm import _compiled
    >>> out = io.StringIO()
    >>> with _compiled.announced("nothing", stream=out) as report:
    ...     pass
    >>> out.getvalue(), report["announced"]
    ('', False)
    """
    stream = sys.stderr if stream is None else stream
    report = {"seconds": 0.0, "announced": False}
    if getattr(_decision, "announcing", False):       # within an outer notice
        start = time.perf_counter()
        try:
            yield report
        finally:
            report["seconds"] = time.perf_counter() - start
        return
    _decision.announcing = True
    done = threading.Event()

    def announce():
        if not done.wait(_NOTICE_AFTER):
            report["announced"] = True
            print(f"tlfm: preparing {what} (compiled on its first use on this "
                  "machine, then loaded from the cache) ...", file=stream,
                  flush=True)

    notice = threading.Thread(target=announce, daemon=True)
    start = time.perf_counter()
    notice.start()
    try:
        yield report
    finally:
        _decision.announcing = False
        done.set()
        notice.join()
        report["seconds"] = time.perf_counter() - start
        if report["announced"]:
            print(f"tlfm: {what} ready in {report['seconds']:.1f} s", file=stream,
                  flush=True)
