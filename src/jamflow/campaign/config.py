"""The campaign of a config: which runs, which analyses, which files.

The Snakefile stays declarative by asking this module every question about the config:
which (entry, protocol, rate, seed) runs exist, which analysis variants apply to each, and what
their paths are. Keeping it here means the same code is unit-tested, and ``jamflow`` users can
ask the same questions from Python.

Paths (all under ``results/``)::

    {entry}/parameters.json                                   resolved parameter set
    {entry}/packings/seed~{seed}.h5                           prepared unjammed packing
    {entry}/{protocol}/rate~{rate}/seed~{seed}/run.h5         LAMMPS frames
    {entry}/{protocol}/rate~{rate}/seed~{seed}/{akey}/frames.csv   per-frame analysis
    aggregate/frames.csv, aggregate/binned.csv                all runs, binned
    figures/...                                               SI figures and diagnostics

``akey`` is derived from the analysis settings
(``eps~1e-12_weak~0_contacts~geometric_kl~3-2_rattlers~one_contact``)
so that changing epsilon or (k, l) writes new analysis files and never touches a simulation.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any

from jamflow.analysis.frame import AnalysisParams
from jamflow.analysis.options import (
    CAMPAIGN_OPTIONS,
    FRAME_OPTIONS,
    OPTION,
    command_line,
    folder_name,
)
from jamflow.analysis.pseudofrictional import (
    DEFAULT_PSEUDO_RULE,
    PSEUDO_EPSILON,
    check_pseudo_rule,
    parse_contact_gap,
    parse_pseudo_mu,
)
from jamflow.analysis.rattlers import default_rattler_rule
from jamflow.params import converged_dt, get_parameter_set

PROTOCOLS = ("finite_rate", "quasistatic")
#: the keys of a config's ``analysis``: the settings of jamflow.analysis.options (those with a
#: config key) and the lists that make variants of them
ANALYSIS_KEYS = tuple(o.name for o in CAMPAIGN_OPTIONS if o.schema is not None) + (
    "pseudo_frictional", "contact_gap_scan")
#: the keys that set the pseudo-frictional variants only (SI Fig. 6c-d)
PSEUDO_KEYS = ("pseudo_frictional", "contact_gap", "contact_gap_scan", "pseudo_rule")
#: contacts by gap of the pseudo-frictional analysis when the config says nothing: delta (units
#: of the small diameter); docs/guide/pseudo-frictional.md says why 1e-4
DEFAULT_CONTACT_GAP = 1e-4


class ConfigError(ValueError):
    """A config that cannot describe a campaign; the message names the key."""


#: significant digits of a rate's folder name (:func:`format_rate`)
RATE_DIGITS = 6


def format_rate(rate: float) -> str:
    """Canonical path form of a shear rate: scientific notation with the mantissa's trailing
    zeros dropped, at most :data:`RATE_DIGITS` significant digits (``2e-03``, ``5e-06``,
    ``1.6e-03``); quasi-static runs use ``0``. Equal rates however written (``1.0e-3``,
    ``0.001``, ``1e-3``) get one name, and a rate is only accepted when its name gives it back
    exactly (:func:`check_rate`), so two different rates never share a folder either."""
    if rate == 0:
        return "0"
    mantissa, exponent = f"{rate:.{RATE_DIGITS - 1}e}".split("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return f"{mantissa}e{exponent}"


def check_rate(rate: float, where: str) -> float:
    """``rate`` when its folder name (:func:`format_rate`) gives it back exactly; otherwise a
    ConfigError naming ``where`` and the value to give instead."""
    name = format_rate(rate)
    if float(name) != rate:
        raise ConfigError(
            f"{where}: {rate!r} has more than {RATE_DIGITS} significant digits; its folder "
            f"would be rate~{name}, which is {float(name)!r}: give {float(name)!r} (so that "
            "near-equal rates never share a folder or split into two)")
    return rate


class AnalysisSettings:
    """Settings of one analysis variant of a run: a value for each setting of
    :data:`jamflow.analysis.options.CAMPAIGN_OPTIONS` (None where it does not apply), read as
    attributes (``settings.epsilon``, ``settings.pseudo_mu``). Its folder name :attr:`key`
    and its analyze options :meth:`cli_args` are made from that table."""

    def __init__(self, **values):
        unknown = sorted(set(values) - {o.name for o in CAMPAIGN_OPTIONS})
        if unknown:
            raise TypeError(f"AnalysisSettings: no analysis setting(s) {unknown}")
        self.__dict__["values"] = {o.name: values.get(o.name) for o in CAMPAIGN_OPTIONS}

    def __getattr__(self, name: str):
        try:
            return self.__dict__["values"][name]
        except KeyError:
            raise AttributeError(f"AnalysisSettings has no setting {name!r}") from None

    def __setattr__(self, name, value):
        raise AttributeError("AnalysisSettings is immutable")

    def __eq__(self, other) -> bool:
        return isinstance(other, AnalysisSettings) and self.values == other.values

    def __hash__(self) -> int:
        return hash(tuple(self.values.items()))

    def __repr__(self) -> str:
        given = ", ".join(f"{k}={v!r}" for k, v in self.values.items() if v is not None)
        return f"AnalysisSettings({given})"

    @property
    def key(self) -> str:
        """The variant's folder name (:func:`jamflow.analysis.options.folder_name`)."""
        return folder_name(self.values)

    def cli_args(self) -> str:
        """The variant's ``jamflow analyze`` options
        (:func:`jamflow.analysis.options.command_line`)."""
        return command_line(self.values)


