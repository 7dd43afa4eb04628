"""Small hand-made LAMMPS systems built from jamflow's own templates (for the physics tests)."""

from __future__ import annotations

from pathlib import Path

from jamflow.io.dumps import build_frame, read_dump
from jamflow.params import ParameterSet, get_parameter_set
from jamflow.simulate import damping_blocks, frame_dumps, model_block, run_lammps


def params(**over) -> ParameterSet:
    """Set II with small-test overrides (validated)."""
    return get_parameter_set("II", overrides=over)


def particles_input(ps: ParameterSet, atoms: list[dict], L: float = 10.0) -> str:
    """Box of side L with the given atoms (keys: type, x, y, vx, vy, omega), model of ``ps``.

    Global translational damping is absolute (fix viscous), as in a box at rest.
    """
    text = system_input(ps, atoms, L) + model_block(ps, thermo_every=100000)
    trans, _ = damping_blocks(ps, affine=False)
    return text + "\nvariable gdot equal 0.0\n" + trans + "\nunfix e2d\nfix e2d all enforce2d\n"


def system_input(ps: ParameterSet, atoms: list[dict], L: float = 10.0) -> str:
    """The box of side L (triclinic, untilted) and the atoms, without a model."""
    lines = [
        "units lj", "dimension 2", "atom_style sphere", "boundary p p p", "comm_modify vel yes",
        f"region box prism 0 {L} 0 {L} -0.5 0.5 0 0 0", "create_box 2 box",
    ]
    for a in atoms:
        lines.append(f"create_atoms {a['type']} single {a['x']!r} {a['y']!r} 0.0")
    lines += [
        f"set type 1 diameter {ps.d_small!r}", f"set type 2 diameter {ps.d_large!r}",
        f"set group all density/disc {ps.rho!r}",
    ]
    for n, a in enumerate(atoms, start=1):
        lines.append(
            f"set atom {n} vx {a.get('vx', 0.0)!r} vy {a.get('vy', 0.0)!r} "
            f"omega 0.0 0.0 {a.get('omega', 0.0)!r}"
        )
    return "\n".join(lines) + "\n"


def dump_and_run(steps: int) -> str:
    """Dump the frame at the last of ``steps`` MD steps (dumped during the run)."""
    return (
        "variable fskip equal step<$(step+" + str(steps) + ")\n"
        + frame_dumps(1, "*") + f"\nrun {steps}\nundump fa\nundump fc\n"
    )


def run_and_load(tmp_path: Path, text: str, strain: float = 0.0, rho: float = 1.0):
    """Run the input in tmp_path and return the frame of the newest dump pair."""
    (tmp_path / "frames").mkdir(exist_ok=True)
    run_lammps(text, "test.in", tmp_path, label=f"test {tmp_path.name}")
    atom_files = sorted((tmp_path / "frames").glob("atoms.*.dump"),
                        key=lambda p: int(p.name.split(".")[1]))
    last = atom_files[-1]
    atoms = next(read_dump(last))
    contacts = next(read_dump(last.with_name(last.name.replace("atoms", "contacts"))))
    return build_frame(atoms, contacts, 0, strain, rho=rho)
