"""Running a mission's control loop: the per-cycle logic shared by ``sim`` and ``fly``
(``cycle``), the flight lifecycle over the link (``lifecycle``, ``phases``, ``takeoff``,
``abort``), its pacing (lockstep or wall clock), the monitors, latency compensation,
and the run's records (``recorder``, ``events``, ``metrics``). Knows nothing of the
simulator: ``gcs.app`` assembles a run from its pieces."""