@dataclass(frozen=True)
class Run:
    entry: str
    protocol: str
    rate: float
    seed: int

    @property
    def rate_str(self) -> str:
        return format_rate(self.rate)

    @property
    def dir(self) -> str:
        return f"results/{self.entry}/{self.protocol}/rate~{self.rate_str}/seed~{self.seed}"

    @property
    def run_file(self) -> str:
        return f"{self.dir}/run.h5"


@dataclass
class Entry:
    name: str
    set: str
    protocol: str
    rates: list[float]
    seeds: list[int]
    strain_max: float
    frame_interval: float | None
    parameters: dict[str, Any]
    analyses: list[AnalysisSettings]
    ranks: int = 1
    store_every: int = 1
    #: how the entry chose its dt: "table" (the set's, Table I's 0.002), "converged" (the
    #: timestep study's, :data:`jamflow.params.CONVERGED_DT`) or "value" (a number)
    dt_option: str = "table"
    extra: dict[str, Any] = field(default_factory=dict)


class Campaign:
    """A validated campaign. Build it with :meth:`from_config` from the Snakemake config.

    Parameters
    ----------
    entries : dict of str to Entry
        The campaign's entries by name.
    config : dict
        The config they came from.

    Examples
    --------
    >>> config = {"seeds": [1, 2], "campaign": {
    ...     "qs": {"set": "II", "protocol": "quasistatic", "N": 64, "strain_max": 0.1},
    ...     "fr": {"set": "II", "protocol": "finite_rate", "rates": [1e-3, 1e-4], "N": 64,
    ...            "strain_max": 0.1, "seeds": [3]}}}
    >>> campaign = Campaign.from_config(config)
    >>> len(campaign.runs())
    4
    >>> for run in campaign.runs("fr"):
    ...     print(run.run_file)
    results/fr/finite_rate/rate~1e-03/seed~3/run.h5
    results/fr/finite_rate/rate~1e-04/seed~3/run.h5
    >>> campaign.entry("qs").analyses[0].cli_args()
    '--epsilon 1e-12 --contacts geometric --k 3 --l 2 --rattler-rule angle'
    """

    def __init__(self, entries: dict[str, Entry], config: dict):
        self.entries = entries
        self.config = config

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_config(cls, config: dict) -> Campaign:
        """Validate a config (as Snakemake loads ``config.yaml``) into a campaign.

        Parameters
        ----------
        config : dict
            ``sets``, ``seeds``, ``analysis`` and ``campaign`` (one entry per name).

        Returns
        -------
        Campaign
            The entries with their resolved parameter sets and analysis variants.

        Raises
        ------
        ConfigError
            If the config cannot describe a campaign; the message names the key.
        """
        user_sets = config.get("sets") or {}
        if not isinstance(user_sets, dict):
            raise ConfigError(f"sets: expected a mapping of set names, got {user_sets!r}")
        for set_name in user_sets:
            # every set is a whole, valid parameter set, used or not
            try:
                get_parameter_set(str(set_name), None, user_sets)
            except ValueError as exc:
                raise ConfigError(f"{_field_place(exc, set_name, user_sets, {}, False)}: "
                                  f"{exc}") from None
        seeds_default = list(config.get("seeds") or [])
        global_analysis = dict(config.get("analysis") or {})
        scan_default = list(global_analysis.pop("epsilon_scan", []) or [])
        campaign = config.get("campaign") or {}
        if not campaign:
            raise ConfigError("campaign: no entries; add at least one under 'campaign:'")
        entries = {}
        for name, spec in campaign.items():
            where = f"campaign.{name}"
            if "/" in str(name) or not str(name):
                raise ConfigError(f"{where}: entry names become directories; no '/' allowed")
            protocol = spec.get("protocol")
            if protocol not in PROTOCOLS:
                raise ConfigError(f"{where}.protocol: {protocol!r} is not one of {PROTOCOLS}")
            set_name = spec.get("set", name)
            overrides = dict(spec.get("overrides") or {})
            if spec.get("N") is not None:
                if "N" in overrides and overrides["N"] != spec["N"]:
                    raise ConfigError(
                        f"{where}.N: {spec['N']!r} disagrees with {where}.overrides.N: "
                        f"{overrides['N']!r}; give N in one place")
                overrides["N"] = spec["N"]
            try:
                ps = get_parameter_set(set_name, overrides, user_sets)
            except ValueError as exc:
                place = _field_place(exc, set_name, user_sets, spec.get("overrides") or {},
                                     spec.get("N") is not None, where)
                raise ConfigError(f"{place}: {exc}") from None
            dt_option = spec.get("dt", "table")
            if dt_option != "table":
                ps = _entry_dt(where, ps, dt_option, protocol, overrides)
            rates = [float(r) for r in (spec.get("rates") or [])]
            if protocol == "finite_rate":
                if not rates:
                    raise ConfigError(f"{where}.rates: a finite_rate entry needs shear rates")
                bad = [r for r in rates if not (r > 0 and math.isfinite(r))]
                if bad:
                    raise ConfigError(f"{where}.rates: shear rates must be > 0, got {bad}")
                for r in rates:
                    check_rate(r, f"{where}.rates")
                names = [format_rate(r) for r in rates]
                if len(set(names)) != len(rates):
                    twice = sorted({n for n in names if names.count(n) > 1})
                    raise ConfigError(f"{where}.rates: repeated rate in {rates} (folder "
                                      f"{', '.join('rate~' + n for n in twice)} twice)")
            else:
                if rates:
                    raise ConfigError(f"{where}.rates: a quasistatic entry takes no rates "
                                      f"(it uses the strain step frame_interval)")
                rates = [0.0]
            strain_max = float(spec.get("strain_max", 0.3))
            interval = spec.get("frame_interval")
            step = float(interval) if interval is not None else float(ps.delta_gamma)
            if not step > 0:
                raise ConfigError(f"{where}.frame_interval: must be > 0, got {interval}")
            if not strain_max >= step:
                raise ConfigError(
                    f"{where}.strain_max: {strain_max} is below the frame interval {step}; "
                    f"no frame would be written")
            seeds = [int(s) for s in (spec.get("seeds") or seeds_default)]
            if not seeds:
                raise ConfigError(f"{where}.seeds: no seeds (set 'seeds:' globally or here)")
            if len(set(seeds)) != len(seeds):
                raise ConfigError(f"{where}.seeds: repeated seed in {seeds}")
            analysis = dict(global_analysis)
            analysis.update(spec.get("analysis") or {})
            scan = spec.get("epsilon_scan")
            if scan is None:
                scan = scan_default if protocol == "quasistatic" else []
            pseudo = {key: analysis.pop(key) for key in PSEUDO_KEYS if key in analysis}
            analyses = _analysis_variants(where, ps.mu, analysis, scan, protocol)
            if protocol == "quasistatic" and ps.mu == 0:
                analyses += _pseudo_variants(where, analysis, pseudo)
            ranks = int(spec.get("ranks", 1))
            if ranks < 1:
                raise ConfigError(f"{where}.ranks: must be >= 1, got {ranks}")
            store_every = spec.get("store_every", 1)
            if not isinstance(store_every, int) or isinstance(store_every, bool) \
                    or store_every < 1:
                raise ConfigError(f"{where}.store_every: must be an integer >= 1, "
                                  f"got {store_every!r}")
            params = ps.to_dict()
            params.pop("name")  # the set is known by the entry's name (its directory)
            entries[str(name)] = Entry(
                name=str(name), set=str(set_name), protocol=protocol, rates=rates,
                seeds=seeds, strain_max=strain_max,
                frame_interval=float(interval) if interval is not None else None,
                parameters=params, analyses=analyses, ranks=ranks, store_every=store_every,
                dt_option=dt_option if isinstance(dt_option, str) else "value",
            )
        return cls(entries, config)

    # ------------------------------------------------------------------ queries
    def runs(self, entry: str | None = None) -> list[Run]:
        """Every (entry, protocol, rate, seed) run.

        Parameters
        ----------
        entry : str, optional
            Only this entry's runs.

        Returns
        -------
        list of Run
            In config order, rates before seeds.
        """
        out = []
        for e in self.entries.values():
            if entry is not None and e.name != entry:
                continue
            for rate in e.rates:
                for seed in e.seeds:
                    out.append(Run(e.name, e.protocol, rate, seed))
        return out

    def entry(self, name: str) -> Entry:
        """The entry ``name``.

        Parameters
        ----------
        name : str
            Entry name (a key of the config's ``campaign``).

        Returns
        -------
        Entry
            The entry.

        Raises
        ------
        KeyError
            If there is no such entry.
        """
        return self.entries[name]

    def rate_value(self, entry: str, rate_str: str) -> float:
        """The rate of an entry whose path form is ``rate_str``.

        Parameters
        ----------
        entry : str
            Entry name.
        rate_str : str
            The rate as in a path (``1e-04``, ``0``).

        Returns
        -------
        float
            The rate (1/τ).

        Raises
        ------
        KeyError
            If the entry has no such rate.
        """
        for r in self.entries[entry].rates:
            if format_rate(r) == rate_str:
                return r
        raise KeyError(f"campaign.{entry}: no rate {rate_str}")

    def analysis(self, entry: str, akey: str) -> AnalysisSettings:
        """The analysis variant of an entry whose key is ``akey``.

        Parameters
        ----------
        entry : str
            Entry name.
        akey : str
            The variant's key (its directory name).

        Returns
        -------
        AnalysisSettings
            The variant.

        Raises
        ------
        KeyError
            If the entry has no such variant.
        """
        for a in self.entries[entry].analyses:
            if a.key == akey:
                return a
        raise KeyError(f"campaign.{entry}: no analysis variant {akey}")

    def storage_args(self, entry: str) -> str:
        """``jamflow simulate`` options of an entry's frame storage (thinning and the analysis
        variants whose rows thinned frames keep).

        Parameters
        ----------
        entry : str
            Entry name.

        Returns
        -------
        str
            The options, empty when every frame is stored.
        """
        e = self.entries[entry]
        if e.store_every == 1:
            return ""
        return f"--store-every {e.store_every}" + "".join(
            f" --row-analysis '{a.cli_args()}'" for a in e.analyses)

    def parameters_json(self, entry: str) -> str:
        """``results/{entry}/parameters.json``: the entry's resolved parameter set, readable
        by ``jamflow simulate --sets-file`` (as ``{entry: {field: value}}``).

        Parameters
        ----------
        entry : str
            Entry name.

        Returns
        -------
        str
            The JSON text.
        """
        return json.dumps({entry: self.entries[entry].parameters}, indent=1, sort_keys=True)

    def run_files(self) -> list[str]:
        return [r.run_file for r in self.runs()]

    def frame_tables(self) -> list[str]:
        return [f"{r.dir}/{a.key}/frames.csv"
                for r in self.runs() for a in self.entries[r.entry].analyses]

    def primary_frame_tables(self) -> list[str]:
        """The first (default) analysis variant of every run."""
        return [f"{r.dir}/{self.entries[r.entry].analyses[0].key}/frames.csv"
                for r in self.runs()]

    def diagnostics(self) -> list[str]:
        return [f"{r.dir}/{self.entries[r.entry].analyses[0].key}/diagnostics.png"
                for r in self.runs()]


