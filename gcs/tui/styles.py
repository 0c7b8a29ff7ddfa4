"""Textual CSS of the app (kept in Python so it ships with the package)."""

CSS = """
#missions { width: 34; border-right: solid $primary; }
#detail-box { padding: 0 1; }
#status { height: auto; max-height: 2; background: $boost; }
VehicleTable { height: auto; max-height: 10; }
#load { height: auto; max-height: 2; }
#plots { height: 1fr; min-height: 5; }
SeriesPlot { width: 1fr; }
#results { height: auto; max-height: 6; background: $boost; }
#events { height: 5; min-height: 3; border-top: solid $primary; }
ConfirmScreen, ConnectScreen, OpenRunScreen { align: center middle; }
#dialog { width: 72; max-width: 100%; height: auto; max-height: 100%;
          border: thick $primary; padding: 0 1; background: $surface; }
#dialog.danger { border: thick $error; }
#dialog-buttons { height: auto; align-horizontal: center; }
#dialog-buttons Button { margin: 0 1; }
#runs { height: auto; max-height: 12; }
"""
