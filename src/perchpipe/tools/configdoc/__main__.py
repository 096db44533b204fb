"""``python -m perchpipe.tools.configdoc [--check] [--root DIR]``: write or check config/README.md."""

import sys

from perchpipe.tools.configdoc import main

sys.exit(main())
