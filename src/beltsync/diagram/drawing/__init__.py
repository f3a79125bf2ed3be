"""Block diagrams drawn as people draw them: a layered layout with orthogonal wires.

:func:`~beltsync.diagram.drawing.scene.scene` lays a model out as data (figure
coordinates, pt); :func:`~beltsync.diagram.drawing.render.render` draws that data with
matplotlib. :mod:`beltsync.diagram.draw` puts the two together.
"""
