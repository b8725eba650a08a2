"""Where numba keeps the compiled kernels: a folder named by a hash of the kernels' sources.

numba checks a cached kernel against its own source file only, not against the kernels it
calls and inlines from other files (numba's cache keys on the defining file's time stamp), so
after an edit or a ``git pull`` that changed, say, ``physics/balloon.py`` but not
``numerics/jacobian.py``, the cached Jacobian would still hold the old balloon terms: silently
wrong derivatives. Keying the whole cache folder by the content of every module that defines
kernels makes any such change start a fresh folder. Base folder: the user's
``NUMBA_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/tetherdyn/numba`` (``~/.cache/...``). The
variable is then set to the keyed folder, which child processes inherit: a base that already
is a keyed folder stands for its parent, so a child of a child finds the same kernels.

Imports no numba: :mod:`tetherdyn` calls :func:`use_keyed_cache_dir` before any kernel is
defined.
"""
from __future__ import annotations

import hashlib
import os
import re
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
KERNEL_MARK = b"@njit"  # a module defining kernels
KEYED = re.compile(r"tetherdyn-[0-9a-f]{16}")  # a folder named by :func:`cache_key`


def kernel_sources(root: Path = PACKAGE) -> list[Path]:
    """The modules under ``root`` that define numba kernels, sorted."""
    return sorted(p for p in root.rglob("*.py") if KERNEL_MARK in p.read_bytes())


def cache_key(root: Path = PACKAGE) -> str:
    """16 hex digits of the SHA-256 of the kernel modules' paths (relative to ``root``) and
    contents, and of the Python version (numba's cached code is per interpreter)."""
    digest = hashlib.sha256(sys.version.encode())
    for path in kernel_sources(root):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def keyed_cache_dir(root: Path = PACKAGE) -> Path:
    """The cache folder of the current kernel sources (see the module docstring)."""
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"),
        "tetherdyn", "numba")
    base = Path(base)
    if KEYED.fullmatch(base.name):  # inherited from a parent process (use_keyed_cache_dir)
        base = base.parent
    return base / f"tetherdyn-{cache_key(root)}"


def use_keyed_cache_dir() -> None:
    """Point numba at :func:`keyed_cache_dir` (the environment variable when numba is not
    loaded yet, numba's live setting when it is; kernels defined later use it)."""
    folder = str(keyed_cache_dir())
    os.environ["NUMBA_CACHE_DIR"] = folder
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.CACHE_DIR = folder
