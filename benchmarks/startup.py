"""Start-up cost of jaxpic: ``import jaxpic`` and a short run of the paper's scene, stage by stage.

Every number is taken in a fresh process (``python -c …`` or ``python -m jaxpic.cli …``), since
what is measured is what a new process pays. For each case it records the wall time and the
CPU time (user + sys of the child, ``resource.getrusage``), and reports the median of
``--repeats`` runs (default 3), with the load average beside it: the cores are shared.

Cases, for this checkout ("after") and for ``--before REF`` (default ``92f7752``, the commit
before the second round of start-up work, unpacked with ``git archive`` into a temporary
directory), both run in the same invocation so they share the machine's load:

* ``import jax``, ``import jax_md`` (after jax), ``import jaxpic``;
* the stages of ``jaxpic run rayleigh-taylor --steps 10`` timed in one process, wall and CPU
  (``time.process_time``): import, scene build, the first ``simulate`` (compile + run), a
  second one (run only: the difference is the compile), ``io.write_run``, ``plot.plot_run``;
  the number of XLA compiles (``jax.monitoring``); and whether ``jax_md`` was imported;
* the CLI itself, ``jaxpic run rayleigh-taylor --steps 10``, on a cold cache (a fresh empty
  directory: the first run on a machine), and for "after" also warm (the runs after it).

A ref whose CLI has no compilation cache (``38a2337``) runs with none. A pair-force run
(``--set short_range=soft``) is timed too, since it must still import jax-md.

Run: ``python benchmarks/startup.py`` (≈20 minutes on 2 cores at load 6); ``--quick`` for a smoke
run (one of each, to ``results/quick/``). Writes ``benchmarks/results/startup.md`` and
``startup.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
BEFORE = "92f7752"  # main before the second round of start-up work (issue 21, item 6)

# The stages of ``jaxpic run rayleigh-taylor --steps 10``, in one process, as the CLI does them.
STAGES = r"""
import json, sys, time
t, cpu = {}, {}
clock = lambda: (time.perf_counter(), time.process_time())
def stage(name, since):
    now = clock()
    t[name], cpu[name] = now[0] - since[0], now[1] - since[1]
    return now
t0 = clock()
import jaxpic
from jax import monitoring
compiles = []
monitoring.register_event_duration_secs_listener(lambda event, secs, **kw: compiles.append(
    event) if event == "/jax/core/compile/backend_compile_duration" else None)
t1 = stage("import", t0)
from jaxpic import cli, io, plot
getattr(cli, "compilation_cache", lambda: None)()  # as the CLI does (not in 38a2337)
from jaxpic.simulate import simulate
from jaxpic.scenes import rayleigh_taylor
t1 = clock()
scene = rayleigh_taylor(SETS)
t1 = stage("scene build", t1)
result = simulate(scene, 10, save_every=10, progress=False)
stage("simulate, first (compile + run)", t1)
t1 = stage("started: import + build + first simulate", t0)
t["XLA compiles to here"] = len(compiles)
simulate(scene, 10, save_every=10, progress=False)
t1 = stage("simulate, again (run)", t1)
path = io.write_run(OUT, scene, result, {"n_steps": 10})
t1 = stage("write", t1)
plot.plot_run(io.read_run(path), OUT[:-3] + ".png")
stage("read + plot", t1)
stage("total", t0)
t["jax_md imported"] = "jax_md" in sys.modules
print("STAGES " + json.dumps({"wall": t, "cpu": cpu}))
"""


def timed(cmd: list[str], env: dict, cwd: str) -> dict:
    """Run ``cmd``; its wall time, CPU time (user + sys) and stdout."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, "stdout": proc.stdout, "load": os.getloadavg()[0]}


