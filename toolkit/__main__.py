"""python -m toolkit <command>: see toolkit/cli."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
