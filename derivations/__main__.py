"""`python -m derivations OUTPUT_DIR`: derive every result and write generated files."""
import sys
from pathlib import Path

from derivations.generate import generate

if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("generated")
    for path in generate(out):
        print(f"wrote {path}")
