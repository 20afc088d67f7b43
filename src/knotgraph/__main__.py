"""Run the command line: ``python -m knotgraph``."""

import sys

from knotgraph.cli import main

if __name__ == "__main__":
    sys.exit(main())
