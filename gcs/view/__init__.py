"""Seeing a flight: a live 3-D view in Rerun and the run as MCAP for Foxglove.

``scene`` turns the run's cycle records into plain arrays (poses, thrust arrows,
cables coloured by tension); ``rerun_log`` and ``mcap_log`` write them; ``views`` fans
one run's records and events out to whichever were asked for; ``export`` rebuilds
them from a finished run's folder. Nothing here feeds back into the flight.
"""
