"""``python -m wbcomp.falling [ROBOT]``: regenerate a committed protective motion (BHR-6P)."""

import sys

from .protective_motion import main

main(*sys.argv[1:2])
