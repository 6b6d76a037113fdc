"""Reads a hexaflex bulk-data file with pyNastran and assembles, from its cards alone, the 12x12
stiffness (and damping, and the struts' mass) between the two GRIDs and the platform's 6x6 mass at
its GRID.

Usage: python3 nastran_check.py FILE.bdf

Prints one JSON object: the GRID positions, the assembled matrices in the DOF order
[platform GRID 1..6, base GRID 1..6], the card counts, and every warning or error pyNastran
logged or raised while reading (the Rust test requires none). The assembly follows the MSC
Nastran Quick Reference Guide, not hexaflex:

* DMIG: pyNastran's own get_matrix (symmetric IFO 6 expanded by pyNastran);
* GENEL (stiffness form): [[K, -K S], [-S^T K, S^T K S]], K from its lower triangle by
  columns, S by rows;
* CBUSH: diag(K1..K6) in the element system CID, at the offset point GA + S (OCID system),
  rigidly attached to GA and GB;
* CONM2: M = [[m I, -m [X]x], [m [X]x, J - m [X]x [X]x]] at the GRID, X the offset, J the
  inertia matrix [[I11, -I21, -I31], [-I21, I22, -I32], [-I31, -I32, I33]] in system CID.
"""

import json
import sys
import warnings

import numpy as np

warnings.simplefilter("error")

from cpylog import SimpleLogger  # noqa: E402
from pyNastran.bdf.bdf import BDF  # noqa: E402

messages = []


def record(typ, filename, lineno, msg):
    if typ.upper() in ("WARNING", "ERROR", "CRITICAL"):
        messages.append(f"{typ}: {msg}")


def skew(r):
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def transport(r):
    """Twist at a point p to the twist of the same body at p + r."""
    t = np.eye(6)
    t[0:3, 3:6] = -skew(r)
    return t


def main():
    path = sys.argv[1]
    model = BDF(log=SimpleLogger(level="debug", log_func=record))
    try:
        model.read_bdf(path, punch=True, xref=True)
    except Exception as e:  # noqa: BLE001 - reported to the Rust test
        print(json.dumps({"messages": messages + [f"exception: {e!r}"]}))
        return
    grids = sorted(model.nodes)
    gp, gb = grids[0], grids[1]
    dofs = [(gp, c) for c in range(1, 7)] + [(gb, c) for c in range(1, 7)]
    index = {d: i for i, d in enumerate(dofs)}
    pos = {g: model.nodes[g].get_position() for g in grids}
    out = {
        "grids": {str(g): pos[g].tolist() for g in grids},
        "grid_cp_cd": {str(g): [model.nodes[g].cp, model.nodes[g].cd] for g in grids},
        "cards": dict(model.card_count),
    }

    def dmig_matrix(name):
        matrix, rows, cols = model.dmig[name].get_matrix(is_sparse=False, apply_symmetry=True)
        full = np.zeros((12, 12))
        for i, gi in rows.items():
            for j, gj in cols.items():
                full[index[tuple(gi)], index[tuple(gj)]] = matrix[i, j]
        return full

    for name in model.dmig:
        kind = {"K": "stiffness", "B": "damping", "M": "strut_mass"}[name[0]]
        out[kind] = dmig_matrix(name).tolist()
        out[kind + "_name"] = name

    for eid, e in model.elements.items():
        if e.type == "GENEL":
            ul = [tuple(x) for x in e.ul.tolist()]
            ud = [tuple(x) for x in e.ud.tolist()]
            k = np.zeros((6, 6))
            values = iter(e.k.tolist())
            for j in range(6):
                for i in range(j, 6):
                    k[i, j] = k[j, i] = next(values)
            s = np.array(e.s).reshape(6, 6)
            block = np.block([[k, -k @ s], [-s.T @ k, s.T @ k @ s]])
            order = [index[d] for d in ul + ud]
            full = np.zeros((12, 12))
            full[np.ix_(order, order)] = block
            out["stiffness"] = full.tolist()
        elif e.type == "CBUSH":
            prop = model.properties[e.pid]
            kd = np.diag(prop.Ki)
            axes = model.coords[e.cid].beta().T  # columns: the element axes in basic
            r6 = np.block([[axes, np.zeros((3, 3))], [np.zeros((3, 3)), axes]])
            kb = r6 @ kd @ r6.T
            ga, gb = e.Ga(), e.Gb()
            xa, xb = pos[ga], pos[gb]
            offset = model.coords[e.ocid].beta().T @ np.array(e.si)
            c = xa + offset
            # Each GRID's twist (in basic axes: the GRIDs' CD is the identity-placed hexapod
            # frame) seen at the bushing point c.
            g = np.zeros((12, 12))
            g[0:6, 0:6] = transport(c - xa)
            g[6:12, 6:12] = transport(c - xb)
            link = np.block([[kb, -kb], [-kb, kb]])
            order = [index[(ga, i)] for i in range(1, 7)] + [index[(gb, i)] for i in range(1, 7)]
            full = np.zeros((12, 12))
            full[np.ix_(order, order)] = g.T @ link @ g
            out["stiffness"] = full.tolist()
            out["cbush_offset"] = offset.tolist()

    masses = {}
    for eid, m in model.masses.items():
        assert m.type == "CONM2", m.type
        beta = model.coords[m.Cid()].beta().T
        i11, i21, i22, i31, i32, i33 = m.I
        j = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
        j = beta @ j @ beta.T
        x = beta @ np.array(m.X)
        mass = m.mass
        mm = np.zeros((6, 6))
        mm[0:3, 0:3] = mass * np.eye(3)
        mm[0:3, 3:6] = -mass * skew(x)
        mm[3:6, 0:3] = mass * skew(x)
        mm[3:6, 3:6] = j - mass * skew(x) @ skew(x)
        masses[str(m.nid)] = mm.tolist()
    out["mass"] = masses
    out["messages"] = messages
    print(json.dumps(out))


main()
