"""``python -m gcs`` is the ``cooplift`` command."""

import sys

from gcs.app.cli import main

sys.exit(main())
