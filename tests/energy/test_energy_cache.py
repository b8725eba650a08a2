"""The derivation cache executes only code it generated itself (HMAC with a private key)."""
from __future__ import annotations

import os

import numpy as np
import pytest

from tetherdyn.energy import cache

KIND, N = "chain", 1
Q, U = np.array([0.3, -0.2]), np.array([0.1, 0.05])
P = np.linspace(0.5, 1.5, len(cache.derive.PARAMETERS))


@pytest.fixture()
def cache_folder(tmp_path, monkeypatch):
    monkeypatch.setenv("TETHERDYN_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "energy"


def _cached_file(folder):
    (path,) = folder.glob(f"{KIND}_n{N}_*.py")
    return path


def _planted(tmp_path) -> tuple[str, os.PathLike]:
    """Python that leaves a marker file when it is executed."""
    marker = tmp_path / "executed"
    return f"open({str(marker)!r}, 'w').close()\nraise SystemExit('tampered code ran')\n", marker


def test_tampered_cache_file_is_derived_again_and_never_executed(cache_folder, tmp_path):
    reference = cache.load(KIND, N)["mass"](Q, P)
    path = _cached_file(cache_folder)
    first, _, source = path.read_text().partition("\n")
    assert first.startswith(cache.HMAC_PREFIX)
    planted, marker = _planted(tmp_path)
    path.write_text(f"{first}\n{planted}{source}")  # the old signature over new code
    with pytest.warns(RuntimeWarning, match="integrity check"):
        functions = cache.load(KIND, N)
    assert not marker.exists()
    np.testing.assert_array_equal(functions["mass"](Q, P), reference)
    assert planted not in path.read_text()  # rewritten with the derived source
    # an attacker's own plain hash (no key) does not pass either
    import hashlib

    path.write_text(f"{cache.HMAC_PREFIX}{hashlib.sha256(planted.encode()).hexdigest()}\n{planted}")
    with pytest.warns(RuntimeWarning, match="integrity check"):
        cache.load(KIND, N)
    assert not marker.exists()
    # the untouched file is used again without a warning
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(cache.load(KIND, N)["mass"](Q, P), reference)


@pytest.mark.skipif(not hasattr(os, "getuid"), reason="POSIX permissions")
def test_a_key_others_can_read_makes_the_cache_untrusted(cache_folder, tmp_path):
    cache.load(KIND, N)
    key_file = cache_folder / ".key"
    assert key_file.stat().st_mode & 0o777 == 0o600
    path = _cached_file(cache_folder)
    planted, marker = _planted(tmp_path)
    # a file signed with the key, which anyone could have read: not executed
    key_file.chmod(0o644)
    path.write_text(f"{cache.HMAC_PREFIX}{cache._signature(key_file.read_bytes().strip(), KIND, N, planted)}"
                    f"\n{planted}")
    with pytest.warns(RuntimeWarning, match="not private"):
        functions = cache.load(KIND, N)
    assert not marker.exists()
    assert functions["h"](Q, U, P).size == 2 * N  # derived afresh
    assert path.read_text().endswith(planted)  # and the untrusted cache left alone
