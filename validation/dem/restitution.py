"""Head-on restitution check of the contact models used by ``run_case.py``.

Usage::

    python validation/dem/restitution.py [--out validation/dem/data/restitution.json]

Two-body collisions without gravity, at the reference stiffness and time step of
``cases.py``: flow sphere on flow sphere (each at 0.5 (g d)^1/2 towards the other), and a
flow sphere moving at 1 (g d)^1/2 straight onto (a) a frozen base sphere (``fix freeze``,
pair ``granular``), (a') a frozen wall sphere of diameter 2 d (the lattice wall), (b) the top of a rod (``fix wall/gran/region``, cylinder of diameter
2 d), (c) a flat plane (``fix wall/gran``). The restitution coefficient is the ratio of
the normal relative speeds after and before; the contact time is the time with overlap.

``damping coeff_restitution`` turns the asked e into a damping coefficient through the
effective mass m_eff of the pair. Between two free flow spheres m_eff = m/2. Against a
frozen sphere LAMMPS uses m_eff = m (the moving sphere's mass) when the partner is in a
``fix freeze`` group, and against fix wall/gran walls also m_eff = m. The check reports
the e that would result if the reduced mass m/2 were used against an immovable partner
(it would be e**(1/sqrt 2) for small damping): the measured value tells which is in force.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import DT_REF, KN_REF  # noqa: E402
from run_case import contact_model, import_lammps  # noqa: E402

HERE = Path(__file__).resolve().parent


def collide(lammps, kind: str, e: float, kn: float = KN_REF, dt: float = DT_REF,
            v0: float = 1.0, phase: float = 0.0) -> dict:
    """Run one head-on collision and return the measured restitution.

    ``phase`` (0..1) shifts the first touch within a time step: the contact's onset is
    a force discontinuity (the damping term), so e depends slightly on it."""
    gap = 0.1 + phase * v0 * dt
    lmp = lammps.lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    model = contact_model(kn, 2.0 / 7.0 * kn, e, 0.0)
    rho = 6.0 / math.pi
    cmds = ["units lj", "atom_style sphere", "boundary p p f", "newton off",
            "comm_modify vel yes", "region box block -10 10 -10 10 -10 10",
            "create_box 2 box", "pair_style granular", f"pair_coeff * * {model}",
            "neighbor 0.3 bin", "neigh_modify delay 0 every 1 check yes exclude type 2 2"]
    if kind == "flow-flow":
        cmds += [f"create_atoms 1 single 0 0 {0.5 + gap / 2} units box",
                 f"create_atoms 1 single 0 0 {-0.5 - gap / 2} units box",
                 "set type 1 diameter 1.0", f"set type 1 density {rho}",
                 "group mov type 1", "velocity mov set 0 0 0 units box",
                 "group top id 1", "group bot id 2",
                 f"velocity top set 0 0 {-v0 / 2} units box",
                 f"velocity bot set 0 0 {v0 / 2} units box"]
    else:
        top = {"flow-frozen-sphere": 1.0, "flow-lattice-sphere": 1.5, "flow-rod": 1.5,
               "flow-flat": 0.5}[kind] + gap
        cmds += [f"create_atoms 1 single 0 0 {top} units box", "set type 1 diameter 1.0",
                 f"set type 1 density {rho}", "group mov type 1",
                 f"velocity mov set 0 0 {-v0} units box"]
        if kind == "flow-frozen-sphere":
            cmds += ["create_atoms 2 single 0 0 0 units box", "set type 2 diameter 1.0",
                     f"set type 2 density {rho}", "group base type 2",
                     "fix frz base freeze"]
        elif kind == "flow-lattice-sphere":        # the sigma = 2 d wall spheres of the lattice wall
            cmds += ["create_atoms 2 single 0 0 0 units box", "set type 2 diameter 2.0",
                     f"set type 2 density {rho}", "group base type 2",
                     "fix frz base freeze"]
        elif kind == "flow-rod":
            cmds += ["region rod cylinder y 0 0 1.0 INF INF side out",
                     f"fix wall mov wall/gran/region granular {model} region rod"]
        elif kind == "flow-flat":
            cmds += [f"fix wall mov wall/gran granular {model} zplane 0.0 NULL"]
    cmds += ["fix integ mov nve/sphere", f"timestep {dt}"]
    for c in cmds:
        lmp.command(c)
    nsteps = int(round((gap + 0.1) / v0 / dt)) + 200
    lmp.command(f"run {nsteps} post no")
    ids = np.array(lmp.numpy.extract_atom("id"))
    vz = np.array(lmp.numpy.extract_atom("v")[:, 2])[np.argsort(ids)]
    lmp.close()
    if kind == "flow-flow":
        before, after = -v0, vz[0] - vz[1]  # atom 1 above atom 2
    else:
        before, after = -v0, vz[0]
    return dict(kind=kind, asked_e=e, measured_e=float(abs(after / before)), kn=kn, dt=dt,
                v_impact=v0)


def contact_time(e: float, m_eff: float, kn: float = KN_REF) -> float:
    """Duration of a damped Hookean contact: pi / sqrt(kn/m_eff - (eta/2 m_eff)^2)."""
    ln = math.log(e)
    zeta = -ln / math.sqrt(math.pi ** 2 + ln ** 2)
    w0 = math.sqrt(kn / m_eff)
    return math.pi / (w0 * math.sqrt(1 - zeta ** 2))


def e_if_reduced_mass(e: float) -> float:
    """Restitution against an immovable partner if the damping were set with m_eff = m/2
    while the dynamics has m_eff = m (damping ratio smaller by sqrt 2)."""
    ln = math.log(e)
    zeta = -ln / math.sqrt(math.pi ** 2 + ln ** 2) / math.sqrt(2.0)
    return math.exp(-math.pi * zeta / math.sqrt(1 - zeta ** 2))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=Path, default=HERE / "data" / "restitution.json")
    args = p.parse_args(argv)
    lammps = import_lammps()
    rows = []
    for kind, e in [("flow-flow", 0.8), ("flow-flow", 0.85), ("flow-flow", 0.9),
                    ("flow-rod", 0.95), ("flow-flat", 0.85), ("flow-flat", 0.95),
                    ("flow-frozen-sphere", 0.9), ("flow-lattice-sphere", 0.95)]:
        m_eff = 0.5 if kind == "flow-flow" else 1.0
        runs = [collide(lammps, kind, e, v0=v0, phase=ph)
                for v0 in (0.3, 1.0, 3.0) for ph in np.arange(8) / 8]
        es = np.array([r["measured_e"] for r in runs])
        r = dict(kind=kind, asked_e=e, measured_e_mean=float(es.mean()),
                 measured_e_min=float(es.min()), measured_e_max=float(es.max()),
                 n_collisions=len(runs), impact_speeds=[0.3, 1.0, 3.0], phases=8,
                 kn=KN_REF, dt=DT_REF, m_eff=m_eff, contact_time=contact_time(e, m_eff))
        r["steps_per_contact"] = r["contact_time"] / DT_REF
        if kind != "flow-flow":
            r["e_if_reduced_mass_used"] = e_if_reduced_mass(e)
        rows.append(r)
        print(f"{kind:20s} asked {e:.3f} measured {es.mean():.4f} [{es.min():.4f}, "
              f"{es.max():.4f}] t_c {r['contact_time']:.3e} steps/contact "
              f"{r['steps_per_contact']:.1f}")
    res = dict(description="head-on restitution check (restitution.py)", units=
               "m = 1 flow sphere, d = 1, g = 1; kn in m g/d; times in (d/g)^1/2",
               flow_sphere_mass=1.0, flow_sphere_density=6.0 / math.pi,
               effective_mass=dict(flow_flow=0.5, flow_wall=1.0,
                                   note="against fix freeze atoms and fix wall/gran walls "
                                        "LAMMPS uses the moving sphere's mass"),
               collisions=rows,
               lammps_version="LAMMPS 22 Jul 2025 - Update 4",
               command="python validation/dem/restitution.py")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
