"""store_every: the right frames keep their arrays, and the analysis still has every frame."""

import numpy as np
import pandas as pd
import pytest

from jamflow.analysis.run import analyze_run
from jamflow.analysis.synthetic import lattice_network
from jamflow.io.runfile import FrameData, RunWriter, open_run
from jamflow.simulate.frames import FrameStore
from jamflow.simulate.plan import parse_row_analysis

ATTRS = {"params": {"mu": 1.0, "N": 144}, "protocol": "finite_rate", "rate": 1e-3, "seed": 4,
         "set_name": "I"}
VARIANTS = ["--epsilon 1e-12 --contacts geometric --k 3 --l 2",
            "--epsilon 0.05 --contacts force --k 3 --l 2 --weak-as-sliding"]


def _frames(count=11):
    """Bond-diluted lattices from floppy to rigid, |f_t|/|f_n| in [0.9, 1] (some mobilized)."""
    rng = np.random.default_rng(5)
    out = []
    for k in range(count):
        net = lattice_network(12, 12, keep=0.55 + 0.04 * k, overlap=1e-3, rng=k)
        n, c = net.n_particles, net.n_contacts
        ratio = np.where(rng.random(c) < 0.2, 1.0, rng.uniform(0.9, 0.99, c))
        t = np.stack([-net.normal[:, 1], net.normal[:, 0]], axis=1)
        fn = net.fn * rng.uniform(0.5, 2.0, c)
        fn[rng.random(c) < 0.1] = 1e-9  # weak contacts
        arrays = {
            "id": np.arange(1, n + 1), "type": np.ones(n, int), "radius": net.radii,
            "mass": net.masses, "pos": net.positions, "image": np.zeros((n, 2), int),
            "vel": rng.normal(size=(n, 2)) * 1e-6, "omega": np.zeros(n),
            "ci": net.i, "cj": net.j, "fn": fn, "ft": (ratio * fn)[:, None] * t,
            "branch": net.branch, "shift": net.shift,
        }
        out.append(FrameData(k, 0.01 * k, 100 * k, net.box, arrays,
                             meta={"relax_steps": 0, "converged": True, "n_contacts": c}))
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("thin")
    frames = _frames()
    with RunWriter.create(d / "full.h5", ATTRS) as w:
        for fd in frames:
            w.append(fd)
    with RunWriter.create(d / "thin.h5", ATTRS) as w:
        store = FrameStore(w, n_frames=len(frames), store_every=4, row_analyses=VARIANTS)
        for fd in frames:
            store(fd)
    return d / "full.h5", d / "thin.h5"


def test_store_every_keeps_every_kth_and_the_last(runs):
    full, thin = runs
    with open_run(thin) as run:
        assert len(run) == 11
        assert np.flatnonzero(run.kept).tolist() == [0, 4, 8, 10]
        assert run.attrs["store_every"] == 4 and run.attrs["row_analyses"] == VARIANTS
        fr = run.frame(5)
        assert not fr.kept and len(fr.rows) == 2 and fr.meta["n_contacts"] > 0
        np.testing.assert_allclose(run.strains, 0.01 * np.arange(11))
    # the kept frames are bit for bit those of the full run
    with open_run(full) as a, open_run(thin) as b:
        for k in (0, 4, 8, 10):
            for key in ("pos", "fn", "ft", "branch", "ci", "shift"):
                np.testing.assert_array_equal(a.frame(k)[key], b.frame(k)[key])


@pytest.mark.parametrize("options", VARIANTS)
def test_analysis_of_a_thinned_run_equals_the_full_run(runs, options):
    full, thin = runs
    kw = parse_row_analysis(options)
    want = analyze_run(full, **kw)
    got = analyze_run(thin, **kw)
    assert len(got) == 11 and got["frame"].tolist() == list(range(11))
    pd.testing.assert_frame_equal(got, want, check_exact=True)
    # the frames really differ, so equal tables are not an accident of identical rows
    assert want["Z"].nunique() > 5 and want["n_m"].max() > 0


def test_thinned_frames_without_the_variant_are_an_error(runs):
    _, thin = runs
    with pytest.raises(ValueError, match="frame 1 was thinned.*recorded no row"):
        analyze_run(thin, epsilon=1e-3)


def test_bad_store_options(tmp_path):
    with RunWriter.create(tmp_path / "x.h5", ATTRS) as w:
        with pytest.raises(ValueError, match="needs at least one analysis variant"):
            FrameStore(w, 10, store_every=3)
        with pytest.raises(ValueError, match="integer >= 1"):
            FrameStore(w, 10, store_every=0, row_analyses=VARIANTS)
        with pytest.raises(ValueError, match="--row-analysis '--epsilon x'"):
            FrameStore(w, 10, store_every=2, row_analyses=["--epsilon x"])
    assert parse_row_analysis(VARIANTS[1]) == {
        "mu": None, "epsilon": 0.05, "weak_as_sliding": True, "contacts": "force", "k": 3,
        "l": 2, "rattler_rule": None, "pseudo_mu": None, "contact_gap": None,
        "pseudo_rule": None, "frame_analysis": None}
    assert parse_row_analysis("--pseudo-frictional")["pseudo_mu"] == "inf"


def test_simulate_refuses_thinning_without_rows_before_writing(tmp_path, capsys):
    from jamflow.cli import main

    out = tmp_path / "run.h5"
    rc = main(["simulate", "--set", "I", "--seed", "1", "--protocol", "finite_rate", "--N",
               "32", "--out", str(out), "--store-every", "2"])
    assert rc == 1 and "needs at least one analysis variant" in capsys.readouterr().err
    assert not out.exists() and not (tmp_path / "run.lammps").exists()


def test_fig1b_pools_the_kept_frames_of_a_thinned_run(runs, tmp_path):
    from jamflow.cli import main

    _, thin = runs
    out = tmp_path / "fig1b"
    assert main(["figures", "fig1b", "--run", str(thin), "--all-frames", "--out", str(out)]) == 0
    assert out.with_suffix(".png").exists()


def test_pseudo_frictional_rows_of_thinned_frames(tmp_path):
    # a frictionless run analysed pseudo-frictionally: thinned frames keep those rows too
    attrs = dict(ATTRS, params={"mu": 0.0, "N": 144}, protocol="quasistatic", rate=0.0)
    frames = _frames(4)
    for fd in frames:
        fd.arrays["ft"] = np.zeros_like(fd.arrays["ft"])
    options = ["--pseudo-frictional --pseudo-mu 1.0", "--contacts geometric"]
    full, thin = tmp_path / "full.h5", tmp_path / "thin.h5"
    with RunWriter.create(full, attrs) as w:
        for fd in frames:
            w.append(fd)
    with RunWriter.create(thin, attrs) as w:
        store = FrameStore(w, n_frames=4, store_every=3, row_analyses=options)
        for fd in frames:
            store(fd)
    with open_run(thin) as run:
        assert run.kept.tolist() == [True, False, False, True]
    for o in options:
        kw = parse_row_analysis(o)
        want, got = analyze_run(full, **kw), analyze_run(thin, **kw)
        pd.testing.assert_frame_equal(got, want, check_exact=True)
    assert (want["analysis_mode"] == "standard").all()
    assert (analyze_run(thin, pseudo_mu="1.0")["analysis_mode"] == "pseudo_frictional").all()
