"""beltsync: a block-diagram control-systems toolbox.

Its flagship model is a planar two-link arm guided by the linear homing guidance law
onto a slot on a moving belt, driven by a computed-torque PI controller and simulated
with fixed-step ODE5 (see ``docs/`` and the README).
"""

__version__ = "0.1.0"
