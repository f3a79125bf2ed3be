"""The paper's engagement written by hand as one fused numba function
(:mod:`.fused_engagement`, its parameters read from a model of
``diagrams/engagement.yaml`` by :mod:`.fused_model`): the yardstick ``beltsync bench``
measures the generic fast path against, added through the extension point
``beltsync.bench`` (:mod:`beltsync.bench.run`).
"""
