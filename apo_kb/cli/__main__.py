"""``python -m apo_kb.cli``."""

import sys

from .main import main

sys.exit(main())
