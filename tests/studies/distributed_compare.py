#!/usr/bin/env python3
"""The 2-rank test (docs/distributed.md): runs a study once as a single process and once under
`mpirun -np 2`, and requires the two reports to be the same, timings apart.

Compared:
  report.json   parsed, with the wall-clock fields removed wherever they are: elapsed_s,
                seconds (an envelope's sweep and self-check), mesh_seconds and solve_seconds
                (an FE case's Gmsh and CalculiX), cases_per_s, wall_s,
                real_time_factor (simulated over wall time), and threads (an envelope's TBB
                threads: the sum over the ranks, which equals one process's only when the
                ranks split the cores evenly). Nothing else is removed.
  report.md     text, with the same quantities masked where the text prints them (the
  report.html   envelope's "in X s on N threads (Y cases/s)" and its cases/s column, the
                transients' and flights' "simulated/flown in X s (Nx real time)" and their
                real-time factor columns ("98x", in both).
  *.gz          decompressed, byte for byte (the envelope's rows: one gzip member per block, and
                blocks begin where each rank's share begins, so the compressed bytes differ).
  every other   byte for byte (the CSVs, the glTF).
  file          and the two folders must hold the same file names.

It then runs a bad study file under mpirun: every rank must exit non-zero, its message printed
once, within a timeout (no hang).

`--self-test` first checks that the comparison fails on mutated copies of a report (a changed
number in report.json, in a CSV and in the gzip rows, and a missing file), so that a comparer
that can never fail is caught.
"""
import argparse
import gzip
import json
import os
import re
import shutil
import subprocess
import time
import signal
import sys
import tempfile

TIMING_KEYS = {"elapsed_s", "seconds", "cases_per_s", "wall_s", "real_time_factor", "threads", "qemu_wall_s",
               "mesh_seconds", "solve_seconds"}

TEXT_MASKS = [
    # envelope section: "in 0.01 s on 2 threads (3.26e+05 cases/s)"
    (re.compile(r"in [0-9.]+ s on [0-9]+ threads \([0-9.e+-]+ cases/s\)"), "in <s> on <n> threads (<r> cases/s)"),
    # headlines: "..., 3.94e+05 cases/s"
    (re.compile(r"[0-9.e+-]+ cases/s"), "<r> cases/s"),
    # transients and flights: "0.10 s simulated in 0.000892 s (112x real time", "2 s flown in 0.01 s (181x real time"
    (re.compile(r"(simulated|flown) in [0-9.e+-]+ s \([0-9.e+-]+x real time"), r"\1 in <s> (<f>x real time"),
    # the real-time factor columns of the transient and flight tables: "<td>98x</td>", "| 98x |"
    (re.compile(r"<td>[0-9.]+x</td>"), "<td><f>x</td>"),
    (re.compile(r"\| [0-9.]+x \|"), "| <f>x |"),
    # the tuning headline's wall time: "the signed E 0.29 deg (0.2 s)"
    (re.compile(r"the signed E (-?[0-9.]+) deg \([0-9.]+ s\)"), r"the signed E \1 deg (<s> s)"),
    # a processor-in-the-loop flight's wait for QEMU: "QEMU and the link took 2.12 s"
    (re.compile(r"The simulator waited [0-9.]+ s for QEMU"), "The simulator waited <s> s for QEMU"),
]


def strip_timing(node):
    if isinstance(node, dict):
        return {k: strip_timing(v) for k, v in node.items() if k not in TIMING_KEYS}
    if isinstance(node, list):
        return [strip_timing(v) for v in node]
    return node


def mask_text(text):
    for pattern, repl in TEXT_MASKS:
        text = pattern.sub(repl, text)
    # The envelope summary table's cases/s column (markdown): that cell of each row.
    lines = text.split("\n")
    column = None
    for i, line in enumerate(lines):
        if line.startswith("|"):
            cells = line.split("|")
            if "cases/s" in [c.strip() for c in cells]:
                column = [c.strip() for c in cells].index("cases/s")
            elif column is not None and len(cells) > column:
                cells[column] = " <r> "
                lines[i] = "|".join(cells)
        else:
            column = None
    text = "\n".join(lines)
    # The same column in HTML tables: rows of <td>, headed by a <th>cases/s</th>.
    def html_table(m):
        table = m.group(0)
        heads = re.findall(r"<th[^>]*>(.*?)</th>", table)
        if "cases/s" not in heads:
            return table
        k = heads.index("cases/s")
        def row(r):
            cells = re.split(r"(<td[^>]*>.*?</td>)", r.group(0))
            tds = [i for i, c in enumerate(cells) if c.startswith("<td")]
            if len(tds) > k:
                cells[tds[k]] = "<td><r></td>"
            return "".join(cells)
        return re.sub(r"<tr>.*?</tr>", row, table, flags=re.S)
    return re.sub(r"<table.*?</table>", html_table, text, flags=re.S)


