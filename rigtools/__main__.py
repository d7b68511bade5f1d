import sys

from rigtools.cli import main

sys.exit(main())
