"""Ingest refuses what it cannot trust (issue 26, case 5), naming the file and the line, and a
fuzz test: truncated, NaN-laced, garbage and mismatched dumps give clean errors or sane runs.

The dumps are written here in Python (a few disks, two of them touching), so the tests need no
LAMMPS and run in well under a second each.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jamflow.cli import main as cli_main
from jamflow.io.dumps import DumpError, read_dump
from jamflow.io.ingest import ingest
from jamflow.io.runfile import open_run

L = 6.0
STEPS = (0, 100, 200)
#: id type radius x y (two pairs in contact, one disk alone)
ATOMS = [(1, 1, 0.5, 1.0, 1.0), (2, 2, 0.7, 2.15, 1.0), (3, 1, 0.5, 4.0, 4.0),
         (4, 1, 0.5, 4.0, 4.95), (5, 2, 0.7, 1.0, 4.0)]


def atoms_text(step: int, rows=None) -> str:
    rows = ATOMS if rows is None else rows
    head = (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows)}\n"
            f"ITEM: BOX BOUNDS xy xz yz pp pp pp\n0 {L} 0\n0 {L} 0\n-0.5 0.5 0\n"
            "ITEM: ATOMS id type radius x y ix iy vx vy omegaz fx fy tqz\n")
    body = "".join(f"{i} {t} {r!r} {x!r} {y!r} 0 0 0.01 -0.02 0.003 0.1 -0.1 0.001\n"
                   for i, t, r, x, y in rows)
    return head + body


def contacts_text(step: int) -> str:
    by_id = {a[0]: a for a in ATOMS}
    pairs = [(1, 2), (3, 4)]
    head = (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ENTRIES\n{len(pairs)}\n"
            f"ITEM: BOX BOUNDS xy xz yz pp pp pp\n0 {L} 0\n0 {L} 0\n-0.5 0.5 0\n"
            "ITEM: ENTRIES id1 id2 fnx fny ftx fty dx dy\n")
    body = ""
    for i, j in pairs:
        dx = by_id[i][3] - by_id[j][3]
        dy = by_id[i][4] - by_id[j][4]
        d = math.hypot(dx, dy)
        f = 0.05  # repulsive: the normal force on i points from j to i
        body += f"{i} {j} {f * dx / d!r} {f * dy / d!r} 0.001 0.002 {dx!r} {dy!r}\n"
    return head + body


def write_dumps(d: Path, atoms=None, contacts=None) -> tuple[Path, Path]:
    """One multi-snapshot file of each kind; ``atoms``/``contacts`` replace its text."""
    a, c = d / "atoms.dump", d / "contacts.dump"
    a.write_bytes(atoms if atoms is not None else
                  "".join(atoms_text(s) for s in STEPS).encode())
    c.write_bytes(contacts if contacts is not None else
                  "".join(contacts_text(s) for s in STEPS).encode())
    return a, c


def _ingest(d: Path, a: Path, c: Path, out_name: str = "run.h5"):
    return ingest([str(a)], [str(c)], d / out_name, progress=False)


def test_clean_dumps_ingest(tmp_path):
    a, c = write_dumps(tmp_path)
    out = _ingest(tmp_path, a, c)
    with open_run(out) as run:
        assert len(run) == 3 and run.complete
        fr = run.frame(1)
        assert fr.network.n_contacts == 2
        np.testing.assert_array_equal(fr["id"], [1, 2, 3, 4, 5])


def _line_of(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


@pytest.mark.parametrize("column, value", [("x", "nan"), ("fx", "nan"), ("vy", "inf"),
                                           ("tqz", "-inf")])
def test_nan_or_inf_in_any_atom_column_is_refused_with_file_frame_and_line(
        tmp_path, column, value):
    text = "".join(atoms_text(s) for s in STEPS)
    cols = "id type radius x y ix iy vx vy omegaz fx fy tqz".split()
    lines = text.splitlines()
    # third atom of the second snapshot
    k = [i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")][1] + 3
    parts = lines[k].split()
    parts[cols.index(column)] = value
    lines[k] = " ".join(parts)
    a, c = write_dumps(tmp_path, atoms=("\n".join(lines) + "\n").encode())
    with pytest.raises(DumpError) as err:
        _ingest(tmp_path, a, c)
    msg = str(err.value)
    assert f"{a}:{k + 1}:" in msg and "timestep 100" in msg and column in msg
    assert not (tmp_path / "run.h5").exists()


def test_nan_in_a_contact_force_is_refused(tmp_path):
    text = "".join(contacts_text(s) for s in STEPS).replace(" 0.001 0.002 ", " nan 0.002 ", 3)
    a, c = write_dumps(tmp_path, contacts=text.encode())
    with pytest.raises(DumpError, match=rf"{re.escape(str(c))}:\d+: snapshot at timestep 0: "
                       r"column ftx is nan"):
        _ingest(tmp_path, a, c)


def test_a_timestep_without_its_atoms_dump_is_refused_naming_it(tmp_path):
    a, c = write_dumps(tmp_path, atoms="".join(atoms_text(s) for s in (0, 200)).encode())
    with pytest.raises(ValueError, match=rf"timestep\(s\) 100 \({re.escape(str(c))}\) of the "
                       r"contact \(local\) dumps have no per-atom snapshot"):
        _ingest(tmp_path, a, c)
    a, c = write_dumps(tmp_path, contacts="".join(contacts_text(s) for s in (0, 100)).encode())
    with pytest.raises(ValueError, match=r"timestep\(s\) 200 .* of the per-atom dumps have no "
                       r"contact \(local\) snapshot"):
        _ingest(tmp_path, a, c)


def test_random_bytes_and_non_numbers_name_file_and_line(tmp_path):
    rng = np.random.default_rng(0)
    a, c = write_dumps(tmp_path, atoms=bytes(rng.integers(0, 256, 400, dtype=np.uint8)))
    with pytest.raises(DumpError, match=rf"^{re.escape(str(a))}:\d+: not a LAMMPS text dump"):
        _ingest(tmp_path, a, c)
    text = "".join(atoms_text(s) for s in STEPS)
    bad = text.replace("4.95", "4.9x5", 1)
    a, c = write_dumps(tmp_path, atoms=bad.encode())
    with pytest.raises(DumpError, match=rf"^{re.escape(str(a))}:{_line_of(bad, '4.9x5')}: "
                       r"snapshot at timestep 0: '4.9x5' is not a number"):
        _ingest(tmp_path, a, c)
    bad = text.replace("ITEM: NUMBER OF ATOMS\n5", "ITEM: NUMBER OF ATOMS\nfive", 1)
    a, c = write_dumps(tmp_path, atoms=bad.encode())
    with pytest.raises(DumpError, match=rf"^{re.escape(str(a))}:4: NUMBER OF ATOMS 'five' is "
                       "not an integer"):
        _ingest(tmp_path, a, c)


def test_duplicate_ids_and_non_positive_radii_have_their_own_messages(tmp_path):
    rows = [*ATOMS[:4], (2, 2, 0.7, 1.0, 4.0)]
    text = atoms_text(0, rows)
    a, c = write_dumps(tmp_path, atoms=text.encode(), contacts=contacts_text(0).encode())
    with pytest.raises(DumpError, match=rf"{re.escape(str(a))}:14: per-atom dump \(timestep "
                       r"0\): atom id 2 appears twice \(also on line 11\)"):
        _ingest(tmp_path, a, c)
    for radius in (-0.7, 0.0):
        rows = [*ATOMS[:4], (5, 2, radius, 1.0, 4.0)]
        a, c = write_dumps(tmp_path, atoms=atoms_text(0, rows).encode(),
                           contacts=contacts_text(0).encode())
        with pytest.raises(DumpError, match=rf"{re.escape(str(a))}:14: .*atom id 5 has radius "
                           rf"{radius}; radii must be positive"):
            _ingest(tmp_path, a, c)


def test_a_file_cut_inside_its_last_number_is_refused(tmp_path):
    text = "".join(atoms_text(s) for s in STEPS)
    cut = text[:-3]  # "... 0.001\n" -> "... 0.0": a shorter, valid-looking number
    a, c = write_dumps(tmp_path, atoms=cut.encode())
    with pytest.raises(DumpError, match=rf"{re.escape(str(a))}:{cut.count(chr(10)) + 1}: the "
                       "last line has no line end"):
        _ingest(tmp_path, a, c)
    # a file cut between snapshots is whole as far as it goes: then the pairing names the gap
    a, c = write_dumps(tmp_path, atoms="".join(atoms_text(s) for s in STEPS[:2]).encode())
    with pytest.raises(ValueError, match=r"timestep\(s\) 200 "):
        _ingest(tmp_path, a, c)


def test_the_simulation_reader_refuses_nan_too(tmp_path):
    # the same reader converts every frame of `jamflow simulate`
    p = tmp_path / "atoms.7.dump"
    p.write_text(atoms_text(7).replace("4.95", "nan"))
    with pytest.raises(DumpError, match=r"atoms\.7\.dump:13: snapshot at timestep 7: column y "
                       "is nan"):
        next(read_dump(p))


# ----------------------------------------------------------------------------- fuzz
CLEAN_ATOMS = "".join(atoms_text(s) for s in STEPS).encode()
CLEAN_CONTACTS = "".join(contacts_text(s) for s in STEPS).encode()


def _truncate(data: bytes, draw) -> bytes:
    return data[: draw(st.integers(0, len(data) - 1))]


def _nan(data: bytes, draw) -> bytes:
    words = data.split(b" ")
    k = draw(st.integers(0, len(words) - 1))
    words[k] = draw(st.sampled_from([b"nan", b"NaN", b"inf", b"-inf", b"1e999"]))
    return b" ".join(words)


def _garbage(data: bytes, draw) -> bytes:
    start = draw(st.integers(0, len(data) - 1))
    junk = draw(st.binary(min_size=1, max_size=12))
    return data[:start] + junk + data[start + len(junk):]


def _mismatch(data: bytes, draw) -> bytes:
    lines = data.split(b"\n")
    k = draw(st.integers(0, len(lines) - 1))
    how = draw(st.sampled_from(["drop", "duplicate", "swap"]))
    if how == "drop":
        del lines[k]
    elif how == "duplicate":
        lines.insert(k, lines[k])
    else:
        j = draw(st.integers(0, len(lines) - 1))
        lines[k], lines[j] = lines[j], lines[k]
    return b"\n".join(lines)


MUTATIONS = {"truncate": _truncate, "nan": _nan, "garbage": _garbage, "mismatch": _mismatch}


@settings(max_examples=120, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_fuzzed_dumps_give_clean_errors_or_sane_runs(tmp_path_factory, capsys, data):
    d = tmp_path_factory.mktemp("fuzz")
    which = data.draw(st.sampled_from(["atoms", "contacts", "both"]))
    mutation = data.draw(st.sampled_from(sorted(MUTATIONS)))
    atoms, contacts = CLEAN_ATOMS, CLEAN_CONTACTS
    if which in ("atoms", "both"):
        atoms = MUTATIONS[mutation](atoms, data.draw)
    if which in ("contacts", "both"):
        contacts = MUTATIONS[mutation](contacts, data.draw)
    a, c = write_dumps(d, atoms=atoms, contacts=contacts)
    out = d / "run.h5"
    # the command line, as a user runs it: anything but a clean error escapes as an exception
    rc = cli_main(["ingest", "--atoms", str(a), "--contacts", str(c), "--out", str(out),
                   "--quiet"])
    err = capsys.readouterr().err
    if rc:
        assert rc == 1 and err.startswith("jamflow ingest: error: ") and len(err) < 2000
        assert str(d) in err or "timestep" in err, err  # it names a file or a timestep
        assert not out.exists()
        return
    # accepted: then the run is sane (every value finite, ids unique, radii positive, every
    # frame a paired timestep) and equals what the dumps say
    with open_run(out) as run:
        assert run.complete
        steps = [b.timestep for b in read_dump(a)]
        assert len(run) == len(set(steps))
        for fr in run:
            for key in ("pos", "vel", "omega", "force", "torque", "fn", "ft", "branch"):
                assert np.isfinite(fr[key]).all(), key
            assert np.unique(fr["id"]).size == fr["id"].size
            assert (fr["radius"] > 0).all()


# ------------------------------------------------------------- partial runs (case 6)
def _with_state(path: Path, status: str, n_frames: int, error: str | None = None) -> Path:
    import h5py

    with h5py.File(path, "r+") as h5:
        h5.attrs["status"] = status
        h5.attrs["n_frames"] = n_frames
        if error:
            h5.attrs["error"] = error
    return path


@pytest.mark.parametrize("status, n, error", [
    ("running", 2, None),  # killed: its last frames never came
    ("failed", 0, "run x: LAMMPS failed (exit code 1) on run.in: ERROR: Lost atoms"),
    ("interrupted", 1, "KeyboardInterrupt: "),
])
def test_analyze_names_an_incomplete_run_and_needs_allow_incomplete(
        tmp_path, capsys, status, n, error):
    a, c = write_dumps(tmp_path)
    run = _with_state(_ingest(tmp_path, a, c), status, n, error)
    csv = tmp_path / "frames.csv"
    rc = cli_main(["analyze", str(run), "--out", str(csv), "--mu", "1", "--no-progress"])
    err = capsys.readouterr().err
    assert rc == 1 and not csv.exists()
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert f"status '{status}', {n} of 3 frames present" in lines[0]
    assert "--allow-incomplete" in lines[0] and (error is None or error in lines[0])
    rc = cli_main(["analyze", str(run), "--out", str(csv), "--mu", "1", "--no-progress",
                   "--allow-incomplete"])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert f"warning: {run}: status '{status}', {n} of 3 frames present" in err
    if n:
        import pandas as pd

        assert len(pd.read_csv(csv)) == n


def test_ingest_is_refused_while_another_process_writes_the_same_run_file(tmp_path, capsys):
    import os

    from jamflow.io.runlock import WriterLock

    a, c = write_dumps(tmp_path)
    out = tmp_path / "run.h5"
    with WriterLock(out):  # as `jamflow simulate --out run.h5` would hold it
        rc = cli_main(["ingest", "--atoms", str(a), "--contacts", str(c), "--out", str(out),
                       "--overwrite", "--quiet"])
        err = capsys.readouterr().err
        assert rc == 1 and f"being written by another process (pid {os.getpid()}" in err
        assert not out.exists() and not (tmp_path / "run.h5.partial").exists()
    assert _ingest(tmp_path, a, c).exists()
