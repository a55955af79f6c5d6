"""Wherever it is installed (issue 20): a read-only copy of the package, run by an account
that can write neither the package nor its home, simulates with its compiled-code caches
moved to a writable place; with no writable place at all, numba's functions run uncached."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import pytest

import fsmrac_cli
from fsmrac_cli import caches

from conftest import CONFIGS, ROOT

NOBODY = 65534


def _as_unprivileged(tmp_path: Path) -> list[str]:
    """A command prefix that runs as an account without write access to root's files: the
    user nobody when it can reach this interpreter, else root without any capability (then
    file permissions bind it like any user). Skips when neither exists."""
    if os.geteuid() != 0:
        return []  # already unprivileged
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("running as root and setpriv (util-linux) is missing: no way to drop privileges")
    nobody = [setpriv, f"--reuid={NOBODY}", f"--regid={NOBODY}", "--clear-groups"]
    probe = subprocess.run([*nobody, sys.executable, "-c", "import numba, h5py"], capture_output=True)
    if probe.returncode == 0:
        return nobody
    # this interpreter lives where nobody cannot read it (e.g. under /root): drop every capability
    capless = [setpriv, "--bounding-set=-all", "--inh-caps=-all", "--no-new-privs"]
    probe = tmp_path / "probe"
    probe.write_text("")
    probe.chmod(0o444)
    denied = subprocess.run([*capless, "sh", "-c", f"echo x > {probe}"], capture_output=True)
    probe.unlink()
    if denied.returncode == 0:
        pytest.skip("no unprivileged account: nobody cannot run this interpreter and dropping capabilities "
                    "does not make root obey file permissions here")
    return capless


def _read_only_copy(tmp_path: Path) -> Path:
    site = tmp_path / "site"
    shutil.copytree(ROOT / "fsmrac_cli", site / "fsmrac_cli", ignore=shutil.ignore_patterns("__pycache__"))
    for path in [site, *site.rglob("*")]:
        path.chmod(path.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    return site


def _open(directory: Path) -> Path:
    directory.mkdir(parents=True, exist_ok=True)
    directory.chmod(0o777)
    return directory


@pytest.fixture
def open_tmp():
    """A directory other accounts can reach (pytest's own is private to root)."""
    path = Path(tempfile.mkdtemp(prefix="fsmrac-install-test-"))
    path.chmod(0o755)
    yield path
    for sub in [path, *path.rglob("*")]:  # read-only directories would stop rmtree
        if sub.is_dir() and not sub.is_symlink():
            sub.chmod(0o755)
    shutil.rmtree(path)


def test_a_read_only_install_without_a_writable_home_runs_with_its_caches_in_the_temporary_directory(open_tmp):
    tmp_path = open_tmp
    prefix = _as_unprivileged(tmp_path)
    site = _read_only_copy(tmp_path)
    home = tmp_path / "home"
    home.mkdir(mode=0o555)
    home.chmod(0o555)
    temp, out = _open(tmp_path / "tmp"), _open(tmp_path / "out")
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(home), "TMPDIR": str(temp),
           "PYTHONPATH": str(site)}
    code = ("import sys, fsmrac_cli; assert fsmrac_cli.__file__.startswith(sys.argv[1]), fsmrac_cli.__file__; "
            "from fsmrac_cli.cli import app; app(sys.argv[2:], prog_name='fsmrac')")
    done = subprocess.run(
        [*prefix, sys.executable, "-c", code, str(site), "run", str(CONFIGS / "challenge.yaml"),
         "--set", "duration=0.5", "--set", "disturbance={kind: dryden_roll, seed: 1}",  # Dryden: numba's _ar1
         "--out", str(out), "--no-plots"],
        env=env, cwd=str(temp), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
    uid = NOBODY if "--reuid=65534" in prefix else os.getuid()
    private = temp / f"fsmrac-{uid}"
    notes = [line for line in done.stderr.splitlines() if line.startswith("fsmrac: ")]
    assert len(notes) == 2, done.stderr
    assert notes[0].startswith(f"fsmrac: note: {site / 'fsmrac_cli'}")  # the first module decorated
    assert notes[0].endswith(f" and numba's user cache are not writable; numba caches compiled code in "
                             f"{private / 'numba'}")
    assert notes[1] == (f"fsmrac: note: {home / '.cache' / 'fsmrac' / 'kernels'} not writable; compiled kernels "
                        f"are cached in {private / 'kernels'}")
    assert stat.S_IMODE(private.stat().st_mode) == 0o700
    assert list((private / "kernels").glob("fsmrac_kernel_*.py"))
    assert list((private / "numba").rglob("turbulence._ar1-*.nbi"))
    with h5py.File(out / "challenge.h5") as f:
        assert f.attrs["status"] == "ok" and f["signals/time"].shape == (501,)
    assert not list(site.rglob("__pycache__")) and not list(home.iterdir())
    info = subprocess.run([*prefix, sys.executable, "-c", code, str(site), "info", "--json"], env=env, cwd=str(temp),
                          capture_output=True, text=True, timeout=600)
    assert info.returncode == 0, info.stderr[-2000:]
    caches_seen = {c["cache"]: (c["path"], c["writable"]) for c in json.loads(info.stdout)["caches"]}
    assert caches_seen == {"kernels": (str(private / "kernels"), True), "numba": (str(private / "numba"), True)}
    assert json.loads(info.stdout)["fsmrac"]["package"] == str(site / "fsmrac_cli")


def test_info_says_what_a_bug_report_needs():
    from importlib import metadata

    from typer.testing import CliRunner

    from fsmrac_cli.cli import app

    result = CliRunner().invoke(app, ["info", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["fsmrac"]["version"] == fsmrac_cli.__version__
    assert data["fsmrac"]["package"] == str(ROOT / "fsmrac_cli")
    assert data["dependencies"]["numba"] == metadata.version("numba")
    assert set(data["dependencies"]) >= {"numpy", "scipy", "control", "pyyaml", "typer", "rich", "h5py",
                                         "matplotlib", "numba", "pydantic", "llvmlite"}
    assert data["extras"]["dask"] == {"present": True, "packages": {"distributed": metadata.version("distributed")}}
    assert data["cores"]["usable"] == len(os.sched_getaffinity(0)) and data["cores"]["machine"] == os.cpu_count()
    kernels = next(c for c in data["caches"] if c["cache"] == "kernels")
    assert {k: kernels[k] for k in ("cache", "path", "writable", "kept")} == {
        "cache": "kernels", "path": str(caches.kernel_dir()), "writable": True, "kept": caches.KEEP_MODULES}
    assert kernels["modules"] == len(list(caches.kernel_dir().glob("fsmrac_*.py"))) and kernels["megabytes"] > 0
    text = CliRunner().invoke(app, ["info"]).output.splitlines()
    assert text[0] == f"fsmrac {fsmrac_cli.__version__} ({ROOT / 'fsmrac_cli'})"
    assert any(line.startswith(f"cache kernels: {caches.kernel_dir()} (writable; ") and
               line.endswith(f" MB, the {caches.KEEP_MODULES} most recently used kept)") for line in text)
    assert f"extra [dask]: present (distributed {metadata.version('distributed')})" in text


def test_with_no_writable_directory_numba_functions_run_uncached_with_a_warning(monkeypatch, capsys):
    from numba.core.caching import NullCache

    def refuse(self):
        raise RuntimeError(f"cannot cache function {self.py_func.__name__!r}: no locator available for file 'x'")

    monkeypatch.setattr(caches, "_ORIGINAL", refuse)
    monkeypatch.setattr(caches, "_private_temp", lambda name: None)
    monkeypatch.setattr(caches, "writable", lambda directory: False)
    monkeypatch.setattr(caches, "_STATE", {"fallback_tried": False, "fallback": None, "uncached": False})
    monkeypatch.setattr(caches, "_NOTED", set())

    def twice(x):
        return 2.0 * x

    compiled = caches.njit(cache=True)(twice)
    assert compiled(1.5) == 3.0
    assert isinstance(compiled._cache, NullCache)
    where = Path(__file__).parent
    assert capsys.readouterr().err == (
        f"fsmrac: warning: no writable directory for numba's cache ({where}, the user cache, the temporary "
        "directory); compiled functions are not cached: every process compiles them again\n")
    assert caches.njit(cache=True)(lambda x: x + 1)(1) == 2  # warned once per process
    assert capsys.readouterr().err == ""


def test_a_function_without_a_source_file_runs_uncached_and_leaves_the_cache_directory(monkeypatch, capsys):
    """numba cannot cache code run by exec anywhere: that is no reason to move the process's cache
    (it did: every later compile of the process and its workers then missed the shared cache)."""
    from numba.core import config as numba_config
    from numba.core.caching import NullCache

    monkeypatch.setattr(caches, "_STATE", {"fallback_tried": False, "fallback": None, "uncached": False})
    before = (numba_config.CACHE_DIR, os.environ.get("NUMBA_CACHE_DIR"))
    monkeypatch.setattr(numba_config, "CACHE_DIR", before[0])  # restored should the test fail
    if before[1] is None:
        monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    else:
        monkeypatch.setenv("NUMBA_CACHE_DIR", before[1])
    scope: dict = {"njit": caches.njit}
    exec("@njit(cache=True)\ndef thrice(x):\n    return 3.0 * x\n", scope)
    assert scope["thrice"](1.5) == 4.5 and isinstance(scope["thrice"]._cache, NullCache)
    assert (numba_config.CACHE_DIR, os.environ.get("NUMBA_CACHE_DIR")) == before
    assert caches._STATE == {"fallback_tried": False, "fallback": None, "uncached": False}
    assert capsys.readouterr().err == ""


def test_the_kernel_directory_falls_back_to_a_private_temporary_directory(tmp_path, monkeypatch, capsys):
    blocked = tmp_path / "file"
    blocked.write_text("a file, so nothing can be made below it")
    monkeypatch.setenv("FSMRAC_KERNEL_CACHE", str(blocked / "kernels"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked / "cache"))
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    monkeypatch.setattr(caches.tempfile, "tempdir", None)  # reread TMPDIR
    monkeypatch.setattr(caches, "_NOTED", set())
    chosen = caches.kernel_dir()
    assert chosen == tmp_path / "tmp" / f"fsmrac-{os.getuid()}" / "kernels"
    assert os.environ["FSMRAC_KERNEL_CACHE"] == str(chosen)  # worker processes inherit it silently
    assert capsys.readouterr().err == (
        f"fsmrac: note: {blocked / 'kernels'} and {blocked / 'cache' / 'fsmrac' / 'kernels'} not writable; "
        f"compiled kernels are cached in {chosen}\n")


def test_a_temporary_directory_others_can_write_is_never_shared(tmp_path, monkeypatch):
    monkeypatch.setattr(caches.tempfile, "tempdir", str(tmp_path))
    shared = tmp_path / f"fsmrac-{os.getuid()}"
    shared.mkdir()
    shared.chmod(0o777)  # planted by someone else, or left open: code would be imported from it
    chosen = caches._private_temp("kernels")
    assert chosen.parent == tmp_path and chosen.name.startswith("fsmrac-kernels-")
    assert stat.S_IMODE(chosen.stat().st_mode) == 0o700


def test_no_writable_directory_at_all_is_one_clear_error(tmp_path, monkeypatch):
    blocked = tmp_path / "file"
    blocked.write_text("x")
    monkeypatch.setenv("FSMRAC_KERNEL_CACHE", str(blocked / "kernels"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked / "cache"))
    monkeypatch.setattr(caches, "_private_temp", lambda name: None)
    with pytest.raises(caches.OutputError) as error:
        caches.kernel_dir()
    assert str(error.value) == (
        f"no writable directory for the compiled simulation kernels (tried {blocked / 'kernels'}, "
        f"{blocked / 'cache' / 'fsmrac' / 'kernels'} and the temporary directory). Fix: set FSMRAC_KERNEL_CACHE "
        "to a writable directory.")
