"""``python -m auvfleet`` runs the command line."""

import sys

from auvfleet.cli import main

sys.exit(main())
