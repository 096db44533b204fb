"""``python -m perchpipe.tools.cli``: the ``perchpipe`` command."""

import sys

from perchpipe.tools.cli.main import main

sys.exit(main())
