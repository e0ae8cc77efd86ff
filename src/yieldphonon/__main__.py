"""``python -m yieldphonon``."""

import sys

try:
    from yieldphonon.cli import main
except KeyboardInterrupt:  # Ctrl-C while importing: nothing was written
    sys.exit(130)

sys.exit(main())
