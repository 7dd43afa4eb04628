"""The analysis settings, declared once: :data:`OPTIONS`.

One :class:`AnalysisOption` per setting of the per-frame analysis. Everything else that names
the settings is made from this table by a loop over it:

* ``jamflow analyze``'s options (:func:`add_analysis_arguments`) and their keywords of
  :func:`jamflow.analysis.run.analyze_run` (:func:`analysis_options`); a thinned frame's rows
  are made from the same words (:func:`jamflow.simulate.plan.parse_row_analysis`);
* the config keys ``analysis.<name>`` of the schema (:func:`schema_properties`, which
  :mod:`jamflow.campaign.schema` adds to ``workflow/schemas/config.schema.yaml``'s analysis
  group);
* a campaign's analysis variants, their folder names and the command line of their analyze
  jobs (:class:`jamflow.campaign.config.AnalysisSettings`: :func:`folder_name`,
  :func:`command_line`);
* the analysis options of ``jamflow figures packing`` and ``fig1b``
  (:data:`FRAME_OPTIONS`, :func:`frame_settings`).

A new setting is one entry here plus its field of
:class:`jamflow.analysis.frame.AnalysisParams` (``docs/development/extending.md``). This module
imports nothing heavy: the CLI reads it at start-up.
"""

from __future__ import annotations

import argparse
import shlex
from collections.abc import Callable
from dataclasses import dataclass, field


def format_number(x: float) -> str:
    """Short exact path form of a number: ``5e-04``, ``1e-12``, ``2.5e-05``; 0 is ``0``."""
    if x == 0:
        return "0"
    short = f"{x:.0e}"
    return short if float(short) == x else f"{x:.6g}"


@dataclass(frozen=True)
class AnalysisOption:
    """One analysis setting: its name, option, config key, folder token and command words.

    Attributes
    ----------
    name : str
        Keyword of :func:`~jamflow.analysis.run.analyze_run`, ``dest`` of the option, the
        config key ``analysis.<name>`` (when ``schema`` is given), and the field of
        :class:`~jamflow.analysis.frame.AnalysisParams` (when ``frame``).
    flag : str
        The option of ``jamflow analyze`` (``--epsilon``).
    argparse : dict
        Keywords of ``ArgumentParser.add_argument`` (``type``, ``choices``, ``action``,
        ``default``, ``help``, ``metavar``).
    schema : dict or None
        JSON-schema spec of the config key (with ``description`` and ``default``); None: not a
        key of the config's ``analysis``.
    frame : bool
        A field of ``AnalysisParams``: passed to it when a campaign checks its variants and
        offered by ``jamflow figures packing``.
    campaign : bool
        A setting of a campaign's analysis variants (False for ``mu``, which the parameter set
        gives).
    folder : callable or None
        ``settings -> token or None``: this setting's part of the variant's folder name
        (``eps~1e-12``), from the dict of all the variant's settings; None omits it. Default:
        ``<name>~<value>``, omitted while the value is None or the schema's default, so a new
        setting leaves every existing folder name as it is.
    words : callable or None
        ``settings -> words or None``: this setting's part of the analyze job's command line.
        Default: ``<flag> <value>`` (a switch: ``<flag>``), omitted at None or the default.
    check : callable or None
        ``value -> value``, raising ValueError: a check a campaign applies to the config
        value beyond what the schema can say (the error then names the key).
    """

    name: str
    flag: str
    argparse: dict = field(default_factory=dict)
    schema: dict | None = None
    frame: bool = True
    campaign: bool = True
    folder: Callable[[dict], str | None] | None = None
    words: Callable[[dict], str | None] | None = None
    check: Callable[[object], object] | None = None

    @property
    def default(self):
        """The config default (the schema's), else the option's."""
        if self.schema is not None and "default" in self.schema:
            return self.schema["default"]
        return self.argparse.get("default")

    def folder_token(self, settings: dict) -> str | None:
        if self.folder is not None:
            return self.folder(settings)
        value = settings.get(self.name)
        if value is None or value == self.default:
            return None
        return f"{self.name}~{value}"

    def command_words(self, settings: dict) -> str | None:
        if self.words is not None:
            return self.words(settings)
        value = settings.get(self.name)
        if value is None or value == self.default:
            return None
        if self.argparse.get("action") == "store_true":
            return self.flag if value else None
        return f"{self.flag} {shlex.quote(str(value))}"


