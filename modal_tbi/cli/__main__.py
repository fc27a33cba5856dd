"""``python -m modal_tbi.cli`` runs the command-line interface (as ``python -m modal_tbi``)."""

import sys

from . import main

sys.exit(main())