def environment(code: Path, cache: str | None) -> dict:
    """The child's environment: ``code`` first on the path; ``cache`` the persistent cache
    directory, ``"off"`` to turn jaxpic's off, or ``None`` to leave none set."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("JAX_COMPILATION_CACHE_DIR", "JAXPIC_COMPILATION_CACHE",
                        "JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS")}
    env["PYTHONPATH"] = str(code)
    if cache == "off":
        env["JAXPIC_COMPILATION_CACHE"] = "0"
    elif cache is not None:
        env["JAXPIC_COMPILATION_CACHE"] = cache
    return env


def median_of(runs: list[dict]) -> dict:
    return {"wall": statistics.median(r["wall"] for r in runs),
            "cpu": statistics.median(r["cpu"] for r in runs),
            "walls": [r["wall"] for r in runs], "load": statistics.median(r["load"] for r in runs)}


def measure(before: Path, repeats: int, work: Path) -> dict:
    py = sys.executable
    out = {}

    def case(name, code, cmd, cache="off", fresh_cache=False):
        runs = []
        for i in range(repeats):
            c = cache
            if fresh_cache:  # a new empty directory each time: the first run on a machine
                c = tempfile.mkdtemp(prefix="cold-", dir=work)
            runs.append(timed(cmd, environment(code, c), str(work)))
            print(f"  {name} [{i + 1}/{repeats}]: {runs[-1]['wall']:.2f} s wall, "
                  f"{runs[-1]['cpu']:.2f} s CPU, load {runs[-1]['load']:.1f}", flush=True)
        out[name] = median_of(runs) | {"runs": runs}
        return runs

    cli = ["-m", "jaxpic.cli", "run", "rayleigh-taylor", "--steps", "10", "--no-progress"]
    warm = str(work / "warm-cache")

    def stages(label, code, cache="off", fresh_cache=False):
        runs = case(label, code, [py, "-c", STAGES.replace("SETS", "").replace(
            "OUT", repr(str(work / "stages.h5")))], cache=cache, fresh_cache=fresh_cache)
        each = [json.loads(r["stdout"].split("STAGES ", 1)[1]) for r in runs]
        walls, cpus = [s["wall"] for s in each], [s["cpu"] for s in each]
        out[label]["stages"] = {k: (statistics.median(s[k] for s in walls)
                                    if k != "jax_md imported" else walls[0][k]) for k in walls[0]}
        out[label]["stages_cpu"] = {k: statistics.median(s[k] for s in cpus) for k in cpus[0]}

    def has_cache(code):  # 38a2337's CLI keeps no compilation cache: it runs with none
        return "def compilation_cache" in (code / "jaxpic" / "cli.py").read_text()

    for label, code in (("before", before), ("after", ROOT)):
        cold = dict(fresh_cache=True) if has_cache(code) else dict(cache=None)
        case(f"{label}: import jax", code, [py, "-c", "import jax"])
        case(f"{label}: import jaxpic", code, [py, "-c", "import jaxpic"])
        stages(f"{label}: stages, cold cache", code, **cold)
        case(f"{label}: cli run --steps 10, cold cache", code,
             [py, *cli, "--out", str(work / f"{label}.h5")], **cold)
    timed([py, *cli, "--out", str(work / "w.h5")], environment(ROOT, warm), str(work))  # fills it
    stages("after: stages, warm cache", ROOT, cache=warm)
    case("after: cli run --steps 10, warm cache", ROOT, [py, *cli, "--out", str(work / "w.h5")],
         cache=warm)
    case("import jax_md (after jax)", ROOT,
         [py, "-c", "import jax, time; t = time.perf_counter(); import jax_md; "
                    "print('T', time.perf_counter() - t)"])
    out["import jax_md (after jax)"]["self"] = statistics.median(
        float(r["stdout"].split("T ", 1)[1]) for r in out["import jax_md (after jax)"]["runs"])
    pair = [*cli[:-1], "--set", "short_range=soft", "--no-progress"]
    for label, code in (("before", before), ("after", ROOT)):
        case(f"{label}: cli run --steps 10, short_range=soft, cold cache", code,
             [py, *pair, "--out", str(work / f"{label}p.h5")],
             **(dict(fresh_cache=True) if has_cache(code) else dict(cache=None)))
    return out


def report(res: dict, meta: dict) -> str:
    def row(name):
        r = res[name]
        return f"| {name} | {r['wall']:.2f} | {r['cpu']:.2f} | {', '.join(f'{w:.1f}' for w in r['walls'])} | {r['load']:.1f} |"

    lines = ["# Start-up: `import jaxpic` and `jaxpic run rayleigh-taylor --steps 10`", "",
             f"`python benchmarks/startup.py` on {meta['machine']}; \"before\" is `{meta['before']}`, "
             f"\"after\" this checkout (`{meta['after']}`), measured in the same run. Each figure is "
             f"the median of {meta['repeats']} fresh processes; CPU = user + sys of the process. "
             "The cores are shared with other sessions (load average beside each case), so wall "
             "times run above CPU times.", "",
             "| case | wall s | CPU s | runs, wall s | load |", "|---|---|---|---|---|"]
    lines += [row(name) for name in res if "stages" not in name]
    lines += ["", f"`import jax_md` alone, after `import jax`: {res['import jax_md (after jax)']['self']:.2f} s "
              "(median, timed inside the process).", "",
              "Stages of the run in one process, median wall s (CPU s in brackets); the compile "
              "is the first `simulate` minus the second; \"cold\": an empty compilation cache, "
              "\"warm\": the CLI's cache, filled by one run before:", "",
              "| stage | before, cold | after, cold | after, warm |", "|---|---|---|---|"]
    names = ("before: stages, cold cache", "after: stages, cold cache", "after: stages, warm cache")
    for k in res[names[0]]["stages"]:
        cells = []
        for name in names:
            v, c = res[name]["stages"][k], res[name]["stages_cpu"].get(k)
            cells.append(str(v) if k == "jax_md imported" else f"{v:.0f}" if c is None
                         else f"{v:.2f} ({c:.2f})")
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", default=BEFORE, help="git ref of the code to compare against")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true",
                    help="one run per case, written to results/quick/ (a smoke test, ≈4 minutes)")
    args = ap.parse_args(argv)
    if args.quick:
        args.repeats = 1
    with tempfile.TemporaryDirectory(prefix="jaxpic-startup-") as tmp:
        work = Path(tmp)
        before = work / "before"
        before.mkdir()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.before, "jaxpic"],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", str(before)], input=archive, check=True)
        res = measure(before, args.repeats, work)
    after = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                           capture_output=True, text=True).stdout.strip()
    meta = {"machine": f"{os.cpu_count()} CPU cores", "before": args.before, "after": after,
            "repeats": args.repeats}
    results = HERE / "results" / ("quick" if args.quick else "")
    results.mkdir(parents=True, exist_ok=True)
    for r in res.values():
        for run in r.pop("runs", []):
            run.pop("stdout", None)
    (results / "startup.json").write_text(json.dumps({"meta": meta, "results": res}, indent=1))
    (results / "startup.md").write_text(report(res, meta))
    print(report(res, meta))
    return 0


if __name__ == "__main__":
    sys.exit(main())
