#!/usr/bin/env python3
"""Seed 1 of the field case, computed independently of CLPT Lab's engine.

Reads the seed's random draws from inputs.json (written by
`CLPT_WRITE_FIELD_INPUTS=1 cargo test -p clpt_engine --test field_reference`):
the true flow-error record over the window, the dives' flow-error samples
before and in the window, and the GPS noise of each fix. Everything after the
draws is computed here with numpy alone, from the model as docs/model.md
states it:

- the tidal model flow  F(p, t) = mean + (1 + g.p) sum_k R(theta_k) [a_k cos(w_k t - phi_k), b_k sin(w_k t - phi_k)];
- the flow-cancelling controller  v = -c N + w T,  c = F.N,  w = sqrt(s^2 - c^2)
  (|c| >= s: v = -s sign(c) N);
- sampled control: both gliders surface at t = 0 and every surfacing period,
  the virtual one at its position, the real one at its GPS fix (position plus
  noise), and hold the command until the next surfacing; classic RK4 at dt;
- the observed error at a fix: fix - z;
- a prediction of the error for a bias f(t): the first-order response of the
  real glider's position to f, by central differences of this simulation
  (f scaled by +-EPS, no GPS noise), for (a) the window samples' mean, (b) the
  harmonic fit (ordinary least squares, mean and a cosine and sine per
  constituent) of the samples before the run, (d) the true record;
- the RMS over the fixes after the start of predicted - observed (vectors)
  and of |predicted| - |observed| (norms).

Writes reference.json beside it.  Usage: python3 reference.py [DIR]
"""

import json
import math
import pathlib
import sys

import numpy as np

# Angular speeds of the constituents, degrees per hour (the standard values).
SPEED_DEG_PER_H = {"M2": 28.9841042, "S2": 30.0, "N2": 28.4397295, "K1": 15.0410686, "O1": 13.9430356}
# Central-difference step of the bias scale (the response is linear to ~1e-5 m over it).
EPS = 1e-3


def omega_rad_s(name):
    return math.radians(SPEED_DEG_PER_H[name]) / 3600.0


def tidal_flow(flow):
    mean = np.array(flow["mean"], dtype=float)
    g = np.array(flow["amplitude_gradient_per_m"], dtype=float)
    terms = []
    for c in flow["constituents"]:
        th = math.radians(c["inclination_deg"])
        rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        terms.append((omega_rad_s(c["name"]), c["major"], c["minor"], math.radians(c["phase_deg"]), rot))

    def velocity(p, t):
        h = np.zeros(2)
        for w, a, b, phi, rot in terms:
            h += rot @ np.array([a * math.cos(w * t - phi), b * math.sin(w * t - phi)])
        return mean + (1.0 + g @ p) * h

    return velocity


def command(p, flow, goal, speed):
    d = goal - p
    r = np.hypot(d[0], d[1])
    tang = d / r
    normal = np.array([-tang[1], tang[0]])
    c = flow @ normal
    if abs(c) >= speed:
        return -speed * math.copysign(1.0, c) * normal
    return -c * normal + math.sqrt(speed * speed - c * c) * tang


def rk4(rhs, t, p, h):
    k1 = rhs(t, p)
    k2 = rhs(t + 0.5 * h, p + 0.5 * h * k1)
    k3 = rhs(t + 0.5 * h, p + 0.5 * h * k2)
    k4 = rhs(t + h, p + h * k3)
    return p + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def simulate(inp, flow, bias, noise):
    """Virtual and real positions and the fixes at each surfacing."""
    dt, speed = inp["dt_s"], inp["speed_m_s"]
    steps = int(round(inp["duration_s"] / dt))
    every = int(round(inp["surfacing_period_s"] / dt))
    goal = np.array(inp["goal_m"], dtype=float)
    z = np.array(inp["start_m"], dtype=float)
    x = z.copy()
    surfacings = []
    for k in range(steps + 1):
        t = k * dt
        if k % every == 0:
            fix = x + noise[len(surfacings)]
            surfacings.append((t, z.copy(), x.copy(), fix))
            vz = command(z, flow(z, t), goal, speed)
            vx = command(fix, flow(fix, t), goal, speed)
        if k == steps:
            break
        z = rk4(lambda s, p, v=vz: v + flow(p, s), t, z, dt)
        x = rk4(lambda s, p, v=vx: v + flow(p, s) + bias(s), t, x, dt)
    return surfacings


