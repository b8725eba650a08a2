"""Scenario schema: the pydantic models behind a scenario TOML file, one module per section.

Every field is SI (m, kg, s, N, Pa); angles in TOML are degrees where the
field name says ``_deg``. Unknown keys are errors (``extra="forbid"``), so a
misspelt option never passes silently. Numbers are strict: ``true`` or ``"2.0"`` is not a
number, ``2.5`` is not an integer; every float is finite and inside a physically sensible
range (the range is in the error message). Cross-field checks of a table run even when
some of its fields are bad, on the fields that are good, so that one validation reports
every problem at once. The field types and the :class:`~tetherdyn.scenarios.fields.Strict`
base live in :mod:`tetherdyn.scenarios.fields`.

Modules: :mod:`.environment` (atmosphere, wind, gusts, turbulence), :mod:`.tether` (tether,
wall allowables, fatigue curve, balloon), :mod:`.ends` (base, prescribed motion, ship, top),
:mod:`.simulation` (integration and output), :mod:`.control` (LQR, integral action, sensors,
estimator, MPC) and :mod:`.scenario` (the root :class:`~.scenario.Scenario` and its checks
across sections). Import each name from its module; this package exports none.
"""
