#!/usr/bin/env python3
"""Writes the two OpenRocket test files beside it (tests/loads/flight_test.cpp reads them).

A short synthetic flight, written the way OpenRocket (23.09) exports a simulation: `#` comment
lines, the column names with their units, `# Event ... occurred at t=... seconds` lines before
the row at the event, NaN orientation under the parachute, values to 5 significant digits and
the time printed to 0.01 s. Near the events the steps are a few ms (2 ms on the rail, 4.6 ms
through the deployment shock), so consecutive rows print the same time; the true step is in
`Simulation time step (s)` (each row's step is the one taken from it to the next row).
The pad rows (up to LIFTOFF at 0.05 s) are unphysical as in a real export: -4.07 m/s^2 in the
first row, then accelerating while the rocket is still held.
The flight's largest specific force (the deployment shock, a fast rise and a slower decay) is
on the first of two rows that print the same time, and the later row is lower: keeping only
the later row of each printed time loses the peak (the old reader's rule).

  python3 tests/loads/data/make_openrocket_files.py
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
G = 9.7966  # the file's own gravitational acceleration column


def steps():
    """(true time in microseconds, step in microseconds) of every row."""
    plan = [(0, 50_000, 10_000),          # pad, to LIFTOFF at 0.05
            (50_000, 150_000, 2_000),     # on the rail: a fifth of the step
            (150_000, 1_000_000, 10_000),  # boost
            (1_000_000, 2_500_000, 20_000),  # coast, apogee at 2
            (2_500_000, 2_624_200, 4_600),   # the main's deployment shock
            (2_624_200, 3_004_200, 10_000),
            (3_004_200, 4_004_200, 20_000)]
    rows = []
    for a, b, h in plan:
        t = a
        while t < b:
            rows.append((t, h))
            t += h
    rows.append((4_004_200, 20_000))
    return rows


# The opening shock: a fast rise and a slower decay, A (s / tau) exp(1 - s / tau), peak at tau.
SHOCK_START, SHOCK_TAU, SHOCK_PEAK = 2.5, 0.008, 150.0
ROW_PEAK_OFFSET = 0.0  # set below so that the peak falls on the first of a printed pair


def motion(t):
    """vertical acceleration, lateral acceleration, roll rate (deg/s), zenith (deg), azimuth (deg)."""
    pad = [(-4.07, 0.0022), (10.931, 0.1908), (21.194, 0.36995), (31.464, 0.5492), (41.738, 0.72854), (52.018, 0.90797)]
    if t <= 0.05 + 1e-12:
        a, l = pad[round(t / 0.01)]
        return a, l, 0.0, 85.0, 30.0
    if t <= 1.0:
        return 40.0 + 2.0 * math.sin(3.0 * t), 3.5, 0.0 if t <= 0.15 else 90.0, 85.0, 30.0
    if t < 2.5:
        return -9.9 - 0.4 * (2.5 - t), 0.5, 90.0, 85.0 - 10.0 * (t - 1.0), 30.0
    s = t - SHOCK_START - ROW_PEAK_OFFSET
    shock = SHOCK_PEAK * (s / SHOCK_TAU) * math.exp(1.0 - s / SHOCK_TAU) if s >= 0.0 else 0.0
    return -9.0 + shock, 1.2, math.nan, math.nan, math.nan


def fmt_time(t):
    return ("%.2f" % t).rstrip("0").rstrip(".")


def fmt(x):
    return "NaN" if math.isnan(x) else "%.5g" % x


def peak_row(rows):
    f = [math.hypot(motion(t * 1e-6)[1], motion(t * 1e-6)[0] + G) for t, _ in rows]
    return max(range(len(rows)), key=lambda k: f[k])


def old_rule_ratio(rows):
    """The peak that keeping only the later row of a repeated printed time leaves, over the peak."""
    f = [math.hypot(motion(t * 1e-6)[1], motion(t * 1e-6)[0] + G) if t > 50_000 else 0.0 for t, _ in rows]
    later = [f[k] for k in range(len(rows)) if k + 1 == len(rows) or fmt_time(rows[k + 1][0] * 1e-6) != fmt_time(rows[k][0] * 1e-6)]
    return max(later) / max(f)


rows = steps()
# Move the shock until its largest row is the first of two that print the same time, and the
# later rows alone miss the peak by more than 5 %.
for k in range(200):
    ROW_PEAK_OFFSET = 1e-4 * k
    p = peak_row(rows)
    if fmt_time(rows[p][0] * 1e-6) == fmt_time(rows[p + 1][0] * 1e-6) and old_rule_ratio(rows) < 0.95:
        break
else:
    raise SystemExit("no offset puts the peak on the first of a pair")

events = [(0.0, "LAUNCH"), (0.0, "IGNITION"), (0.05, "LIFTOFF"), (0.15, "LAUNCHROD"), (1.0, "BURNOUT"), (2.0, "APOGEE"),
          (2.5, "RECOVERY_DEVICE_DEPLOYMENT"), (4.0042, "GROUND_HIT")]
for with_steps, name in [(True, "openrocket_steps.csv"), (False, "openrocket_no_steps.csv")]:
    cols = ["Time (s)", "Altitude (m)", "Vertical acceleration (m/s\u00b2)", "Lateral acceleration (m/s\u00b2)",
            "Roll rate (\u00b0/s)", "Vertical orientation (zenith) (\u00b0)", "Lateral orientation (azimuth) (\u00b0)",
            "Gravitational acceleration (m/s\u00b2)"]
    if with_steps:
        cols.append("Simulation time step (s)")
    out = ["# Test flight (synthetic values in OpenRocket's CSV export format; tests/loads/data/make_openrocket_files.py)",
           "# %d data points written for %d variables." % (len(rows), len(cols)), "#", "# " + ",".join(cols)]
    ev = list(events)
    for t_us, h_us in rows:
        t = t_us * 1e-6
        while ev and ev[0][0] <= t + 1e-9:
            out.append("# Event %s occurred at t=%s seconds" % (ev[0][1], ("%.4f" % ev[0][0]).rstrip("0").rstrip(".")))
            ev.pop(0)
        a, l, roll, zen, azi = motion(t)
        vals = [fmt_time(t), "0", fmt(a), fmt(l), fmt(roll), fmt(zen), fmt(azi), fmt(G)]
        if with_steps:
            vals.append(fmt(h_us * 1e-6))
        out.append(",".join(vals))
    for e in ev:
        out.append("# Event %s occurred at t=%s seconds" % (e[1], ("%.4f" % e[0]).rstrip("0").rstrip(".")))
    with open(os.path.join(HERE, name), "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    print(name, len(rows), "rows; peak row", peak_row(rows), fmt_time(rows[peak_row(rows)][0] * 1e-6), "offset", ROW_PEAK_OFFSET,
          "later rows keep", old_rule_ratio(rows))
