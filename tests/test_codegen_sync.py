"""generated/c and generated/casadi are exactly what codegen writes from generated/derived.json."""
from __future__ import annotations

import difflib

from codegen.generate import generate


def test_codegen_output_is_in_sync(root, tmp_path):
    generate(tmp_path, root / "generated" / "derived.json")
    for sub in ("c", "casadi"):
        fresh = sorted(p.relative_to(tmp_path / sub) for p in (tmp_path / sub).rglob("*") if p.is_file())
        committed = sorted(p.relative_to(root / "generated" / sub)
                           for p in (root / "generated" / sub).rglob("*") if p.is_file())
        assert fresh == committed, f"generated/{sub}: file list differs; run `make regen`"
        for rel in fresh:
            a, b = (root / "generated" / sub / rel).read_bytes(), (tmp_path / sub / rel).read_bytes()
            if a != b:
                try:
                    diff = "".join(difflib.unified_diff(a.decode().splitlines(True), b.decode().splitlines(True),
                                                        f"committed/{rel}", f"fresh/{rel}", n=1))[:4000]
                except UnicodeDecodeError:
                    diff = "(binary)"
                raise AssertionError(f"generated/{sub}/{rel} is stale; run `make regen`:\n{diff}")


def test_generated_files_carry_a_do_not_edit_header(root):
    for path in (root / "generated" / "c").iterdir():
        head = path.read_text().splitlines()[0] if path.suffix != ".json" else path.read_text()[:400]
        assert "do not edit" in head and "CasADi" in head and "SymPy" in head, path
    assert "do not edit" in (root / "generated" / "casadi" / "MANIFEST.json").read_text()
