"""jamflow ingest: users' own dumps give the same frames as a jamflow run; clear errors."""

import numpy as np
import pytest

from jamflow.commands.ingest import main as ingest_main
from jamflow.io.dumps import unwrap_strain
from jamflow.io.ingest import ingest
from jamflow.io.runfile import open_run
from jamflow.params import get_parameter_set
from jamflow.simulate import run_simulation

SMALL = dict(N=32, prep_max_iter=3000, prep_anneal_steps=200)


@pytest.fixture(scope="module")
def kept_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("kept")
    out = d / "fr.h5"
    run_simulation("I", seed=7, protocol="finite_rate", rate=1e-2, strain_max=0.03,
                   frame_interval=0.01, out=out, overrides=SMALL, progress=False,
                   keep_files=True)
    return out, d / "fr.lammps" / "frames"


@pytest.mark.slow
def test_ingest_reproduces_simulated_frames(kept_run, tmp_path):
    run_file, frames = kept_run
    out = tmp_path / "ingested.h5"
    ps = get_parameter_set("I", overrides=SMALL)
    ingest([str(frames / "atoms.*.dump")], [str(frames / "contacts.*.dump")], out, params=ps,
           progress=False)
    with open_run(run_file) as a, open_run(out) as b:
        assert len(a) == len(b) == 4 and b.complete
        np.testing.assert_allclose(b.strains, a.strains, atol=1e-12)  # from the tilt
        for fa, fb in zip(a, b, strict=True):
            assert fa.step == fb.step
            for key in ("id", "pos", "vel", "force", "ci", "cj", "fn", "ft", "branch", "shift"):
                np.testing.assert_array_equal(fa[key], fb[key], err_msg=key)
            # the contact virial stored by ingest equals LAMMPS's pressure of the same frame
            # up to the damping forces' half-step offset (finite rate)
            if fa.network.n_contacts:
                assert fb.meta["pxy_virial"] == pytest.approx(fa.meta["pxy_virial"], rel=1e-2)


@pytest.mark.slow
def test_ingest_multi_snapshot_file_and_rate(kept_run, tmp_path):
    _, frames = kept_run
    atoms = sorted(frames.glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    one = tmp_path / "all.atoms"
    one.write_text("".join(p.read_text() for p in atoms))
    out = tmp_path / "one.h5"
    rc = ingest_main(["--atoms", str(one), "--contacts", str(frames / "contacts.*.dump"),
                      "--out", str(out), "--strain-rate", "1e-2", "--dt", "0.002", "--quiet"])
    assert rc == 0
    with open_run(out) as run:
        np.testing.assert_allclose(run.strains, [0, 0.01, 0.02, 0.03], atol=1e-15)


@pytest.mark.slow
def test_missing_column_is_named(kept_run, tmp_path):
    _, frames = kept_run
    src = sorted(frames.glob("atoms.*.dump"))[0]
    lines = src.read_text().splitlines()
    header = [i for i, ln in enumerate(lines) if ln.startswith("ITEM: ATOMS")][0]
    cols = lines[header].split()[2:]
    drop = cols.index("iy")
    out_lines = lines[:header] + ["ITEM: ATOMS " + " ".join(c for c in cols if c != "iy")]
    for ln in lines[header + 1:]:
        parts = ln.split()
        out_lines.append(" ".join(p for i, p in enumerate(parts) if i != drop))
    bad = tmp_path / "bad.dump"
    bad.write_text("\n".join(out_lines) + "\n")
    step = src.name.split(".")[1]
    with pytest.raises(ValueError, match=r"lacks column\(s\) iy"):
        ingest([str(bad)], [str(frames / f"contacts.{step}.dump")], tmp_path / "x.h5",
               progress=False)
    assert not (tmp_path / "x.h5").exists()
    # a column under another name can be mapped
    text = (frames / f"contacts.{step}.dump").read_text().replace(" id1 ", " c_pp[1] ")
    renamed = tmp_path / "renamed.dump"
    renamed.write_text(text)
    with pytest.raises(ValueError, match=r"lacks column\(s\) id1"):
        ingest([str(src)], [str(renamed)], tmp_path / "y.h5", progress=False)
    ingest([str(src)], [str(renamed)], tmp_path / "y.h5", colmap={"c_pp[1]": "id1"},
           progress=False)
    with open_run(tmp_path / "y.h5") as run:
        assert len(run) == 1


def test_unwrap_strain_undoes_flips():
    Lx = Ly = 10.0
    strain = np.linspace(0, 1.2, 25)  # crosses two flips at xy = Lx/2
    tilt = strain * Ly
    flipped = tilt - Lx * np.round(tilt / Lx)  # LAMMPS keeps |xy| <= Lx/2
    np.testing.assert_allclose(unwrap_strain(flipped, Lx, Ly), strain, atol=1e-12)


def test_missing_files_and_unpaired_steps(tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing-here"):
        ingest(["nothing-here.*"], ["x"], tmp_path / "z.h5")
    with pytest.raises(ValueError, match="strain_rate and dt"):
        ingest(["a"], ["b"], tmp_path / "z.h5", strain_rate=1.0)
