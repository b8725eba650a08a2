"""The public surface: every exported name resolves and says what it is."""
from __future__ import annotations

import pytest

import tetherdyn


@pytest.mark.parametrize("name", [n for n in tetherdyn.__all__ if n != "__version__"])
def test_public_name_resolves_with_a_docstring(name):
    obj = getattr(tetherdyn, name)
    assert (obj.__doc__ or "").strip(), f"tetherdyn.{name} has no docstring"


def test_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'simulat'"):
        tetherdyn.simulat  # noqa: B018


# Each order of imports runs in a fresh interpreter: the test process has imported the
# submodules long before, which is exactly the state that used to hide the functions.
_CHECK_NAMES = """
import importlib, inspect, types
import tetherdyn
for name in tetherdyn.__all__[1:]:
    obj = getattr(tetherdyn, name)
    assert not isinstance(obj, types.ModuleType), f"tetherdyn.{name} is a module"
    assert inspect.isfunction(obj) or inspect.isclass(obj), f"tetherdyn.{name}: {obj!r}"
    assert obj.__module__ == tetherdyn._API[name], (name, obj.__module__)
from tetherdyn import simulate, linearize, modes, load_scenario
assert all(inspect.isfunction(f) for f in (simulate, linearize, modes, load_scenario))
assert isinstance(importlib.import_module("tetherdyn.solvers.simulate"), types.ModuleType)
"""

_IMPORT_ORDERS = {
    "submodules first": "import tetherdyn.solvers.simulate, tetherdyn.solvers.linearize\n"
                        "import tetherdyn.solvers.modes\n",
    "names, then submodules": "from tetherdyn import simulate, linearize, modes\n"
                              "import tetherdyn.solvers.simulate, tetherdyn.solvers.linearize\n"
                              "import tetherdyn.solvers.modes\n",
    "from the submodules": "from tetherdyn.solvers.simulate import simulate\n"
                           "from tetherdyn.solvers.modes import modes\n"
                           "from tetherdyn.solvers.linearize import linearize\n",
    "nothing first": "",
}


@pytest.mark.parametrize("order", list(_IMPORT_ORDERS))
def test_public_names_are_the_functions_whatever_was_imported_first(order):
    import subprocess
    import sys

    code = _IMPORT_ORDERS[order] + _CHECK_NAMES
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr


def test_dir_lists_the_public_names():
    assert set(tetherdyn.__all__) <= set(dir(tetherdyn))
