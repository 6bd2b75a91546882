"""``python -m mjws.cli``: the same as the ``mjws`` console script."""

import sys

from mjws.cli.app import main

sys.exit(main())
