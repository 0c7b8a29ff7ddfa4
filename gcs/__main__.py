"""``python -m gcs`` is the ``cooplift`` command."""

import sys

from gcs.cli import main

sys.exit(main())
