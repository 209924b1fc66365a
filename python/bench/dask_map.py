"""The Dask layer's figures (README): a 256 x 256 error-at-arrival map of the
Simulation I preset on a LocalCluster of 2 single-threaded worker processes
against one process, for several tile sizes, and the cost of the Dask layer
per tile (a graph of as many tasks that do nothing, with the same arguments).

    python python/bench/dask_map.py [--cells 256x256] [--repeat 3]
"""

import argparse
import os
import platform
import time

import numpy as np

import clpt
import clpt.dask as cd

EXTENT = (-30000.0, 10000.0, -12000.0, 28000.0)


def _noop(*args):
    return np.zeros(1)


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t)
    return min(times), out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cells", default="256x256")
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    nx, ny = (int(c) for c in a.cells.split("x"))
    import dask
    import distributed

    s = clpt.preset("simulation-1")
    one_s, local = best(lambda: clpt.predictability_map(s, cells=(nx, ny), extent_m=EXTENT), a.repeat)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; map {nx} x {ny}, "
          f"{np.isfinite(local.values).sum()} cells with a value")
    print(f"one process, one thread: {one_s:.3f} s")
    two_s, two = best(lambda: clpt.predictability_map(s, cells=(nx, ny), extent_m=EXTENT, threads=2), a.repeat)
    print(f"one process, two threads (rayon): {two_s:.3f} s, speed-up {one_s / two_s:.2f}x, "
          f"equal: {np.array_equal(two.values, local.values, equal_nan=True)}")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        cd.predictability_map(s, cells=(8, 8), extent_m=EXTENT, client=client)  # workers import clpt
        for rows in (4, 16, 32, 64):
            t, m = best(lambda: cd.predictability_map(s, cells=(nx, ny), extent_m=EXTENT, tile_rows=rows,
                                                      client=client), a.repeat)
            same = np.array_equal(m.values, local.values, equal_nan=True)
            tiles = -(-ny // rows)
            print(f"Dask, 2 workers, tiles of {rows} rows ({rows * nx} cells, {tiles} tiles): {t:.3f} s, "
                  f"speed-up {one_s / t:.2f}x, equal: {same}")
        text = s.to_json()
        for tiles in (64, 256):
            tasks = [dask.delayed(_noop, pure=False)(text, None, nx, ny, list(EXTENT), k) for k in range(tiles)]
            t, _ = best(lambda: client.compute(tasks, sync=True), a.repeat)
            print(f"Dask layer alone, {tiles} no-op tasks: {t:.3f} s, {1000 * t / tiles:.2f} ms per tile")


if __name__ == "__main__":
    main()
