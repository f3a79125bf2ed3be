"""The interactive view of a diagram and its run: one self-contained HTML page
(:mod:`beltsync.view.page`), the signals behind the drawn wires
(:mod:`beltsync.view.signals`), the side panel (:mod:`beltsync.view.side`), the local
server of ``beltsync serve`` (:mod:`beltsync.view.server`) and what notebooks show
(:mod:`beltsync.view.notebook`). ``beltsync.api`` puts them behind
``beltsync view``, ``beltsync serve`` and ``Model.view()``."""