def prediction(inp, flow, bias):
    """First-order error at each surfacing for the bias, by central differences."""
    zero = [np.zeros(2)] * len(inp["fix_times_s"])
    up = simulate(inp, flow, lambda t: EPS * bias(t), zero)
    down = simulate(inp, flow, lambda t: -EPS * bias(t), zero)
    return [(u[2] - d[2]) / (2.0 * EPS) for u, d in zip(up, down)]


def series_bias(s):
    t, u, v = (np.array(s[k], dtype=float) for k in ("t_s", "u", "v"))
    return lambda tt: np.array([np.interp(tt, t, u), np.interp(tt, t, v)])


def harmonic_bias(history, names):
    t = np.array(history["t_s"], dtype=float)
    cols = [np.ones_like(t)]
    for n in names:
        w = omega_rad_s(n)
        cols += [np.cos(w * t), np.sin(w * t)]
    design = np.column_stack(cols)
    cu = np.linalg.lstsq(design, np.array(history["u"]), rcond=None)[0]
    cv = np.linalg.lstsq(design, np.array(history["v"]), rcond=None)[0]

    def bias(tt):
        row = [1.0]
        for n in names:
            w = omega_rad_s(n)
            row += [math.cos(w * tt), math.sin(w * tt)]
        return np.array([np.dot(row, cu), np.dot(row, cv)])

    return bias


def rms(pred, obs):
    return math.sqrt(np.mean([np.sum((p - o) ** 2) for p, o in zip(pred, obs)]))


def rms_norms(pred, obs):
    return math.sqrt(np.mean([(np.hypot(*p) - np.hypot(*o)) ** 2 for p, o in zip(pred, obs)]))


def main():
    here = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent)
    inp = json.loads((here / "inputs.json").read_text())
    assert inp["model_flow"]["kind"] == "tidal"
    flow = tidal_flow(inp["model_flow"])
    truth = series_bias(inp["truth"])
    noise = [np.array(n, dtype=float) for n in inp["gps_noise_m"]]

    surfacings = simulate(inp, flow, truth, noise)
    assert [s[0] for s in surfacings] == inp["fix_times_s"]
    goal = np.array(inp["goal_m"], dtype=float)
    assert min(np.hypot(*(goal - s[2])) for s in surfacings) > 100.0, "the glider must not arrive"
    after = [i for i, s in enumerate(surfacings) if s[0] > 0.0]
    observed = [surfacings[i][3] - surfacings[i][1] for i in after]

    w = inp["window_samples"]
    mean = np.array([np.mean(w["u"]), np.mean(w["v"])])
    predictions = {
        "constant": prediction(inp, flow, lambda t: mean),
        "forecast": prediction(inp, flow, harmonic_bias(inp["history"], inp["fitted_constituents"])),
        "truth": prediction(inp, flow, truth),
    }
    out = {
        "seed": inp["seed"],
        "numpy": np.__version__,
        "window_mean_m_s": mean.tolist(),
        "observed_m": [o.tolist() for o in observed],
    }
    for key, pred in predictions.items():
        p = [pred[i] for i in after]
        out[f"predicted_{key}_m"] = [q.tolist() for q in p]
        out[f"rms_{key}_m"] = rms(p, observed)
        if key != "truth":
            out[f"rms_norm_{key}_m"] = rms_norms(p, observed)
    (here / "reference.json").write_text(json.dumps(out, indent=1) + "\n")
    print(
        "seed {seed}: RMS (a) {a:.3f} m, (b) {b:.3f} m, (d) {d:.3f} m; on norms (a) {na:.3f} m, (b) {nb:.3f} m".format(
            seed=inp["seed"],
            a=out["rms_constant_m"],
            b=out["rms_forecast_m"],
            d=out["rms_truth_m"],
            na=out["rms_norm_constant_m"],
            nb=out["rms_norm_forecast_m"],
        )
    )


if __name__ == "__main__":
    main()
