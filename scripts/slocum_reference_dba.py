"""Writes the reference `.dba` text of each Slocum binary test file, with the
independent reader dbdreader 0.6.3 (PyPI), as `dbd2asc` would for the sensors
chosen here. Run once; its output is committed test data:

    python3 -m venv /tmp/dbdv && /tmp/dbdv/bin/pip install dbdreader==0.6.3
    /tmp/dbdv/bin/python scripts/slocum_reference_dba.py crates/clpt_glider/tests/data/slocum

The sensors: those clpt_glider reads (times, fixes, dead-reckoned positions,
depth-averaged currents, waypoints) that the file has, and the first three
of each value size (1, 2, 4 and 8 bytes). Values are as the glider wrote them
(NMEA positions, 69696969 kept), NaN where a cycle did not update the
sensor; the first cycle is skipped (dbdreader's default: its values are
carried over from before the file was opened). Numbers are written with
`repr`, which reads back to the same double.
"""

import math
import os
import sys

import dbdreader

NAV = [
    "m_present_time",
    "sci_m_present_time",
    "m_gps_lat",
    "m_gps_lon",
    "m_lat",
    "m_lon",
    "m_water_vx",
    "m_water_vy",
    "c_wpt_lat",
    "c_wpt_lon",
]


def main(folder):
    cache = os.path.join(folder, "cache")
    out = os.path.join(folder, "reference")
    os.makedirs(out, exist_ok=True)
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if not os.path.isfile(path) or name.endswith(".dba"):
            continue
        dbd = dbdreader.DBD(path, cacheDir=cache)
        names = list(dbd.parameterNames)
        sizes = dbd.byteSizes
        # byteSizes is per sensor of the file, in the file's order.
        by_name = dict(zip(names, sizes)) if len(sizes) == len(names) else {}
        chosen = [n for n in NAV if n in names]
        for size in (1, 2, 4, 8):
            chosen += [n for n in names if by_name.get(n) == size and n not in chosen][:3]
        time_var = dbd.timeVariable
        columns = []
        times = None
        for n in chosen:
            if n == time_var:
                continue
            t, v = dbd.get(n, decimalLatLon=False, discardBadLatLon=False, return_nans=True)
            if times is None:
                times = t
            assert len(t) == len(times) and all(a == b for a, b in zip(t, times)), n
            columns.append((n, v))
        columns.insert(0, (time_var, times))
        units = [dbd.parameterUnits.get(n, "nodim") for n, _ in columns]
        nbytes = [by_name.get(n, 8) for n, _ in columns]
        dbd.close()
        lines = [
            "dbd_label: DBD_ASC(dinkum_binary_data_ascii)file",
            "encoding_ver: 2",
            "num_ascii_tags: 6",
            f"filename: {name}",
            f"sensors_per_cycle: {len(columns)}",
            "num_label_lines: 3",
            " ".join(n for n, _ in columns),
            " ".join(units),
            " ".join(str(b) for b in nbytes),
        ]
        for i in range(len(times)):
            lines.append(
                " ".join("NaN" if math.isnan(float(v[i])) else repr(float(v[i])) for _, v in columns)
            )
        with open(os.path.join(out, name + ".dba"), "w") as f:
            f.write("\n".join(lines) + "\n")
        print(name, len(columns), "sensors", len(times), "cycles")


if __name__ == "__main__":
    main(sys.argv[1])
