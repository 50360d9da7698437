"""generated/ is source: staleness is decided by content (pipeline/freshness.py), regeneration is
atomic (pipeline/atomic.py), and a fresh clone's make regenerates nothing."""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from pipeline import atomic, freshness


def test_committed_generated_tree_is_fresh(root):
    """Every input each stage read is what the checkout holds now: no edit since `make regen`."""
    for stage in freshness.all_stages(root):
        assert freshness.changed(stage, root) == [], freshness.stale_message(stage, root)


@pytest.mark.pipeline   # the second tier: a fresh-clone copy and make -n
def test_an_edit_makes_exactly_its_stage_stale_and_make_warns(root, tmp_path, copy_checkout):
    """A one-character edit of a derivation makes derive stale (naming the file); `make lib`'s
    warning says so in one line naming `make regen`, and no target of make rewrites generated/."""
    dest = copy_checkout(root, tmp_path / "repo")
    for stage in freshness.all_stages(dest):
        assert freshness.changed(stage, dest) == []
    model = dest / "walkers" / "rimless_wheel" / "derivation" / "model.py"
    model.write_text(model.read_text() + "\n# an edit\n")
    stages = freshness.stages("rimless_wheel", dest)
    assert freshness.changed(stages["derive"], dest) == ["walkers/rimless_wheel/derivation/model.py"]
    assert freshness.changed(stages["codegen"], dest) == []   # derived.json itself is unchanged
    proc = subprocess.run([sys.executable, "-m", "pipeline.freshness", "warn"], cwd=dest, capture_output=True,
                          text=True, check=True)
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "walkers/rimless_wheel/derivation/model.py" in lines[0] and "make regen" in lines[0], \
        proc.stderr
    # File times say nothing: generated/ older than every input is still fresh by content.
    model.write_text(model.read_text().removesuffix("\n# an edit\n"))
    old = time.time() - 10 * 365 * 86400
    for path in (dest / "generated").rglob("*"):
        os.utime(path, (old, old))
    assert all(freshness.changed(stage, dest) == [] for stage in freshness.all_stages(dest))
    # make's plan for the library and the report names no derivation and no code generation.
    for target in ("lib", "report"):
        plan = subprocess.run(["make", "-n", target, f"VENV={Path(sys.executable).parent.parent}"], cwd=dest,
                              capture_output=True, text=True, check=True).stdout
        assert "-m derivations" not in plan and "-m codegen" not in plan, plan


def test_a_stale_flag_in_the_record_reads_as_stale(tmp_path):
    """An output that records no digests (a tree from before this record existed) is stale."""
    stage = freshness.Stage("x", ("in/*.txt",), "out.json", "make x")
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "a.txt").write_text("a")
    assert freshness.changed(stage, tmp_path) is None
    (tmp_path / "out.json").write_text(json.dumps({freshness.KEY: freshness.digests(stage, tmp_path)}))
    assert freshness.changed(stage, tmp_path) == []
    (tmp_path / "in" / "b.txt").write_text("b")
    assert freshness.changed(stage, tmp_path) == ["in/b.txt"]


def test_replace_files_keeps_unchanged_files_and_their_times(tmp_path):
    atomic.replace_files(tmp_path, {"a.txt": "one", "b.txt": "two"})
    old = time.time() - 1000
    os.utime(tmp_path / "a.txt", (old, old))
    atomic.replace_files(tmp_path, {"a.txt": "one", "b.txt": "three"})
    assert (tmp_path / "a.txt").stat().st_mtime == pytest.approx(old)
    assert (tmp_path / "b.txt").read_text() == "three"
    assert not list(tmp_path.glob(atomic.SCRATCH_PREFIX + "*"))


def test_replaced_directories_leave_the_old_tree_on_any_exception(tmp_path):
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "x").write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic.replaced_directories(tmp_path, ("c",)) as scratch:
        (scratch / "c").mkdir()
        (scratch / "c" / "x").write_text("new, half written")
        raise KeyboardInterrupt
    assert (tmp_path / "c" / "x").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c"]
    with atomic.replaced_directories(tmp_path, ("c",)) as scratch:
        (scratch / "c").mkdir()
        (scratch / "c" / "x").write_text("new")
    assert (tmp_path / "c" / "x").read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c"]


def _tree(directory: Path) -> dict[str, bytes]:
    return {p.relative_to(directory).as_posix(): p.read_bytes() for p in sorted(directory.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("how", [signal.SIGKILL, signal.SIGINT], ids=["SIGKILL", "SIGINT"])
@pytest.mark.pipeline   # the second tier: reruns codegen
def test_interrupted_codegen_leaves_the_committed_tree_intact(root, tmp_path, how):
    """codegen is stopped once it has begun its new tree (the old code deleted generated/rimless_wheel/c and
    generated/rimless_wheel/casadi at this point, and a kill left them empty): the generated/ it was rewriting is
    byte for byte the committed one; a SIGINT removes the scratch, a SIGKILL leaves it for the next
    run to remove, and git ignores it."""
    shutil.copytree(root / "generated", tmp_path / "generated")
    out = tmp_path / "generated" / "rimless_wheel"
    before = _tree(out)
    proc = subprocess.Popen([sys.executable, "-m", "codegen.generate", str(tmp_path / "generated"), "rimless_wheel"],
                            cwd=root, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    try:
        while not any(out.glob(f"{atomic.SCRATCH_PREFIX}*/c")):
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            assert time.monotonic() < deadline, "codegen never began its tree"
            time.sleep(0.05)
        proc.send_signal(how)
        # A SIGINT lands when CasADi's current call returns to Python (seconds, more on a loaded
        # machine): the test waits for it rather than timing it.
        proc.wait(timeout=900)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0
    scratch = [p for p in out.iterdir() if p.name.startswith(atomic.SCRATCH_PREFIX)]
    assert _tree(out / "c") == {k[2:]: v for k, v in before.items() if k.startswith("c/")}
    assert _tree(out / "casadi") == {k[7:]: v for k, v in before.items() if k.startswith("casadi/")}
    if how == signal.SIGINT:
        assert scratch == []
    ignored = subprocess.run(["git", "check-ignore", "-q", "generated/rimless_wheel/.scratch-abc/c/rimless.c"], cwd=root, check=False)
    assert ignored.returncode == 0


@pytest.mark.pipeline   # the second tier: reruns make derive in a copy
def test_ctrl_c_during_make_derive_leaves_generated_intact(root, tmp_path, copy_checkout):
    """SIGINT to `make derive`'s process group while SymPy derives: make deletes no target (the
    stages are not file targets) and the derivation writes nothing, so every committed file stays."""
    dest = copy_checkout(root, tmp_path / "repo")
    before = _tree(dest / "generated")
    model = dest / "walkers" / "rimless_wheel" / "derivation" / "model.py"
    model.write_text(model.read_text() + "\n# an edit: derive is stale and runs\n")
    proc = subprocess.Popen(["make", "--no-print-directory", "derive", f"VENV={Path(sys.executable).parent.parent}"],
                            cwd=dest,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        assert proc.stdout is not None
        # The walkers before the edited one are fresh and say so; the rimless wheel's derivation runs.
        line = proc.stdout.readline()
        while line and "-m derivations" not in line:
            assert "unchanged" in line, line
            line = proc.stdout.readline()
        assert "-m derivations generated rimless_wheel" in line, line
        time.sleep(2.0)   # into SymPy's work
        assert proc.poll() is None
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode != 0
    assert _tree(dest / "generated") == before
