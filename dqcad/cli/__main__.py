"""Run the command line as `python -m dqcad.cli`."""

import sys

from dqcad.cli import main

if __name__ == "__main__":
    sys.exit(main())
