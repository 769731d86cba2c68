"""Validation of flightsim's models against JSBSim's six-degree-of-freedom model: ``flightsim validate``.

A case file (``validation/cases/*.yaml``) names a JSBSim aircraft, a start condition, a climb or a level
turn, a measuring window, the models of ours to compare and the tolerances. JSBSim flies it under a small
autopilot; our models fly the same flight from JSBSim's initial state with JSBSim's thrust and attitude
histories; the same figures are measured on every flight and checked against the committed reference
results (regression bands) and against JSBSim (fidelity limits).

Modules, in the order of the data flow:

* :mod:`validation.cases`: case files -> frozen :class:`~validation.cases.Case` (SI);
* :mod:`validation.jsbsim_flight` and :mod:`validation.autopilot`: JSBSim's flight -> a flightsim Trajectory;
* :mod:`validation.models`: our models, registered by name, built from JSBSim's trim and flown through its flight;
* :mod:`validation.figures`: what is measured (climb rate, turn rate, circle fit, differences...);
* :mod:`validation.runner`: a case's flights, figures and checks; :mod:`validation.reference`: golden files;
* :mod:`validation.report`: terminal tables, Markdown, JUnit XML, JSON, logs and figures;
* :mod:`validation.cli`: the ``validate`` click command.

``validation/README.md`` documents the choices (parameters, input pairing, definitions of the figures).
"""
