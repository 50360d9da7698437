"""`python -m derivations OUTPUT_DIR [WALKER ...]`: derive each walker (all of walkers/ by default)
and write OUTPUT_DIR/<walker>/{derived.json, equations.tex, errata.json}."""
import sys
from pathlib import Path

from derivations.generate import generate
from pipeline import freshness

if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("generated")
    for walker in sys.argv[2:] or freshness.walkers():
        for path in generate(out / walker, walker):
            print(f"wrote {path}")