def files_under(d):
    """Every file under d (cases/<case>/... included), relative to d."""
    return [os.path.relpath(os.path.join(root, f), d) for root, _, fs in os.walk(d) for f in fs]


def compare(a, b):
    """The differences between report folders a and b (empty: the same)."""
    diffs = []
    names_a, names_b = set(files_under(a)), set(files_under(b))
    for n in sorted(names_a ^ names_b):
        diffs.append(f"{n}: only in {'the first' if n in names_a else 'the second'}")
    for n in sorted(names_a & names_b):
        pa, pb = os.path.join(a, n), os.path.join(b, n)
        if n == "report.json":
            ja, jb = (strip_timing(json.load(open(p))) for p in (pa, pb))
            if ja != jb:
                sa, sb = (json.dumps(j, indent=1, sort_keys=True).split("\n") for j in (ja, jb))
                first = next((i for i in range(min(len(sa), len(sb))) if sa[i] != sb[i]), min(len(sa), len(sb)))
                diffs.append(f"{n}: differs near line {first}: {sa[first:first + 1]} vs {sb[first:first + 1]}")
        elif n.endswith(".md") or n.endswith(".html"):
            ta, tb = (mask_text(open(p, encoding="utf-8").read()) for p in (pa, pb))
            if ta != tb:
                la, lb = ta.split("\n"), tb.split("\n")
                first = next((i for i in range(min(len(la), len(lb))) if la[i] != lb[i]), min(len(la), len(lb)))
                diffs.append(f"{n}: differs at line {first + 1}: {la[first:first + 1]!r:.300} vs {lb[first:first + 1]!r:.300}")
        elif n.endswith(".gz"):
            if gzip.open(pa).read() != gzip.open(pb).read():
                diffs.append(f"{n}: the decompressed rows differ")
        else:
            if open(pa, "rb").read() != open(pb, "rb").read():
                diffs.append(f"{n}: differs")
    return diffs


def self_test(report):
    """The comparison must notice each of these changes."""
    ok = True
    with tempfile.TemporaryDirectory() as tmp:
        def mutated(name, change):
            copy = os.path.join(tmp, name)
            shutil.copytree(report, copy)
            change(copy)
            return copy

        def json_number(d):
            p = os.path.join(d, "report.json")
            j = json.load(open(p))
            j["cases"][0]["governing"]["margin"] += 1e-12
            json.dump(j, open(p, "w"))

        def csv_digit(d):
            p = os.path.join(d, "servos.csv")
            lines = open(p).read().split("\n")
            lines[1] = re.sub(r"[0-9]", lambda m: str((int(m.group(0)) + 1) % 10), lines[1], count=1)
            open(p, "w").write("\n".join(lines))

        def gz_row(d):
            p = next(os.path.join(d, n) for n in files_under(d) if n.endswith(".gz"))
            rows = gzip.open(p).read().split(b"\n")
            rows[-2] = rows[-2].replace(b",", b",9", 1)
            with gzip.open(p, "wb") as f:
                f.write(b"\n".join(rows))

        def md_number(d):
            p = os.path.join(d, "report.md")
            t = open(p).read()
            open(p, "w").write(t.replace("margin", "margin 1", 1))

        def missing(d):
            os.remove(os.path.join(d, "joints.csv"))

        for name, change in [("json", json_number), ("csv", csv_digit), ("gz", gz_row), ("md", md_number),
                             ("missing", missing)]:
            found = compare(report, mutated(name, change))
            print(f"self-test {name}: {'noticed' if found else 'NOT noticed'} {found[:1]}")
            ok = ok and bool(found)
    return ok


def run(cmd, expect_ok=True, timeout=600):
    print("+", " ".join(cmd), flush=True)
    try:
        r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        sys.exit(f"no answer in {timeout} s (a hang): {' '.join(cmd)}")
    print(r.stdout, end="")
    if expect_ok and r.returncode != 0:
        sys.exit(f"exit code {r.returncode}: {' '.join(cmd)}")
    return r


def mpirun(args, ranks):
    # --allow-run-as-root: containers run as root, which OpenMPI refuses without it;
    # --oversubscribe: more ranks than the slots OpenMPI counts (cores) is allowed.
    return [args.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks), args.stewie]


