"""``cooplift tui``: the terminal mission launcher.

``CoopliftApp(TuiSettings(...))`` is the Textual app; ``run_tui(settings)`` runs it.
Modules by concern: ``catalog`` (missions + preflight), ``process`` (the flight as a
child process, abort escalation), ``followers`` (tails of csv/jsonl/tlog),
``vehicles`` and ``model`` (what is shown), ``sources`` (live and replay),
``widgets``, ``run_screen``, ``mission_screen``, ``dialogs``, ``app``.
"""

from .app import CoopliftApp, TuiSettings, run_tui, settings_from

__all__ = ["CoopliftApp", "TuiSettings", "run_tui", "settings_from"]