def _field_place(exc: ValueError, set_name, user_sets: dict, overrides: dict,
                 entry_n: bool, where: str | None = None) -> str:
    """The config key a parameter-set error is about: ``campaign.E.overrides.phi``,
    ``campaign.E.N``, ``sets.X.phi`` (the set, or the base set it inherits from, that gave
    the field), or ``campaign.E.set`` when the error names no field."""
    named_set = re.match(r"extra set '([^']+)'", str(exc))
    m = re.search(r"field '(\w+)'", str(exc))
    if named_set and not m:
        return f"sets.{named_set.group(1)}"
    if m:
        name = m.group(1)
        if where is not None and name in overrides:
            return f"{where}.overrides.{name}"
        if where is not None and name == "N" and entry_n:
            return f"{where}.N"
        current = str(set_name)
        for _ in range(len(user_sets) + 1):
            spec = user_sets.get(current)
            if not isinstance(spec, dict):
                break
            if name in spec:
                return f"sets.{current}.{name}"
            current = spec.get("base")
    return f"{where}.set" if where is not None else f"sets.{set_name}"


def _entry_dt(where: str, ps, option, protocol: str, overrides: dict):
    """The parameter set of an entry with ``dt: converged`` or ``dt: <number>``."""
    if "dt" in overrides:
        raise ConfigError(f"{where}.dt: give dt either here or in overrides, not both")
    if option == "converged":
        if protocol != "finite_rate":
            raise ConfigError(f"{where}.dt: 'converged' is a finite-rate time step (the study "
                              "sheared at finite rates); quasi-static entries keep the set's")
        try:
            value = converged_dt(ps)
        except ValueError as exc:
            raise ConfigError(f"{where}.{exc}") from None
    elif isinstance(option, int | float) and not isinstance(option, bool) and option > 0:
        value = float(option)
    else:
        raise ConfigError(f"{where}.dt: {option!r} is not 'table', 'converged' or a positive "
                          "number")
    try:
        return dataclasses.replace(ps, dt=value).validate()
    except ValueError as exc:
        raise ConfigError(f"{where}.dt: {exc}") from None


