"""`python -m rimless`: the command line (rimless.cli)."""
import sys

from rimless.cli import main

sys.exit(main())
