"""``python -m stickslip.cli``."""
import sys

from . import main

sys.exit(main())