def _pseudo(s: dict) -> bool:
    return s.get("pseudo_mu") is not None


def _check_frame_analysis(value):
    from jamflow.analysis.frame import load_frame_analysis

    load_frame_analysis(value)
    return value


#: every analysis setting, in the order of the analyze job's command line
OPTIONS: tuple[AnalysisOption, ...] = (
    AnalysisOption(
        "mu", "--mu", dict(type=float, default=None,
                           help="friction coefficient (default: the run's parameter set)"),
        campaign=False),
    AnalysisOption(
        "epsilon", "--epsilon",
        dict(type=float, default=None,
             help="mobilization threshold (default: 1e-12 for mu=1, 1e-8 for mu=0.1)"),
        schema={"description": "Mobilization threshold, mobilized when |f_t|/|f_n| > mu - "
                               "epsilon. null takes the SI's 1e-12 (mu = 1) or 1e-8 (mu = 0.1).",
                "type": ["number", "null"], "minimum": 0, "default": None},
        folder=lambda s: f"eps~{format_number(s['epsilon'])}",
        # pseudo-frictional: its epsilon is not an input (jamflow.analysis.pseudofrictional)
        words=lambda s: None if _pseudo(s) else f"--epsilon {s['epsilon']!r}"),
    AnalysisOption(
        "contacts", "--contacts",
        dict(choices=["geometric", "force"], default="geometric",
             help="which contacts count: all touching pairs or only |f| >= 1e-7"),
        schema={"description": "Which contacts count for rattlers, Z and the graph. geometric "
                               "= every touching pair; force = only |f| >= 1e-7.",
                "type": "string", "enum": ["geometric", "force"], "default": "geometric"},
        folder=lambda s: "contacts~" + (s["contacts"] if s.get("contact_gap") is None
                                        else f"gap{format_number(s['contact_gap'])}"),
        words=lambda s: (f"--contacts {s['contacts']}" if s.get("contact_gap") is None
                         else f"--contact-gap {s['contact_gap']!r}")),
    AnalysisOption(
        "k", "--k", dict(type=int, default=None, help="pebble game k (default 3, or 2 if mu=0)"),
        schema={"description": "Pebbles per particle; null picks 3 with friction, 2 without.",
                "type": ["integer", "null"], "minimum": 1, "default": None},
        folder=lambda s: f"kl~{s['k']}-{s['l']}", words=lambda s: f"--k {s['k']}"),
    AnalysisOption(
        "l", "--l", dict(type=int, default=None, help="pebble game l (default 2)"),
        schema={"description": "Trivial motions; null picks 2 (periodic box). (3, 3) is "
                               "Henkes et al. 2016.",
                "type": ["integer", "null"], "minimum": 0, "default": None},
        folder=lambda s: None,  # in k's kl~k-l
        words=lambda s: f"--l {s['l']}"),
    AnalysisOption(
        "rattler_rule", "--rattler-rule",
        dict(choices=["angle", "one_contact"], default=None,
             help="rattlers with friction: 'angle' removes also two-contact particles below "
                  "theta_min(mu) (SI III), 'one_contact' only those with one contact (SI Fig. "
                  "3); default as the SI: one_contact at finite rate, angle quasi-statically"),
        schema={"description": "Rattler removal with friction, recursive: angle = also "
                               "two-contact particles at an angle below pi - 2 atan(mu) (SI "
                               "section III, for force-balanced frames); one_contact = only "
                               "particles with one contact (SI Fig. 3, finite rate). null "
                               "takes the SI's choice: one_contact for finite_rate entries, "
                               "angle for quasistatic ones. mu = 0 always removes particles "
                               "with fewer than 3 contacts.",
                "type": ["string", "null"], "enum": ["angle", "one_contact", None],
                "default": None},
        folder=lambda s: None if _pseudo(s) else f"rattlers~{s['rattler_rule']}",
        words=lambda s: None if _pseudo(s) else f"--rattler-rule {s['rattler_rule']}"),
    AnalysisOption(
        "weak_as_sliding", "--weak-as-sliding",
        dict(action="store_true", help="count contacts with |f_n| < 1e-7 as sliding (SI V.B)"),
        schema={"description": "Also count contacts with |f_n| < 1e-7 as sliding (SI section "
                               "V.B).",
                "type": "boolean", "default": False},
        folder=lambda s: f"weak~{int(s['weak_as_sliding'])}",
        words=lambda s: "--weak-as-sliding" if s["weak_as_sliding"] else None),
    AnalysisOption(
        "pseudo_mu", "--pseudo-mu",
        dict(default=None, metavar="inf|MU",
             help="friction of the pseudo-frictional analysis: inf (every contact a double "
                  "edge; the default) or a number > 0, e.g. 1.0"),
        # the config's pseudo_frictional (a list, one variant each) is in the schema file
        frame=False,
        folder=lambda s: f"pseudo~{s['pseudo_mu']:g}" if _pseudo(s) else None,
        words=lambda s: (f"--pseudo-frictional --pseudo-mu {s['pseudo_mu']!r}" if _pseudo(s)
                         else None)),
    AnalysisOption(
        "contact_gap", "--contact-gap",
        dict(type=float, default=None, metavar="DELTA",
             help="pseudo-frictional contacts by gap: every pair with surface gap |r_ij| - "
                  "(R_i + R_j) < DELTA x small diameter, from the positions in the sheared box "
                  "(default: the stored contacts, i.e. overlaps)"),
        schema={"description": "Contacts of the pseudo-frictional analysis by gap: every pair "
                               "with surface gap |r_ij| - (R_i + R_j) < contact_gap x small "
                               "diameter, from the stored positions in the sheared box. null: "
                               "the stored contacts (the overlaps a force-free frame keeps "
                               "where its quench stopped). Part of the analysis directory name "
                               "(contacts~gap1e-04).",
                "type": ["number", "null"], "exclusiveMinimum": 0, "default": 1.0e-4},
        frame=False,
        folder=lambda s: None, words=lambda s: None),  # in contacts' token and words
    AnalysisOption(
        "pseudo_rule", "--pseudo-rule",
        dict(default=None, metavar="least_friction|forced",
             help="force solution that decides mobilization at finite --pseudo-mu: "
                  "least_friction (default: the vertex of the Coulomb LP with the least total "
                  "|f_t|) or forced (mobilized only where every balanced network is at the "
                  "Coulomb limit)"),
        schema={"description": "The force solution that decides which contacts the "
                               "pseudo-frictional analysis with finite friction mobilizes: "
                               "least_friction = the vertex of the Coulomb linear program with "
                               "the least total |f_t| (contacts on the Coulomb limit there are "
                               "mobilized); forced = only contacts that every balanced network "
                               "loads to the Coulomb limit.",
                "type": "string", "enum": ["least_friction", "forced"],
                "default": "least_friction"},
        frame=False,
        folder=lambda s: f"rule~{s['pseudo_rule']}" if _pseudo(s) else None,
        words=lambda s: f"--pseudo-rule {s['pseudo_rule']}" if _pseudo(s) else None),
    AnalysisOption(
        "frame_analysis", "--frame-analysis",
        dict(default=None, metavar="MODULE:CLASS",
             help="the FrameAnalysis subclass that makes the rows, e.g. mypkg.ana:MyAnalysis "
                  "(importable; default jamflow.analysis.frame:FrameAnalysis)"),
        schema={"description": "A subclass of jamflow.analysis.frame.FrameAnalysis that makes "
                               "the rows of the standard analysis, as 'module:Class' (importable "
                               "by the workflow's jobs, e.g. on PYTHONPATH); its extra columns "
                               "reach the per-frame tables and the aggregate. null: "
                               "FrameAnalysis. Part of the analysis directory name when set "
                               "(_frame~module.Class).",
                "type": ["string", "null"], "default": None},
        frame=False,
        folder=lambda s: (None if s.get("frame_analysis") is None
                          else "frame~" + s["frame_analysis"].replace(":", ".")),
        check=_check_frame_analysis),
)

