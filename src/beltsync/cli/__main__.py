"""``python -m beltsync.cli``: the ``beltsync`` command."""

import sys

from beltsync.cli import main

if __name__ == "__main__":      # importing the module (pkgutil, docs tools) runs nothing
    sys.exit(main())
