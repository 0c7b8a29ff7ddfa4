"""The exit codes of every ``cooplift`` command, in one place (README, ``--help``).

A leaf module: the lifecycle, the command line and the TUI (which reads a child's code)
all import it.
"""

from __future__ import annotations

from enum import IntEnum


class ExitCode(IntEnum):
    OK = 0  # check: feasible; sim, fly, bridge: completed
    FAILED = 1  # check: infeasible; sim: aborted; fly: aborted by a monitor, refused, Ctrl-C
    INVALID = 2  # an invalid mission, sweep, flag or file (one line names it)
    LINK = 3  # fly, bridge: a vehicle or the tracker never appeared, a port, no Dask cluster


# How the TUI names a finished child's code.
MEANING = {ExitCode.OK: "completed", ExitCode.FAILED: "aborted",
           ExitCode.INVALID: "invalid mission", ExitCode.LINK: "link failure"}

# Per command, what each code means (every subcommand's --help ends with this).
HELP = """exit codes:
  check:  0 feasible, 1 infeasible (first violation printed), 2 invalid mission/arguments
  sim:    0 completed, 1 aborted (infeasible, slack cable, a limit broken, Ctrl-C),
          2 invalid mission/arguments
  fly:    0 completed, 1 aborted by a monitor (or refused, infeasible, Ctrl-C),
          2 invalid mission/arguments, 3 a link could not be established
  bridge: 0 stopped by Ctrl-C/SIGTERM, 1 the simulation loop failed,
          2 invalid mission/arguments, 3 a port could not be bound
  sweep:  0 every run succeeded (or --min-success of them), 1 runs failed or
          interrupted, 2 invalid sweep/arguments, 3 no Dask cluster"""
