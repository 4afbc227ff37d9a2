"""Each stabilisation's steady carotid profiles at sections A and B against a reference run.

usage: python3 docs/analysis/stabilisation_errors.py OUT REFERENCE_PROFILE [PROFILE]
OUT is a case folder holding <profile>/steady-{none,upwind,supg}/extract/profiles.parquet
(the simulations of docs/stabilisation.md's case); the reference is REFERENCE_PROFILE's
steady-none run. Prints, per run and section, max |u - u_ref| over both lines' points inside
both meshes, as a percentage of the reference's peak axial velocity at that section.
"""
import sys
import pyarrow.parquet as pq


def profiles(path):
    t = pq.read_table(path).to_pydict()
    out = {}
    for sec, line, s, u, inside in zip(t["section"], t["line"], t["s"], t["axial_velocity"], t["inside"]):
        if inside:
            out[(sec, line, round(s, 12))] = u
    return out


def main():
    out, ref_profile = sys.argv[1], sys.argv[2]
    profiles_run = sys.argv[3:] or ["coarse", ref_profile]
    ref = profiles(f"{out}/{ref_profile}/steady-none/extract/profiles.parquet")
    for prof in profiles_run:
        for stab in ["none", "upwind", "supg"]:
            try:
                run = profiles(f"{out}/{prof}/steady-{stab}/extract/profiles.parquet")
            except FileNotFoundError:
                continue
            cells = []
            for sec in ["A", "B"]:
                keys = [k for k in ref if k[0] == sec and k in run]
                peak = max(abs(ref[k]) for k in keys)
                err = max(abs(run[k] - ref[k]) for k in keys)
                cells.append(f"{sec}: {100 * err / peak:.2f}% of {peak:.4f} m/s ({len(keys)} points)")
            print(f"{prof:7s} {stab:7s} " + "; ".join(cells))


main()
