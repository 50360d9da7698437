"""`python -m report.check_params FILE`: validate a parameters file; one line and exit 2 if bad."""
import sys
from pathlib import Path

import rimless

if __name__ == "__main__":
    try:
        rimless.load_experiment(Path(sys.argv[1]))
    except (rimless.GaitError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
