"""The analysis settings as command-line options, in one place.

``jamflow analyze`` takes them, a campaign writes them for each analysis variant
(:meth:`jamflow.campaign.config.AnalysisSettings.cli_args`), and a thinned frame's rows are made
from them (:func:`jamflow.simulate.plan.parse_row_analysis`), so the three read the same words the
same way.
"""

from __future__ import annotations

import argparse
import shlex


def add_analysis_arguments(p: argparse.ArgumentParser) -> None:
    """The options that choose how frames are analysed."""
    p.add_argument("--mu", type=float, default=None,
                   help="friction coefficient (default: the run's parameter set)")
    p.add_argument("--epsilon", type=float, default=None,
                   help="mobilization threshold (default: 1e-12 for mu=1, 1e-8 for mu=0.1)")
    p.add_argument("--weak-as-sliding", action="store_true",
                   help="count contacts with |f_n| < 1e-7 as sliding (SI V.B)")
    p.add_argument("--contacts", choices=["geometric", "force"], default="geometric",
                   help="which contacts count: all touching pairs or only |f| >= 1e-7")
    p.add_argument("--k", type=int, default=None, help="pebble game k (default 3, or 2 if mu=0)")
    p.add_argument("--l", type=int, default=None, help="pebble game l (default 2)")
    p.add_argument("--rattler-rule", choices=["angle", "one_contact"], default=None,
                   help="rattlers with friction: 'angle' removes also two-contact particles "
                   "below theta_min(mu) (SI III), 'one_contact' only those with one contact "
                   "(SI Fig. 3); default as the SI: one_contact at finite rate, angle "
                   "quasi-statically")
    p.add_argument("--pseudo-frictional", action="store_true",
                   help="analyse a frictionless (mu = 0) run as if frictional, the procedure "
                   "of Vinutha & Sastry (SI Fig. 6c-d): (3,2) game, mobilized contacts from "
                   "balanced force networks with friction --pseudo-mu")
    p.add_argument("--pseudo-mu", default=None, metavar="inf|MU",
                   help="friction of the pseudo-frictional analysis: inf (every contact a "
                   "double edge; the default) or a number > 0, e.g. 1.0")
    p.add_argument("--contact-gap", type=float, default=None, metavar="DELTA",
                   help="pseudo-frictional contacts by gap: every pair with surface gap "
                   "|r_ij| - (R_i + R_j) < DELTA x small diameter, from the positions in the "
                   "sheared box (default: the stored contacts, i.e. overlaps)")
    p.add_argument("--pseudo-rule", default=None, metavar="least_friction|forced",
                   help="force solution that decides mobilization at finite --pseudo-mu: "
                   "least_friction (default: the vertex of the Coulomb LP with the least total "
                   "|f_t|) or forced (mobilized only where every balanced network is at the "
                   "Coulomb limit)")


def analysis_options(args: argparse.Namespace) -> dict:
    """The parsed analysis options as keywords of :func:`jamflow.analysis.run.analyze_run`."""
    pseudo_mu = None
    if args.pseudo_frictional:
        pseudo_mu = "inf" if args.pseudo_mu is None else args.pseudo_mu
    elif args.pseudo_mu is not None:
        raise ValueError("--pseudo-mu needs --pseudo-frictional")
    return dict(mu=args.mu, epsilon=args.epsilon, weak_as_sliding=args.weak_as_sliding,
                contacts=args.contacts, k=args.k, l=args.l, rattler_rule=args.rattler_rule,
                pseudo_mu=pseudo_mu, contact_gap=args.contact_gap, pseudo_rule=args.pseudo_rule)


class _RaisingParser(argparse.ArgumentParser):
    def error(self, message: str):
        raise ValueError(message)


def parse_analysis_options(options: str, prog: str = "analysis options") -> dict:
    """Keywords of :func:`jamflow.analysis.run.analyze_run` from an option string, e.g.
    ``"--epsilon 1e-08 --contacts geometric --k 3 --l 2"``; a bad option is a ValueError
    naming it."""
    parser = _RaisingParser(prog=prog, add_help=False)
    add_analysis_arguments(parser)
    return analysis_options(parser.parse_args(shlex.split(options)))