def _analysis_variants(where: str, mu: float, analysis: dict, scan, protocol: str
                       ) -> list[AnalysisSettings]:
    unknown = sorted(set(analysis) - set(ANALYSIS_KEYS))
    if unknown:
        raise ConfigError(f"{where}.analysis: unknown key(s) {unknown}; allowed: {ANALYSIS_KEYS}")
    for name, value in analysis.items():
        check = OPTION[name].check if name in OPTION else None
        if check is not None and value is not None:
            try:
                check(value)
            except ValueError as exc:
                raise ConfigError(f"{where}.analysis.{name}: {exc}") from None
    # the settings of AnalysisParams given by the config; those left out keep its defaults
    given = {o.name: analysis[o.name] for o in FRAME_OPTIONS if analysis.get(o.name) is not None}
    given["rattler_rule"] = given.get("rattler_rule") or default_rattler_rule(protocol)
    others = {o.name: analysis.get(o.name) for o in CAMPAIGN_OPTIONS
              if not o.frame and o.name not in PSEUDO_KEYS}
    variants = []
    epsilons = [analysis.get("epsilon")] + [float(e) for e in scan]
    for eps in epsilons:
        try:
            ap = AnalysisParams(mu=mu, **{**given, "epsilon": eps})
        except ValueError as exc:
            raise ConfigError(f"{where}.analysis: {exc}") from None
        values = {o.name: getattr(ap, o.name) for o in FRAME_OPTIONS}
        values["epsilon"] = ap.resolved_epsilon
        values["k"], values["l"] = ap.kl
        s = AnalysisSettings(**values, **others)
        if s not in variants:
            variants.append(s)
    return variants