def check_bad_input(args):
    """A bad study file: every rank exits non-zero, the message is printed once, nothing hangs."""
    bad = os.path.join(args.work, "bad.yaml")
    with open(bad, "w") as f:
        f.write("study: bad\nrobot: stewie\ncases:\n  - {name: a, type: quasi_static, load_factr_g: [0, 0, -1]}\n")
    r = run(mpirun(args, args.ranks) + ["run", bad, "--out", os.path.join(args.work, "bad-out")], expect_ok=False,
            timeout=120)
    errors = [line for line in r.stdout.split("\n") if "unknown key 'load_factr_g'" in line]
    if r.returncode == 0 or len(errors) != 1 or os.path.exists(os.path.join(args.work, "bad-out")):
        sys.exit(f"bad input under {args.ranks} ranks: exit {r.returncode}, the message {len(errors)} times (expected "
                 "non-zero, once, and no output folder)")
    print(f"bad input under {args.ranks} ranks: exit {r.returncode}, its message once")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--stewie", required=True, help="the stewie binary")
    ap.add_argument("--mpirun", default="mpirun")
    ap.add_argument("--study", required=True)
    ap.add_argument("--work", required=True, help="a scratch folder (emptied)")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()

    shutil.rmtree(args.work, ignore_errors=True)
    one, many = os.path.join(args.work, "one"), os.path.join(args.work, "ranks")
    run([args.stewie, "run", args.study, "--out", one])
    (study,) = os.listdir(one)
    a = os.path.join(one, study)
    if args.self_test and not self_test(a):
        sys.exit("the comparison missed a deliberate change: it cannot be trusted")
    # N ranks, and 1 rank under mpirun (which must be a normal run).
    for ranks in sorted({args.ranks, 1}, reverse=True):
        many = os.path.join(args.work, f"ranks-{ranks}")
        r = run(mpirun(args, ranks) + ["run", args.study, "--out", many])
        if "TBB Warning" in r.stdout:
            sys.exit(f"the {ranks}-rank run printed TBB's warnings: an arena asked for more threads than its rank may run")
        if os.listdir(many) != [study]:
            sys.exit(f"the {ranks}-rank run wrote {os.listdir(many)}, expected [{study}] (only rank 0 writes)")
        b = os.path.join(many, study)
        diffs = compare(a, b)
        for d in diffs:
            print("DIFFERS", d)
        if diffs:
            sys.exit(f"{len(diffs)} file(s) differ between 1 process and {ranks} rank(s)")
        print(f"identical (timings apart): {len(files_under(a))} files, 1 process vs {ranks} rank(s) under mpirun")
    check_bad_input(args)
    check_silent_rank(args)


def check_silent_rank(args):
    """A rank that stops answering (here: stopped with SIGSTOP once the job has started) ends
    the job within --rank-timeout, with a line naming it; nothing hangs."""
    if args.ranks < 2:
        return
    timeout_s = 3
    cmd = mpirun(args, args.ranks) + ["run", args.study, "--out", os.path.join(args.work, "silent-out"),
                                      "--rank-timeout", str(timeout_s)]
    print("+", " ".join(cmd), flush=True)
    log_path = os.path.join(args.work, "silent.log")
    log = open(log_path, "w")
    p = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, text=True)
    # Every rank is past MPI_Init once rank 0 says how many there are (MPI_Init ends in a fence).
    deadline = time.time() + 120
    while p.poll() is None and time.time() < deadline and f"over {args.ranks} MPI ranks" not in open(log_path).read():
        time.sleep(0.05)
    # The last rank, found by its environment.
    victim = None
    while victim is None and time.time() < deadline and p.poll() is None:
        for pid in os.listdir("/proc"):
            if not pid.isdigit():
                continue
            try:
                env = open(f"/proc/{pid}/environ", "rb").read().split(b"\0")
                exe = os.readlink(f"/proc/{pid}/exe")
                ppid = int(open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            if ppid == p.pid and os.path.basename(exe) == "stewie" and f"OMPI_COMM_WORLD_RANK={args.ranks - 1}".encode() in env and \
                    f"OMPI_COMM_WORLD_SIZE={args.ranks}".encode() in env:
                victim = int(pid)
        time.sleep(0.05)
    if victim is None:
        p.kill()
        sys.exit("silent rank: could not find the last rank's process")
    os.kill(victim, signal.SIGSTOP)
    try:
        p.wait(timeout=timeout_s + 60)
        out = open(log_path).read()
    except subprocess.TimeoutExpired:
        p.kill()
        os.kill(victim, signal.SIGKILL)
        sys.exit(f"silent rank: the job hung past --rank-timeout {timeout_s}")
    finally:
        try:
            os.kill(victim, signal.SIGKILL)
        except OSError:
            pass
    print(out, end="")
    named = f"rank {args.ranks - 1} did not send a message for"
    if p.returncode == 0 or named not in out:
        sys.exit(f"silent rank: exit {p.returncode}, expected non-zero and a line with '{named}'")
    print(f"silent rank: the job ended with exit {p.returncode}, naming rank {args.ranks - 1}")


if __name__ == "__main__":
    main()
