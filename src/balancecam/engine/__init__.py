"""Engine torque model: slider-crank kinematics, rotating and reciprocating
inertia, the single-zone thermodynamic cycle, valve train, oil dipper and
friction losses, two-/four-/eight-stroke timing and multi-cylinder phasing.

One module per physics topic (pure functions over arrays):

- :mod:`.kinematics`  slider-crank, exact and the series form (thesis Eq. 49–52, 7, 17)
- :mod:`.inertia`     rotating inertia (Eq. 53–59) and reciprocating inertia torque (Eq. 8–12)
- :mod:`.thermo`      single-zone cycle: first-law update (Eq. 6), Wiebe (Eq. 87–88) and the
  double Wiebe of diesels, combustion efficiency (Eq. 65), Annand heat transfer (Eq. 89–98),
  vaporisation (Eq. 100–101)
- :mod:`.losses`      valve train (Eq. 13–15), oil dipper (Eq. 16), friction (Eq. 17–21), the
  FMEP correlation and the friction plausibility check
- :mod:`.presets`     neutral starting values for an engine known from its spec sheet (``balancecam init``)
- :mod:`.cycles`      cycle timing, valve windows, firing offsets
- :mod:`.model`       :func:`~balancecam.engine.model.run_engine`: a validated
  :class:`~balancecam.engine.config.EngineConfig` → :class:`~balancecam.engine.model.EngineCycle`,
  meeting a load target (``engine.load``) first when one is given (:func:`~balancecam.engine.model.solve_load`)
"""
