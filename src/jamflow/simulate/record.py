"""What a run file records about its run: the attributes it starts with, and every LAMMPS input
that continued it."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from jamflow import __version__
from jamflow.io.runfile import RunWriter
from jamflow.params import ParameterSet
from jamflow.simulate.inputs import preparation_info
from jamflow.simulate.plan import Plan


def run_attrs(ps: ParameterSet, seed: int, plan: Plan, workdir: Path, **extra: Any
              ) -> dict[str, Any]:
    """The attributes a new run file starts with; ``extra`` adds or replaces entries."""
    attrs = {
        "params": ps.to_dict(),
        "set_name": ps.name,
        "protocol": plan.protocol,
        "rate": plan.rate,
        "seed": seed,
        "strain_max": plan.strain_max,
        "frame_interval": plan.frame_strain,
        "frame_steps": plan.frame_steps,
        "n_frames_target": plan.n_frames,
        "damping": ps.damping,
        "eta_mass_scaled": ps.eta_mass_scaled,
        "preparation": preparation_info(ps),
        "jamflow_version": __version__,
        "lammps_version": "unknown",
        "lammps_input": "",
        "lammps_resume_inputs": [],
        "workdir": str(workdir),
    }
    attrs.update(extra)
    attrs.update(damping_attrs(attrs.get("lammps_input") or ""))
    return attrs


_FALLBACK = re.compile(r"^# atom-style variables: fix damp/affine is not available \((.*)\)$",
                       re.MULTILINE)


def damping_attrs(text: str) -> dict[str, str]:
    """How a LAMMPS input damps (``damping_implementation``: ``plugin`` (fix damp/affine),
    ``variables`` (atom-style, the fallback) or ``native`` (fix viscous alone: absolute
    damping, or no shear)) and, for the fallback, why (``damping_fallback``, "" otherwise)."""
    if re.search(r"^fix\s+\S+\s+\S+\s+damp/affine", text, re.MULTILINE):
        impl = "plugin"
    elif "v_dampx" in text or "v_wdamp" in text:
        impl = "variables"
    else:
        impl = "native"
    m = _FALLBACK.search(text)
    return {"damping_implementation": impl, "damping_fallback": m.group(1) if m else ""}


def record_continuation(writer: RunWriter, text: str) -> None:
    """Keep a LAMMPS input that continues the run (a resume, or frame 0 from a packing), and
    how it damps (:func:`damping_attrs`: a resume may differ from the start)."""
    inputs = json.loads(writer.h5.attrs.get("lammps_resume_inputs", "[]"))
    writer.set_attrs(lammps_resume_inputs=inputs + [text], status="running",
                     **damping_attrs(text))
