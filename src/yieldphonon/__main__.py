"""``python -m yieldphonon``."""

import sys

from yieldphonon.cli import main

sys.exit(main())
