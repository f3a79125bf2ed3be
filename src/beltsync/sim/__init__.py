"""Simulation of resolved diagrams: :func:`beltsync.sim.run.simulate`.

See ``README.md`` in this folder for the modules and the rules of a step
(:mod:`beltsync.sim.semantics`).
"""
