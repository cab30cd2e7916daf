#!/usr/bin/env python3
"""Compares two berth_cross_trajectory outputs (x86-64 and aarch64), record by record.

    compare_trajectories.py REFERENCE OTHER

The simulator ("sim") must be bit-identical: berth_simlib is built with -ffp-contract=off and uses
only scalar double arithmetic and glibc's libm, which give the same bits on both architectures.
berth_core's thrust allocation is compiled with GCC's default FMA contraction, which fuses
different products on the two architectures: last-bit differences. The MPPI records are deterministic per architecture but not across: Eigen's float packet maths
differs between AVX-512 and NEON (with EIGEN_FAST_MATH, Eigen's default, AVX-512 takes sqrt from
rsqrt14 plus one Newton step, NEON exactly; log/sin/cos differ in the last bits too), so the
noise, and everything after it, agree to the tolerances below. Exit status 1 on any violation.
"""
import sys

# kind: (absolute tolerance, what it bounds). None: bit-identical (the printed text).
TOLERANCES = {
    "sim": (None, "simulator state, odometry, clearance, scan sum and scan hash"),
    "alloc": (1e-12, "berth_core thrust allocation (N, N m; FMA contraction differs, see the .cpp)"),
    "noise": (1e-5, "standard normals (values of order 1; float, a few ulp)"),
    "mppi1": (1e-4, "first-cycle thrusts (N) and best cost"),
    "loop": (1e-4, "closed-loop pose every 0.1 s over 5 s (m, rad)"),
}


def read(path):
    records = {}
    with open(path) as f:
        for line in f:
            kind, index, *values = line.split()
            records[(kind, int(index))] = values
    return records


def main():
    ref, other = read(sys.argv[1]), read(sys.argv[2])
    ok = True
    if ref.keys() != other.keys():
        print(f"record sets differ: {sorted(ref.keys() ^ other.keys())[:5]}")
        return 1
    for kind, (tol, what) in TOLERANCES.items():
        keys = sorted(k for k in ref if k[0] == kind)
        if not keys:
            print(f"{kind}: no records")
            ok = False
            continue
        identical = sum(ref[k] == other[k] for k in keys)
        worst, where = 0.0, None
        for k in keys:
            for a, b in zip(ref[k], other[k]):
                if a != b:
                    try:
                        d = abs(float(a) - float(b))
                    except ValueError:  # a hash: no distance
                        d = float("inf")
                    if d > worst:
                        worst, where = d, k
        if tol is None:
            passed = identical == len(keys)
            bound = "bit-identical"
        else:
            passed = worst <= tol
            bound = f"|diff| <= {tol:g}"
        ok &= passed
        print(f"{kind:6s} {len(keys):4d} records, {identical:4d} bit-identical, max |diff| {worst:.3g}"
              f"{f' (record {where[1]})' if where else ''}; required {bound}: {'ok' if passed else 'FAILED'}"
              f"  [{what}]")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
