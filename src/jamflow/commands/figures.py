"""``jamflow figures``: draw the SI figures and per-run diagnostics from campaign tables.

Examples::

    jamflow figures fig2 --aggregate results/aggregate/binned.csv --out results/figures/fig2
    jamflow figures fig5 --frames results/II/quasistatic/rate~0/seed~1/frames.csv --out fig5
    jamflow figures diagnostics --frames frames.csv --out results/figures/diag/run1
    jamflow figures diagnostics --frames a.csv b.csv --each --out results/figures/diag/
    jamflow figures packing --run results/IV/quasistatic/rate~0/seed~1/run.h5 --frame -1 \\
        --epsilon 1e-8 --weak-as-sliding --out packing
    jamflow figures fig1b --network frame.npz --mu 0.1 --out fig1b
    jamflow figures fig1b --run results/IV/quasistatic/rate~0/seed~*/run.h5 --all-frames \\
        --tables results/IV/quasistatic/rate~0/seed~*/eps~*weak~1*/frames.csv --out fig1b
    jamflow figures all --aggregate agg.csv --frames frames.csv --outdir results/figures
    jamflow figures redraw docs/figures --from results/aggregate/frames.csv
    jamflow figures redraw docs/showcase

Every figure is written as ``<out>.png`` and ``<out>.pdf``. Tables may be CSV or Parquet and
several files are concatenated. matplotlib is imported only when a figure is drawn.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jamflow.analysis.options import FRAME_OPTIONS, add_analysis_arguments, frame_settings

FIGURES = ("fig1b", "fig2", "fig3", "fig4", "fig5", "fig6", "fig6_strain", "relaxation",
           "diagnostics", "packing", "all", "redraw")


def _add_agg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--aggregate", nargs="+", required=True, metavar="CSV", help="aggregated table(s)"
    )
    p.add_argument("--epsilon", type=float, default=None, help="draw only this epsilon")


def _add_pseudo_variant(p: argparse.ArgumentParser) -> None:
    p.add_argument("--contact-gap", type=float, default=None,
                   help="pseudo-frictional variant drawn: its contact gap (default 1e-4 if "
                        "present, else the smallest)")
    p.add_argument("--pseudo-rule", default=None,
                   help="pseudo-frictional variant drawn: its force solution (default "
                        "least_friction if present)")


def _add_out(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, help="output stem: writes <out>.png and <out>.pdf")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="figure", metavar="FIGURE", required=True)

    p = sub.add_parser("fig2", help="P_inf vs Z_mu, finite rate, per rate (mu = 1)")
    _add_agg(p)
    p.add_argument("--mu", type=float, default=1.0)
    _add_out(p)

    p = sub.add_parser("fig3", help="finite rate at mu = 0.1: sigma_xy vs strain, P_inf vs Z_mu")
    _add_agg(p)
    p.add_argument("--mu", type=float, default=0.1)
    _add_out(p)

    p = sub.add_parser("fig4", help="quasi-static: forces and largest cluster vs Z_mu, Z_NR")
    _add_agg(p)
    p.add_argument("--mu", type=float, default=0.1)
    p.add_argument("--frames", nargs="+", default=None, metavar="CSV",
                   help="per-frame table(s): draw every frame's cluster fraction under the "
                        "bin means")
    _add_out(p)

    p = sub.add_parser("fig5", help="one quasi-static sample at several epsilon (frames table)")
    p.add_argument("--frames", nargs="+", required=True, metavar="CSV")
    p.add_argument("--mu-a", type=float, default=0.1, help="friction of panels (a), (b)")
    p.add_argument("--mu-c", type=float, default=1.0, help="friction of panel (c)")
    p.add_argument("--seed", type=int, default=None, help="sample seed (default: the first)")
    p.add_argument("--set-a", default=None, help="parameter set of panels (a), (b)")
    p.add_argument("--set-c", default=None, help="parameter set of panel (c)")
    p.add_argument("--epsilons", type=float, nargs="+", default=None)
    p.add_argument("--cluster", default="P_inf", help="rigid-cluster column (default P_inf)")
    p.add_argument("--include-unbalanced", action="store_true",
                   help="also draw quasi-static frames flagged force_balanced = False")
    _add_out(p)

    p = sub.add_parser("fig6", help="redundant fraction and floppy modes vs Z (mu = 0, 1)")
    _add_agg(p)
    p.add_argument("--frames", nargs="+", default=None, metavar="CSV",
                   help="per-frame table(s): draw every frame under the bin means and count "
                        "the frames near isostaticity with redundant bonds and floppy modes")
    p.add_argument("--mu-a", type=float, default=0.0)
    p.add_argument("--mu-b", type=float, default=1.0)
    p.add_argument("--protocol", choices=("finite_rate", "quasistatic", "any"),
                   default="quasistatic",
                   help="runs drawn (default quasistatic; 'any' draws every protocol, each "
                        "curve labelled by its rate)")
    _add_pseudo_variant(p)
    _add_out(p)

    p = sub.add_parser("fig6_strain",
                       help="frictionless runs vs strain: pseudo-frictional Z_mu, P_inf; real P")
    p.add_argument("--frames", nargs="+", required=True, metavar="CSV")
    p.add_argument("--mu", type=float, default=0.0, help="friction of the runs (default 0)")
    _add_pseudo_variant(p)
    _add_out(p)

    p = sub.add_parser("relaxation",
                       help="relaxation steps and time per quasi-static step vs strain, per run")
    p.add_argument("--frames", nargs="+", required=True, metavar="CSV")
    _add_out(p)

    p = sub.add_parser("diagnostics", help="one run's per-frame numbers against strain")
    p.add_argument("--frames", nargs="+", required=True, metavar="CSV")
    p.add_argument("--set", default=None)
    p.add_argument("--protocol", choices=("finite_rate", "quasistatic"), default=None)
    p.add_argument("--rate", type=float, default=None)
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--epsilon", type=float, default=None)
    p.add_argument(
        "--each",
        action="store_true",
        help="one figure per run in the table: --out is then a directory",
    )
    _add_out(p)

    for name, text in (
        ("fig1b", "|f_n| vs angle between contacts of two-contact particles (one frame)"),
        ("packing", "one frame's packing with rigid clusters coloured"),
    ):
        p = sub.add_parser(name, help=text)
        src = p.add_mutually_exclusive_group(required=True)
        src.add_argument("--run", nargs="+" if name == "fig1b" else None,
                         help="run file(s) (HDF5) written by jamflow simulate/ingest")
        src.add_argument(
            "--network", help=".npz from jamflow.figures.save_network_npz (optionally labelled)"
        )
        p.add_argument("--frame", type=int, default=-1, help="frame of --run (default: last)")
        if name == "fig1b":
            p.add_argument("--all-frames", action="store_true",
                           help="pool every frame of every --run (within --strain-range), "
                                "leaving out frames flagged unbalanced in --tables")
            p.add_argument("--tables", nargs="+", default=None, metavar="CSV",
                           help="per-frame tables of the runs: their force_balanced flags "
                                "select the frames pooled")
            p.add_argument("--strain-range", type=float, nargs=2, default=None,
                           metavar=("LO", "HI"), help="pool only frames with LO <= strain <= HI")
        p.add_argument("--mu", type=float, default=None, help="default: the run's parameter set")
        # The analysis settings of jamflow analyze (jamflow.analysis.options.FRAME_OPTIONS);
        # fig1b uses only --contacts (which contacts count). --rattler-rule: default angle.
        add_analysis_arguments(p, FRAME_OPTIONS)
        p.add_argument("--title", default=None)
        _add_out(p)

    p = sub.add_parser("all", help="Figs. 2, 3, 4, 6 (aggregate), 5 and relaxation (frames) "
                                   "into --outdir")
    p.add_argument("--aggregate", nargs="+", required=True, metavar="CSV")
    p.add_argument("--frames", nargs="+", default=None, metavar="CSV", help="for Fig. 5")
    p.add_argument("--outdir", required=True)

    p = sub.add_parser("redraw", help="a figure folder's figures from its committed per-frame "
                                      "table (frames.csv.gz) and recipe (redraw.yaml)")
    p.add_argument("folders", nargs="+", metavar="FOLDER", help="e.g. docs/figures")
    p.add_argument("--from", dest="source", default=None, metavar="CSV",
                   help="store this campaign table (results/aggregate/frames.csv) as the "
                        "folder's frames.csv.gz first (one folder only)")


def _load_frame(args):
    """``(network, labels or None, mu or None)`` from ``--run``/``--frame`` or ``--network``.

    From a run file, ``mu`` defaults to the run's parameter set and the run's identity (set,
    protocol, rate, seed) goes into ``network.meta`` for the picture's caption.
    """
    from jamflow import figures as F

    if args.network:
        network, labels = F.load_network_npz(args.network)
        mu = args.mu if args.mu is not None else network.meta.get("mu")
        return network, labels, mu
    from jamflow.analysis.run import run_identity
    from jamflow.io.runfile import open_run

    with open_run(args.run) as run:
        try:
            network = run.frame(args.frame).network
        except IndexError as exc:
            raise ValueError(str(exc)) from None
        attrs = dict(run.attrs)
    mu = args.mu
    if mu is None:
        mu = (attrs.get("params") or {}).get("mu")
        if mu is None:
            raise KeyError(f"{args.run}: the run records no friction coefficient 'mu'; pass --mu")
    ident = run_identity(attrs)
    network.meta.update({k: ident[k] for k in ("set", "protocol", "rate", "seed")})
    network.meta.update(frame=network.meta.get("index", args.frame), mu=float(mu))
    return network, None, float(mu)


def _unbalanced_keys(tables) -> tuple[set[tuple], bool]:
    """(set, protocol, rate, seed, frame) of every frame flagged unbalanced in ``tables``, and
    whether the tables record force balance at all (a ``force_balanced`` column)."""
    from jamflow import figures as F
    from jamflow.campaign.aggregate import unbalanced_mask

    if not tables:
        return set(), False
    t = F.read_tables(tables)
    bad = t[unbalanced_mask(t)]
    keys = {(str(r["set"]), str(r["protocol"]), float(r["rate"]), int(r["seed"]),
             int(r["frame"])) for _, r in bad.iterrows()}  # fmt: skip
    return keys, "force_balanced" in t.columns


def _load_pooled_frames(args):
    """The frames Fig. 1b pools: ``--frame`` of each ``--run``, or with ``--all-frames`` every
    frame in ``--strain-range`` that no ``--tables`` row flags unbalanced.

    Returns ``(networks, mu, description of the pooled frames for the caption)``.
    """
    from jamflow.analysis.run import run_identity
    from jamflow.io.runfile import open_run

    unbalanced, flagged = _unbalanced_keys(args.tables)
    networks, mus, strains, idents, n_left_out = [], set(), [], [], 0
    for path in args.run:
        with open_run(path) as run:
            attrs = dict(run.attrs)
            mu = args.mu if args.mu is not None else (attrs.get("params") or {}).get("mu")
            if mu is None:
                raise KeyError(f"{path}: the run records no friction coefficient 'mu'; pass --mu")
            ident = run_identity(attrs)
            if args.all_frames:
                indices = range(len(run))
            else:
                try:
                    indices = [run.frame(args.frame).index]
                except IndexError as exc:
                    raise ValueError(str(exc)) from None
            for q in indices:
                fr = run.frame(q)
                if not fr.kept:  # thinned by store_every: no contacts to pool
                    continue
                strain = float(fr.strain)
                if args.strain_range and not (args.strain_range[0] <= strain
                                              <= args.strain_range[1]):
                    continue
                key = (str(ident["set"]), str(ident["protocol"]), float(ident["rate"]),
                       int(ident["seed"]), int(fr.index))  # fmt: skip
                if key in unbalanced:
                    n_left_out += 1
                    continue
                net = fr.network
                net.meta.update({k: ident[k] for k in ("set", "protocol", "rate", "seed")})
                net.meta.update(frame=key[-1], strain=strain, mu=float(mu))
                networks.append(net)
                mus.add(float(mu))
                strains.append(strain)
                idents.append(ident)
    if len(mus) > 1:
        raise ValueError(f"fig1b: the runs have different mu {sorted(mus)}; pool one mu")
    if not networks:
        return [], (mus.pop() if mus else float(args.mu or 0.0)), "no frame selected"
    return networks, mus.pop(), _pooled_text(idents, strains, n_left_out, flagged,
                                             args.tables is not None)


def _pooled_text(idents, strains, n_left_out, flagged, had_tables) -> str:
    """'pooled over 12 frames of set IV (quasi-static; seeds 1, 2), strain 0-0.5, ...'."""
    sets = ", ".join(sorted({str(i["set"]) for i in idents}))
    seeds = ", ".join(str(s) for s in sorted({int(i["seed"]) for i in idents}))
    quasistatic = all(i["protocol"] == "quasistatic" for i in idents)
    if quasistatic:
        how = "quasi-static"
    else:
        rates = sorted({float(i["rate"]) for i in idents if i["protocol"] != "quasistatic"},
                       reverse=True)  # fmt: skip
        how = "finite rate " + ", ".join(f"{r:g}" for r in rates)
    n = len(strains)
    text = (f"pooled over {n} frame{'s' * (n != 1)} of set {sets} ({how}; "
            f"seed{'s' * (len(seeds.split(',')) != 1)} {seeds}), "
            f"strain {min(strains):.3g}-{max(strains):.3g}")  # fmt: skip
    if not quasistatic:
        text += " (finite rate: no force-balance filter)"
    elif flagged:
        text += f", force-balanced only ({n_left_out} unbalanced left out)"
    elif had_tables:
        text += " (tables record no force balance: no frame filtered)"
    return text


def _labels_for_packing(args, network, labels, mu):
    """The per-particle labels: from the file, else by running the frame analysis."""
    if labels is not None:
        return labels
    if mu is None:
        raise ValueError(f"{args.network}: no labels and no mu stored; give --mu to analyse it")
    from jamflow.analysis.frame import AnalysisParams, analyze_frame

    params = AnalysisParams(mu=mu, **frame_settings(args))
    return analyze_frame(network, params)


def run(args: argparse.Namespace) -> int:
    # The figure functions draw on Agg canvases directly (no pyplot), so no backend is chosen.
    from jamflow import figures as F
    from jamflow.figures._common import select

    fig = args.figure
    if fig in ("fig2", "fig3"):
        agg = F.read_tables(args.aggregate)
        getattr(F, fig)(agg, args.out, mu=args.mu, epsilon=args.epsilon)
    elif fig == "fig4":
        F.fig4(F.read_tables(args.aggregate), args.out, mu=args.mu, epsilon=args.epsilon,
               frames=F.read_tables(args.frames) if args.frames else None)
    elif fig == "fig6":
        agg = F.read_tables(args.aggregate)
        F.fig6(
            agg,
            args.out,
            frames=F.read_tables(args.frames) if args.frames else None,
            mu_a=args.mu_a,
            mu_b=args.mu_b,
            protocol=None if args.protocol == "any" else args.protocol,
            epsilon=args.epsilon,
            contact_gap=args.contact_gap,
            rule=args.pseudo_rule,
        )
    elif fig == "fig6_strain":
        F.fig6_strain(F.read_tables(args.frames), args.out, mu=args.mu,
                      contact_gap=args.contact_gap, rule=args.pseudo_rule)
    elif fig == "fig5":
        frames = F.read_tables(args.frames)
        F.fig5(
            frames,
            args.out,
            mu_a=args.mu_a,
            mu_c=args.mu_c,
            seed=args.seed,
            set_a=args.set_a,
            set_c=args.set_c,
            epsilons=args.epsilons,
            cluster=args.cluster,
            include_unbalanced=args.include_unbalanced,
        )
    elif fig == "relaxation":
        F.relaxation(F.read_tables(args.frames), args.out)
    elif fig == "diagnostics":
        frames = F.read_tables(args.frames)
        from jamflow.figures._common import check_frames

        check_frames(frames)
        frames = select(
            frames,
            set=args.set,
            protocol=args.protocol,
            rate=args.rate,
            seed=args.seed,
            epsilon=args.epsilon,
        )
        if args.each:
            outdir = Path(args.out)
            runs = F.runs_in(frames)
            for key in runs:
                s, protocol, rate, seed = key
                one = select(frames, set=s, protocol=protocol, rate=float(rate), seed=int(seed))
                F.run_diagnostics(one, outdir / F.run_id(key))
            print(f"jamflow figures: {len(runs)} run diagnostics in {outdir}")
            return 0
        F.run_diagnostics(frames, args.out)
    elif fig == "fig1b" and args.run:
        networks, mu, pooled = _load_pooled_frames(args)
        F.fig1b(networks, args.out, mu=mu, counted=args.contacts, title=args.title,
                pooled=pooled)  # fmt: skip
    elif fig in ("fig1b", "packing"):
        network, labels, mu = _load_frame(args)
        if fig == "fig1b":
            if mu is None:
                raise ValueError(f"{args.network}: no mu stored; give --mu for theta_min")
            counted = network.contact_mask(args.contacts)
            F.fig1b(network, args.out, mu=mu, counted=counted, title=args.title)
        else:
            result = _labels_for_packing(args, network, labels, mu)
            F.packing_picture(network, result, args.out, title=args.title)
    elif fig == "redraw":
        from jamflow.figures.redraw import redraw

        if args.source and len(args.folders) > 1:
            raise ValueError("redraw --from stores one table: give one folder")
        for folder in args.folders:
            written = redraw(folder, args.source)
            print(f"jamflow figures: redrew {len(written)} figures in {folder}: "
                  + ", ".join(p.name for p in written))
        return 0
    elif fig == "all":
        outdir = Path(args.outdir)
        agg = F.read_tables(args.aggregate)
        for name in ("fig2", "fig3", "fig4", "fig6"):
            getattr(F, name)(agg, outdir / name)
        if args.frames:
            frames = F.read_tables(args.frames)
            F.fig5(frames, outdir / "fig5")
            F.relaxation(frames, outdir / "relaxation")
            F.fig6(agg, outdir / "fig6", frames=frames)
            F.fig6_strain(frames, outdir / "fig6_strain")
        print(f"jamflow figures: wrote figures to {outdir}")
        return 0
    else:  # pragma: no cover - argparse restricts the choices
        raise ValueError(f"unknown figure {fig!r}; choose from {', '.join(FIGURES)}")
    print(f"jamflow figures: wrote {args.out}.png and {args.out}.pdf")
    return 0
