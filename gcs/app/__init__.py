"""Assembling a run: the ``cooplift`` command line and the setup of ``sim``, ``fly`` and
``bridge`` (the mission's run-time views, the embedded or PX4 bridge, link faults, kernel
preparation, console output and plots). The only ground-station package that imports
``sim_bridge``; the packages below it (``runner``, ``link``, ``mission``, the math) never
import it, so flying real vehicles does not load the simulator."""
