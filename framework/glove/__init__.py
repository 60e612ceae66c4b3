"""Pisa/IIT SoftHand data-glove sensorisation and calibration (thesis section 5.4).

- :mod:`~mantra.glove.mapping`: voltages -> normalised flexion -> 19 joint angles
  (eq. 5.22-5.24), range and stuck-sensor checks;
- :mod:`~mantra.glove.calibration`: two-pose calibration and the eq. 5.25 line, as
  estimators with npz save/load;
- :mod:`~mantra.glove.stream`: serial, UDP, CSV and simulated sources at 100 Hz, dropped
  samples;
- :mod:`~mantra.glove.bench`: the section 5.4.1 bench and a simulated five-finger glove;
- :mod:`~mantra.glove.stats`, :mod:`~mantra.glove.evaluation`: Table 5.1 agreement, ICC,
  error by angle range, the report;
- :mod:`~mantra.glove.plots`, :mod:`~mantra.glove.overlay`: Fig. 5.7 and Fig. 5.8.

The sensor component is ``softhand_glove`` (``mantra.registry.get("sensor",
"softhand_glove")``); the commands are ``mantra glove calibrate|evaluate``.
"""
