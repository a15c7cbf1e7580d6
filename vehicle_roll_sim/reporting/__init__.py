"""The reporting layer, above physics, CarSim and tuning: figures and the HTML report.

* :mod:`~vehicle_roll_sim.reporting.plots`: roll-angle and roll-rate figures (matplotlib,
  Agg backend), used by the report and the demos;
* :mod:`~vehicle_roll_sim.reporting.report`: ``vrs report``, the validation report of a
  tuning run (``report.html``, ``report.json`` and the figures).

Nothing below this layer imports it.
"""
