"""Numerics on the assembled model: the banded Jacobian and banded LU (:mod:`.jacobian`), the
closed-form tangent matrices M, C, K (:mod:`.tangent`), damped Newton with continuation
(:mod:`.equilibrium`)."""
