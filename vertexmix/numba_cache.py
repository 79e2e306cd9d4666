"""Where numba keeps vertexmix's compiled kernels.

Every kernel is compiled with ``cache=True``. By default numba writes its cache files next
to the source, in ``__pycache__`` inside the installed package. For an installed (non
editable) vertexmix that is site-packages, and the files outlive the package: a later
``pip install -e .`` removes the sources but leaves a folder of cache files behind, which
Python then imports as an empty namespace package in place of the editable install.

So, unless the user has chosen a folder with ``NUMBA_CACHE_DIR``, vertexmix points numba at
the user's cache folder before any kernel is compiled:

* ``$XDG_CACHE_HOME/vertexmix/numba`` (default ``~/.cache/vertexmix/numba``) on Linux and
  other POSIX systems, ``~/Library/Caches/vertexmix/numba`` on macOS,
  ``%LOCALAPPDATA%\\vertexmix\\numba`` on Windows.

The variable is set in ``os.environ`` so that worker processes (sweeps, studies) share the
same cache; numba's own configuration is updated too when numba was imported first.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def default_cache_dir() -> Path:
    """The per-user folder for vertexmix's numba cache on this platform."""
    if sys.platform == "win32":
        base = os.environ.get("LOCALAPPDATA") or str(Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = str(Path.home() / "Library" / "Caches")
    else:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "vertexmix" / "numba"


def configure() -> str:
    """Set ``NUMBA_CACHE_DIR`` to :func:`default_cache_dir` unless it is set already;
    returns the folder in use."""
    folder = os.environ.get("NUMBA_CACHE_DIR")
    if not folder:
        folder = str(default_cache_dir())
        os.environ["NUMBA_CACHE_DIR"] = folder
        numba = sys.modules.get("numba")
        if numba is not None:  # numba read its configuration already
            numba.config.CACHE_DIR = folder
    return folder