OPTION = {o.name: o for o in OPTIONS}
#: the settings of a campaign's analysis variants (all but mu)
CAMPAIGN_OPTIONS = tuple(o for o in OPTIONS if o.campaign)
#: the settings that are fields of AnalysisParams and come from the config
FRAME_OPTIONS = tuple(o for o in CAMPAIGN_OPTIONS if o.frame)
#: the order of the tokens of a folder name as it has always been; a setting not listed adds
#: its token (if any) at the end, in table order
FOLDER_ORDER = ("epsilon", "weak_as_sliding", "contacts", "k", "rattler_rule", "pseudo_mu",
                "pseudo_rule")


def folder_name(settings: dict) -> str:
    """The folder of an analysis variant, e.g.
    ``eps~1e-12_weak~0_contacts~geometric_kl~3-2_rattlers~one_contact``."""
    order = [OPTION[n] for n in FOLDER_ORDER]
    order += [o for o in CAMPAIGN_OPTIONS if o.name not in FOLDER_ORDER]
    return "_".join(t for o in order if (t := o.folder_token(settings)) is not None)


def command_line(settings: dict) -> str:
    """The ``jamflow analyze`` options of an analysis variant, e.g.
    ``--epsilon 1e-12 --contacts geometric --k 3 --l 2 --rattler-rule angle``."""
    return " ".join(w for o in CAMPAIGN_OPTIONS if (w := o.command_words(settings)) is not None)


