"""``python -m aaria``: the ``aaria`` command."""

import sys

from aaria.cli import main

if __name__ == "__main__":
    sys.exit(main())
