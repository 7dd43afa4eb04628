"""The compiled damping fix: ``fix damp/affine``, a LAMMPS plugin built on first use.

The global damping of SI eqs. (7)-(8) relative to the affine shear flow (translation against
gdot (y - ylo), spin against -gdot/2) has no native LAMMPS fix. Written with atom-style
variables (``fix addforce``, ``fix set``) it costs about a third of the shear loop; the plugin
(``jamflow/plugin/fix_damp_affine.cpp``) does the same arithmetic in one loop per step.

It is compiled once per LAMMPS version and source, against the headers that the PyPI wheel
ships (``lammps/include``, ``-DLAMMPS_SMALLBIG`` as its ``liblammps.pc`` says, ``mpi.h`` of
the pip ``mpich``), into a cache that survives: ``$JAMFLOW_PLUGIN_DIR``, else
``$XDG_CACHE_HOME/jamflow/plugins``, else ``~/.cache/jamflow/plugins``. It needs a C++17
compiler: ``$CXX``, else ``c++``, ``g++`` or ``clang++`` on ``PATH``. Without one (or when the
build fails, or with ``JAMFLOW_DAMPING_PLUGIN=0``) jamflow falls back to the variable-based
damping, which gives the same forces and spins to round-off, says so in one line on stderr and
records it in the run file (``damping_implementation``, ``damping_fallback``).

A cache entry is keyed by the source, the compiler (its path and ``--version``) and the LAMMPS
version, and trusted only with its checksum (``<entry>.sha256``), which is written after the
build has passed a one-step LAMMPS probe that loads the plugin and runs its fix. An entry that
is missing its checksum or does not match it (a damaged or truncated file) is rebuilt, with one
line on stderr saying so and why; builds of one entry are serialised by a lock file beside it,
and a new file replaces the old one atomically (processes that loaded the old one keep it).
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from importlib import metadata, resources
from pathlib import Path

SOURCE = "fix_damp_affine.cpp"
STYLE = "damp/affine"
#: flags of the build: -ffp-contract=off keeps a*b+c two roundings, as LAMMPS's own variable
#: arithmetic does, so that the plugin reproduces the variable-based damping to the bit
CXXFLAGS = ("-O2", "-std=c++17", "-fPIC", "-shared", "-ffp-contract=off", "-DLAMMPS_SMALLBIG")


@dataclass(frozen=True)
class PluginStatus:
    """The outcome of looking for the plugin: its path, or None and why not.

    Attributes
    ----------
    path : Path or None
        The plugin's shared library.
    reason : str
        What happened (``cached``, ``built``...) or why there is none.
    available : bool
        ``path`` is not None.
    """

    path: Path | None
    reason: str

    @property
    def available(self) -> bool:
        return self.path is not None


def cache_dir() -> Path:
    if os.environ.get("JAMFLOW_PLUGIN_DIR"):
        return Path(os.environ["JAMFLOW_PLUGIN_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "jamflow" / "plugins"


def find_compiler() -> str | None:
    """The C++ compiler: ``$CXX`` if set (even when it is not found: then None), else the
    first of c++, g++, clang++ on PATH."""
    if "CXX" in os.environ:
        return shutil.which(os.environ["CXX"])
    for name in ("c++", "g++", "clang++"):
        found = shutil.which(name)
        if found:
            return found
    return None


def _lammps_dirs() -> tuple[Path, Path, str]:
    """(wheel directory with liblammps and include/, directory with mpi.h, version)."""
    import importlib.util

    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.origin:
        raise FileNotFoundError("the lammps Python package is not installed")
    root = Path(spec.origin).parent
    include = root / "include" / "lammps"
    if not (include / "fix.h").exists():
        raise FileNotFoundError(f"the LAMMPS wheel ships no headers ({include}/fix.h)")
    mpi = next((p.parent for p in _mpi_header_candidates(root) if p.exists()), None)
    if mpi is None:
        raise FileNotFoundError("no mpi.h (pip's mpich puts it in <venv>/include)")
    return root, mpi, metadata.version("lammps")


def _mpi_header_candidates(root: Path) -> list[Path]:
    import sys

    prefixes = [Path(sys.prefix), *root.parents]
    return [p / "include" / "mpi.h" for p in prefixes]


def build_command(compiler: str, source: Path, out: Path, root: Path, mpi: Path,
                  version: str) -> list[str]:
    """The compiler command that builds the plugin.

    Parameters
    ----------
    compiler : str
        The C++ compiler.
    source : Path
        The plugin's source.
    out : Path
        The shared library to write.
    root : Path
        The LAMMPS wheel's directory (headers and library).
    mpi : Path
        The MPI headers' directory.
    version : str
        The LAMMPS version.

    Returns
    -------
    list of str
        The command.
    """
    lib = "liblammps.so.0" if (root / "liblammps.so.0").exists() else "liblammps.so"
    return [compiler, *CXXFLAGS, f'-DJAMFLOW_LAMMPS_VERSION="{version}"',
            f"-I{root / 'include' / 'lammps'}", f"-I{mpi}", str(source), "-o", str(out),
            f"-L{root}", f"-l:{lib}", f"-Wl,-rpath,{root}"]


def _source_text() -> bytes:
    return resources.files("jamflow").joinpath("plugin", SOURCE).read_bytes()


@functools.cache
def compiler_identity(compiler: str) -> str:
    """The compiler's path and the first line of ``--version`` (so that a compiler upgraded in
    place gets a new cache entry)."""
    try:
        done = subprocess.run([compiler, "--version"], capture_output=True, text=True,
                              timeout=60)
        first = (done.stdout or done.stderr).strip().splitlines()
        return f"{compiler} {first[0] if first else ''}".strip()
    except (OSError, subprocess.TimeoutExpired):
        return compiler


def plugin_file(version: str, compiler: str) -> Path:
    """The cache file of this LAMMPS version, source and compiler (path and version).

    Parameters
    ----------
    version : str
        The LAMMPS version.
    compiler : str
        The C++ compiler.

    Returns
    -------
    Path
        The cache file.
    """
    ident = compiler_identity(compiler) if Path(compiler).exists() else compiler
    key = hashlib.sha256(_source_text() + " ".join((ident, *CXXFLAGS)).encode())
    return cache_dir() / f"damp_affine-{version}-{key.hexdigest()[:12]}.so"


def checksum_file(so: Path) -> Path:
    """The checksum of a cache entry, written only after it was built and passed the probe.

    Parameters
    ----------
    so : Path
        The cache entry.

    Returns
    -------
    Path
        Its checksum file.
    """
    return so.with_name(so.name + ".sha256")


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def verify(so: Path) -> str | None:
    """None when the cache entry is whole (its checksum, written after a successful build and
    probe, matches), else why not.

    Parameters
    ----------
    so : Path
        The cache entry.

    Returns
    -------
    str or None
        Why it is not whole.
    """
    if not so.exists():
        return "not built yet"
    ok = checksum_file(so)
    if not ok.exists():
        return f"{so} has no checksum {ok.name} (not written by a finished build)"
    try:
        want = ok.read_text().split()[0]
    except (OSError, IndexError):
        return f"its checksum file {ok} is unreadable"
    if _sha256(so) != want:
        return f"{so} does not match its checksum (the file was damaged or replaced)"
    return None


#: a one-step LAMMPS run that loads the plugin and uses its fix (translation and spin)
PROBE_INPUT = """units lj
dimension 2
atom_style sphere
boundary p p p
region box prism 0 4 0 4 -0.5 0.5 0 0 0
create_box 2 box
create_atoms 1 single 1.0 1.0 0.0
create_atoms 2 single 3.0 3.0 0.0
set type 1 diameter 1.0
set type 2 diameter 1.4
set group all density/disc 1.0
pair_style zero 2.0
pair_coeff * *
{load}
fix visc all damp/affine 0.001 1.0 scale 2 1.5 stream 1.0 spin 0.99 0.98
fix nve all nve/sphere
fix e2d all enforce2d
run 1
print "JAMFLOW PROBE OK"
"""


def probe(so: Path, lmp: str | None = None) -> str | None:
    """Load ``so`` into LAMMPS and run one step with its fix; None when it works, else why
    not (LAMMPS's error, or the signal that killed it).

    Parameters
    ----------
    so : Path
        The shared library.
    lmp : str, optional
        The LAMMPS executable.

    Returns
    -------
    str or None
        Why it does not work.
    """
    from jamflow.simulate.process import find_lmp, lammps_env

    try:
        lmp = lmp or find_lmp()
    except FileNotFoundError as exc:
        return str(exc)
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "probe.in").write_text(PROBE_INPUT.format(load=load_command(so)))
        try:
            done = subprocess.run([lmp, "-in", "probe.in", "-log", "none", "-nocite"], cwd=tmp,
                                  capture_output=True, text=True, timeout=120,
                                  env=lammps_env(), stdin=subprocess.DEVNULL)
        except (OSError, subprocess.TimeoutExpired) as exc:
            return f"the LAMMPS probe did not run: {exc}"
    out = done.stdout + done.stderr
    if done.returncode == 0 and "JAMFLOW PROBE OK" in out:
        return None
    lines = [ln.strip() for ln in out.splitlines()
             if "ERROR" in ln or "failed" in ln.lower() or "Open of file" in ln]
    how = (f"killed by signal {-done.returncode}" if done.returncode < 0
           else f"exit {done.returncode}")
    return f"the LAMMPS probe failed ({how}): " + (" / ".join(lines[:3]) or "no message")


def _switched_off() -> bool:
    return os.environ.get("JAMFLOW_DAMPING_PLUGIN", "1").strip().lower() in ("0", "no", "false")


def build(compiler: str | None = None) -> PluginStatus:
    """The verified plugin of the cache, built (or rebuilt, when the entry is damaged) and
    probed as needed; never raises. ``reason`` says what happened: ``cached``, ``built``,
    ``rebuilt ... (why)``, or why there is no plugin.

    Parameters
    ----------
    compiler : str, optional
        The C++ compiler (default :func:`find_compiler`).

    Returns
    -------
    PluginStatus
        The plugin, or why there is none.
    """
    if _switched_off():
        return PluginStatus(None, "JAMFLOW_DAMPING_PLUGIN=0")
    compiler = compiler or find_compiler()
    if compiler is None:
        return PluginStatus(None, "no C++ compiler ($CXX, c++, g++ or clang++)")
    try:
        root, mpi, version = _lammps_dirs()
    except FileNotFoundError as exc:
        return PluginStatus(None, str(exc))
    out = plugin_file(version, compiler)
    if verify(out) is None:
        return PluginStatus(out, f"cached {out}")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        # one build at a time per cache entry; a process that waited finds it built
        with open(out.with_name(out.name + ".lock"), "w") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            bad = verify(out)
            if bad is None:
                return PluginStatus(out, f"cached {out}")
            return _build_into(out, compiler, root, mpi, version,
                               damaged=None if bad == "not built yet" else bad)
    except (OSError, subprocess.TimeoutExpired) as exc:
        return PluginStatus(None, f"build failed: {exc}")


def _build_into(out: Path, compiler: str, root: Path, mpi: Path, version: str,
                damaged: str | None) -> PluginStatus:
    with tempfile.TemporaryDirectory(dir=out.parent) as tmp:
        src = Path(tmp) / SOURCE
        src.write_bytes(_source_text())
        part = Path(tmp) / out.name
        cmd = build_command(compiler, src, part, root, mpi, version)
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        first = f"the cached entry is damaged ({damaged}) and its rebuild failed: " \
            if damaged else ""
        if done.returncode != 0:
            err = [ln for ln in (done.stderr or done.stdout).splitlines() if "error" in ln]
            return PluginStatus(None, f"{first}build failed ({' '.join(cmd)}): "
                                + (err[0].strip() if err else f"exit {done.returncode}"))
        why = probe(part)
        if why is not None:
            return PluginStatus(None, f"{first}the freshly built plugin fails: {why}")
        digest = _sha256(part)
        checksum_file(out).unlink(missing_ok=True)  # never a checksum beside another file
        os.replace(part, out)  # atomic: a reader sees the old file or the new one
        ok = Path(tmp) / "checksum"
        ok.write_text(f"{digest}  {out.name}\n")
        os.replace(ok, checksum_file(out))
    if damaged:
        return PluginStatus(out, f"rebuilt {out} ({damaged})")
    return PluginStatus(out, f"built {out}")


def expected() -> bool:
    """Whether runs will have the plugin, without building it: it is cached, or it is not
    switched off and a compiler and the wheel's headers are there."""
    if _switched_off() or find_compiler() is None:
        return False
    try:
        _lammps_dirs()
    except FileNotFoundError:
        return False
    return True


@functools.cache
def damping_plugin() -> PluginStatus:
    """The plugin of this process (verified or built once, then kept here). A rebuild of a
    damaged cache entry and every fallback to the variable-based damping say so in one line
    on stderr; the run file records the implementation (``damping_implementation``)."""
    status = build()
    if status.path is None:
        print(f"jamflow: finite-rate damping falls back to atom-style variables (the same "
              f"forces, slower): fix damp/affine is not available: {status.reason}",
              file=sys.stderr, flush=True)
    elif status.reason.startswith("rebuilt"):
        print(f"jamflow: damping plugin {status.reason}", file=sys.stderr, flush=True)
    return status


def load_command(path: Path) -> str:
    """The LAMMPS ``plugin load`` line of the plugin.

    Parameters
    ----------
    path : Path
        The shared library.

    Returns
    -------
    str
        The line.
    """
    return f"plugin          load {path}"


def main() -> None:
    """Build the plugin now and say so (``make setup`` calls it)."""
    status = build()
    print(f"jamflow fix damp/affine: {status.reason}"
          + ("" if status.available else "; finite-rate runs use the variable-based damping"))
