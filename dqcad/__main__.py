"""Run the command line as `python -m dqcad`."""

import sys

from dqcad.cli import main

if __name__ == "__main__":
    sys.exit(main())
