#!/usr/bin/env python3
"""A model, not a measurement: how the robust time-domain pareto search of the MPI issue (100
candidates x 200 generations x 2 000 occupants x 60 s at 1 kHz) would scale on nodes of 64 cores,
from per-item costs measured on the 2-core host here (benches/compare_mpi.sh and `seatopt run`;
the README's "MPI: scaling model" names each figure's run).

Per generation, as seatopt's MPI pareto hands it out (src/exec/pareto.rs):
  - every candidate's occupants are cut into about clamp(ceil(16 R / C), 1, N) pieces (16 per
    rank), each of whole rounds of a node's 64 threads;
  - a piece of N/k occupants runs on one rank's 64 threads: ceil(N / k / 64) occupant times;
  - the C k pieces go out in order, each to the first rank that is free (rank 0 evaluates pieces
    too): the generation's evaluation ends when the last rank is done;
  - rank 0's serial part: NSGA-II with its hypervolumes, the messages, the bytes in through its
    network link, and the rows of every candidate decoded and folded in order (candidates in
    parallel on its 64 threads: ceil(C / 64) candidates of N rows each).
Efficiency = (C N t_occ / (64 R)) / (evaluation + serial part).

Usage: python3 benches/mpi_scaling_model.py [--t-occ-s 0.010] [--row-fold-s ...] ...
"""

import argparse
import heapq
import math


def generation_seconds(r, a, pieces_per_rank):
    c, n, cores = a.candidates, a.occupants, a.cores_per_node
    wanted = min(max(math.ceil(pieces_per_rank * r / c), 1), n) if pieces_per_rank else 1
    # Pieces of whole rounds of a node's threads, as src/exec/pareto.rs cuts them.
    piece_occupants = math.ceil(math.ceil(n / wanted) / cores) * cores if pieces_per_rank else n
    k = math.ceil(n / piece_occupants)
    sizes = [min(piece_occupants, n - j * piece_occupants) for j in range(k)] * c
    # The pieces in order, each to the first rank that is free (as rank 0 hands them out).
    free = [0.0] * r
    heapq.heapify(free)
    for size in sizes:
        t = heapq.heappop(free)
        heapq.heappush(free, t + math.ceil(size / cores) * a.t_occ_s)
    evaluation = max(free)
    messages = 2 * c * k if r > 1 else 0
    bytes_in = c * n * a.row_bytes if r > 1 else 0
    serial = (
        a.nsga_s
        + messages * a.message_s
        + bytes_in / a.link_bytes_per_s
        + math.ceil(c / cores) * n * a.row_fold_s
    )
    ideal = c * n * a.t_occ_s / (cores * r)
    return evaluation, serial, ideal, k


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--candidates", type=int, default=100)
    p.add_argument("--generations", type=int, default=200)
    p.add_argument("--occupants", type=int, default=2000)
    p.add_argument("--cores-per-node", type=int, default=64)
    p.add_argument("--t-occ-s", type=float, default=0.010, help="one occupant, 60 s at 1 kHz, one core")
    p.add_argument("--nsga-s", type=float, default=0.008, help="NSGA-II + hypervolumes per generation")
    p.add_argument("--message-s", type=float, default=20e-6, help="rank 0's time per message")
    p.add_argument("--row-bytes", type=float, default=330.0, help="bytes of one occupant's row")
    p.add_argument("--row-fold-s", type=float, default=2e-6, help="decode + fold one row on rank 0")
    p.add_argument("--link-bytes-per-s", type=float, default=10e9, help="rank 0's network link")
    p.add_argument("--nodes", type=int, nargs="*", default=[1, 16, 64, 256, 1024])
    a = p.parse_args()
    print(
        f"{a.candidates} candidates x {a.generations} generations x {a.occupants} occupants, "
        f"{a.cores_per_node} cores per node; t_occ {a.t_occ_s * 1e3:.2f} ms, NSGA-II {a.nsga_s * 1e3:.1f} ms, "
        f"{a.message_s * 1e6:.0f} us per message, {a.row_bytes:.0f} B and {a.row_fold_s * 1e6:.1f} us per row, "
        f"link {a.link_bytes_per_s / 1e9:.2f} GB/s"
    )
    print(
        f"{'nodes':>6} {'pieces/cand':>11} {'eval s/gen':>10} {'serial s/gen':>12} {'search h':>9} "
        f"{'efficiency':>10} {'candidates only':>16}"
    )
    for r in a.nodes:
        ev, se, ideal, k = generation_seconds(r, a, 16)
        ev0, se0, _, _ = generation_seconds(r, a, 0)
        hours = (ev + se) * a.generations / 3600
        print(
            f"{r:>6} {k:>11} {ev:>10.3f} {se:>12.4f} {hours:>9.3f} {ideal / (ev + se):>10.1%} "
            f"{ideal / (ev0 + se0):>16.1%}"
        )
    # Where the serial part reaches the evaluation's time.
    r = 1
    while r < 1 << 20:
        ev, se, _, _ = generation_seconds(r, a, 16)
        if se >= ev:
            print(f"the serial part of a generation reaches its evaluation at about {r} nodes")
            break
        r *= 2


if __name__ == "__main__":
    main()