def schema_properties() -> dict[str, dict]:
    """The config keys ``analysis.<name>`` of the settings, name -> JSON-schema spec."""
    return {o.name: dict(o.schema) for o in OPTIONS if o.schema is not None}


def add_analysis_arguments(p: argparse.ArgumentParser,
                           options: tuple[AnalysisOption, ...] = OPTIONS) -> None:
    """The options that choose how frames are analysed (``options``: a part of the table)."""
    for o in options:
        p.add_argument(o.flag, dest=o.name, **o.argparse)
        if o.name == "pseudo_mu":
            p.add_argument("--pseudo-frictional", action="store_true",
                           help="analyse a frictionless (mu = 0) run as if frictional, the "
                           "procedure of Vinutha & Sastry (SI Fig. 6c-d): (3,2) game, mobilized "
                           "contacts from balanced force networks with friction --pseudo-mu")


def analysis_options(args: argparse.Namespace) -> dict:
    """The parsed analysis options as keywords of :func:`jamflow.analysis.run.analyze_run`."""
    kw = {o.name: getattr(args, o.name) for o in OPTIONS}
    if args.pseudo_frictional:
        kw["pseudo_mu"] = "inf" if args.pseudo_mu is None else args.pseudo_mu
    elif args.pseudo_mu is not None:
        raise ValueError("--pseudo-mu needs --pseudo-frictional")
    return kw


def frame_settings(args: argparse.Namespace) -> dict:
    """Keywords of :class:`~jamflow.analysis.frame.AnalysisParams` from options added with
    ``add_analysis_arguments(p, FRAME_OPTIONS)``; an option left unset keeps the field's
    default."""
    return {o.name: v for o in FRAME_OPTIONS if (v := getattr(args, o.name)) is not None}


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


__all__ = ["AnalysisOption", "OPTIONS", "OPTION", "CAMPAIGN_OPTIONS", "FRAME_OPTIONS",
           "FOLDER_ORDER", "folder_name", "command_line", "schema_properties",
           "add_analysis_arguments", "analysis_options", "frame_settings",
           "parse_analysis_options", "format_number"]
