"""The engagement beyond the paper: guidance laws side by side and capture-region maps.

- :mod:`beltsync.capture.laws`: the engagement under each guidance law;
- :mod:`beltsync.capture.runs`: one run as one row, many runs through one scheduler;
- :mod:`beltsync.capture.study`: capture studies (``studies/capture.yaml``);
- :mod:`beltsync.capture.figures`: the maps;
- :mod:`beltsync.capture.report`: the comparison report's sections
  (``beltsync report studies/guidance.yaml``).

``python -m beltsync.capture STUDY.yaml`` runs a capture study (docs/guidance.md).
"""
