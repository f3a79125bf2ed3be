"""The engagement beyond the paper: guidance laws side by side and capture-region maps.

- :mod:`beltsync_assembly_line.capture.laws`: the engagement under each guidance law;
- :mod:`beltsync_assembly_line.capture.runs`: a capture row from a sweep's row (the runs are sweeps,
  :mod:`beltsync.sweep`), the five configurations through the sweep runner;
- :mod:`beltsync_assembly_line.capture.study`: capture studies (``studies/capture.yaml``: map and
  ladder sweeps, their tables read and summarised);
- :mod:`beltsync_assembly_line.capture.figures`: the maps;
- :mod:`beltsync_assembly_line.capture.report`: the comparison report's sections
  (``beltsync report studies/guidance.yaml``).

``python -m beltsync_assembly_line.capture STUDY.yaml`` runs a capture study (docs/guidance.md).
"""
