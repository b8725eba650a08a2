"""Control of the ship's thrust: LQR design, margins, closed loop, robustness, trade-off,
integral action, output feedback and MPC (docs/control.md).

- :mod:`.lqr`: the Bryson cost on named outputs and the Riccati solution (``design_lqr``);
- :mod:`.design`: a scenario's linear model and design (``linear_model_of``,
  ``design_for_scenario``);
- :mod:`.margins`: loop-at-input gain, phase and disk margins;
- :mod:`.closed_loop`: the controller for ``simulate`` with the ship's limits, and the
  practicality figures of a run;
- :mod:`.performance`: gust cases, critical parameters, the sampled linear loop;
- :mod:`.robustness`, :mod:`.tradeoff`: off-nominal plants, weight sweeps;
- :mod:`.design_io`: the gain file (``K.nc``);
- :mod:`.integral`: integral action (station keeping) with anti-windup;
- :mod:`.sensors`, :mod:`.kalman`, :mod:`.lqg`: output feedback from real sensors;
- :mod:`.mpc`: model-predictive control on the same cost and limits (OSQP);
- :mod:`.variants`: the LQG and MPC reports of ``tetherdyn control``.

The package imports none of them: ``tetherdyn.run`` of an open-loop scenario loads no control
code (start-up).
"""
