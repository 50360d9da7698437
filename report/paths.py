"""Where the report stage reads and writes: the one place its paths are spelled."""
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BUILD = ROOT / "report" / "build"
FIGURES = BUILD / "figures"
TEMPLATES = ROOT / "report" / "templates"
GENERATED = ROOT / "generated" / "rimless_wheel"   # the report is the rimless wheel's
# The simplest walker's errata (Garcia et al.'s Table 1), as its derivation records them.
SIMPLEST_ERRATA = ROOT / "generated" / "simplest_walker" / "errata.json"
VERIFICATION = BUILD / "verification.json"
SWEEPS = BUILD / "sweeps.json"
BENCH = BUILD / "bench.json"
HEADLINE = BUILD / "headline.json"
DEADBEAT = BUILD / "deadbeat.json"
STEP_MAP = BUILD / "step_map.json"
DESIGN = BUILD / "design.json"
DEFAULT_PARAMS = ROOT / "params" / "paper.toml"
ATLAS = BUILD / "atlas.json"
POSTURE = BUILD / "posture.json"            # the compass biped that holds its posture (report/posture_data.py)