def _pseudo_variants(where: str, analysis: dict, pseudo: dict) -> list[AnalysisSettings]:
    """The pseudo-frictional analyses (SI Fig. 6c-d) of a quasi-static frictionless entry: one
    per friction of ``pseudo_frictional`` and contact gap (``contact_gap`` then
    ``contact_gap_scan``), with the force solution ``pseudo_rule``."""

    mus = pseudo.get("pseudo_frictional", [math.inf, 1.0])
    scan = pseudo.get("contact_gap_scan", []) or []
    for key, value in (("pseudo_frictional", mus), ("contact_gap_scan", scan)):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}.analysis.{key}: a list, got {value!r}")
    try:
        gaps = [parse_contact_gap(pseudo.get("contact_gap", DEFAULT_CONTACT_GAP))]
        gaps += [parse_contact_gap(g) for g in scan]
    except ValueError as exc:
        raise ConfigError(f"{where}.analysis.contact_gap: {exc}") from None
    try:
        rule = check_pseudo_rule(pseudo.get("pseudo_rule") or DEFAULT_PSEUDO_RULE)
    except ValueError as exc:
        raise ConfigError(f"{where}.analysis.pseudo_rule: {exc}") from None
    variants = []
    for value in mus:
        try:
            mu = parse_pseudo_mu(value)
            # the pseudo-frictional graph is frictional: (3, 2) unless (k, l) is given
            ap = AnalysisParams(mu=1.0, contacts=str(analysis.get("contacts", "geometric")),
                                k=analysis.get("k"), l=analysis.get("l"))
        except ValueError as exc:
            raise ConfigError(f"{where}.analysis.pseudo_frictional: {exc}") from None
        k, l = ap.kl
        for gap in gaps:
            if gap is not None and ap.contacts != "geometric":
                raise ConfigError(f"{where}.analysis.contact_gap: contacts by gap replace the "
                                  f"contact list; set contact_gap: null to use contacts: "
                                  f"{ap.contacts}")
            s = AnalysisSettings(epsilon=PSEUDO_EPSILON, weak_as_sliding=False,
                                 contacts=ap.contacts, k=k, l=l, pseudo_mu=mu,
                                 contact_gap=gap, pseudo_rule=rule)
            if s not in variants:
                variants.append(s)
    return variants
