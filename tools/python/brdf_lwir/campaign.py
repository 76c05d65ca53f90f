"""Campaign replay on Dask: a manifest of flight lines, one replay (and validation) per line.

    python3 -m brdf_lwir.campaign MANIFEST [--out DIR] [--scheduler ADDR | --workers N]
                                  [--retries N] [--no-validate] [--threads-per-line N]

The flight line is the unit of work: each line is one Dask task that runs host::replay (or
host::validate, the reference beside the kernel) in the worker's process through the native
module; the C++ kernel stays single-process inside it. A local cluster of ``--workers``
processes (default 2, one thread each) is started unless ``--scheduler`` gives the address of
a running one (e.g. tcp://10.0.0.5:8786, every worker of which must see the same paths and
import brdf_lwir).

Manifest, TOML (``*.toml``)::

    [campaign]
    name = "june-survey"
    out_dir = "out"             # relative to the manifest; default "<manifest stem>_out"
    retries = 2                 # extra attempts of a line whose task raised (default 2)
    validate = true             # reference beside the kernel, error statistics (default true)
    threads_per_line = 1        # kernel threads inside a line's task (default 1)

    [defaults]                  # keys every line inherits
    lut = "scene.lut"
    fov_deg = 30

    [[line]]
    name = "L001"               # [A-Za-z0-9_.-]+, unique: the line's output directory
    cube = "lines/L001.hdr"
    nav = "lines/L001_nav.csv"

or CSV (``*.csv``): a header row of line keys, one row per line, ``#`` comments, empty fields
absent; the campaign options then come from the command line. Line keys (paths relative to the
manifest): name, cube, lut, nav or geometry, normals, materials, material, calibration, scene
(validation), fov_deg, boresight_roll_deg, boresight_pitch_deg, boresight_yaw_deg,
flip_across_track, slope_deg, aspect_deg, delta_t_s, max_lines. Unknown keys are errors.

Output::

    OUT/L001/                   the line's products (PREFIX = the line name), pictures and
                                line.json (its summary); present only when the line is complete
    OUT/campaign.json           the campaign summary: per line status, attempts, error
                                statistics (validation), throughput; totals
    OUT/campaign.csv            the same per line, one row each
    OUT/.attempts.log           one row per attempt started (line, attempt, host, pid, time)
    OUT/.staging/               attempts in progress

Exactly once: a line's task writes into OUT/.staging/<name>.<attempt>/ and renames that
directory to OUT/<name> when it has finished (rename(2) is atomic and refuses a non-empty
target, so of two attempts that both finish only the first lands; the other is discarded).
A task first checks for OUT/<name> and does nothing when the line is complete, so re-running a
campaign resumes it. A worker that dies mid-line (killed, out of memory) loses only its
staging directory: Dask's scheduler runs the line again elsewhere; a task that raises is
submitted again up to ``retries`` times, except for bad input (InputError: a deterministic
failure, reported at once). Staging directories of abandoned attempts are removed at the end
and counted in the summary.

Exit status: 0 when every line is complete and (if validated) within its declared budget,
3 when a validated line exceeds its budget, 1 when a line failed, 2 for a bad manifest.
"""
import argparse
import csv
import errno
import json
import math
import os
import re
import shutil
import socket
import sys
import time
import tomllib
import uuid

LINE_KEYS = {
    "name": str, "cube": "path", "lut": "path", "nav": "path", "geometry": "path",
    "normals": "path", "materials": "path", "material": str, "calibration": "path",
    "scene": "path", "fov_deg": float, "boresight_roll_deg": float,
    "boresight_pitch_deg": float, "boresight_yaw_deg": float, "flip_across_track": bool,
    "slope_deg": float, "aspect_deg": float, "delta_t_s": float, "max_lines": int,
}
CAMPAIGN_KEYS = {"name": str, "out_dir": "path", "retries": int, "validate": bool,
                 "threads_per_line": int}
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")
_STAGING = ".staging"
_ATTEMPTS = ".attempts.log"


class ManifestError(ValueError):
    """A manifest that cannot be run; the message names the file (and line) and the problem."""


# ---------------------------------------------------------------------------------------------
# Manifest

def _convert(value, kind, where, key, base_dir):
    try:
        if kind == "path":
            if not isinstance(value, str) or not value:
                raise ValueError("a non-empty path string")
            return os.path.normpath(os.path.join(base_dir, value))
        if kind is bool:
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.lower() in ("true", "false"):
                return value.lower() == "true"
            raise ValueError("true or false")
        if kind is int:
            # TOML gives an int; a CSV manifest gives the text of one.
            if isinstance(value, int) and not isinstance(value, bool):
                return value
            if isinstance(value, str) and re.fullmatch(r"[+-]?[0-9]+", value.strip()):
                return int(value)
            raise ValueError("an integer")
        if kind is float:
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                number = float(value)
            elif isinstance(value, str):
                try:
                    number = float(value)
                except ValueError:
                    raise ValueError("a number") from None
            else:
                raise ValueError("a number")
            if not math.isfinite(number):
                raise ValueError("a finite number")
            return number
        if not isinstance(value, str):
            raise ValueError("a string")
        return value
    except ValueError as e:
        raise ManifestError(f"{where}: key '{key}' = {value!r} must be {e.args[0]}") from None


def _line(raw, where, base_dir, defaults):
    merged = dict(defaults)
    merged.update(raw)
    line = {}
    for key, value in merged.items():
        if key not in LINE_KEYS:
            raise ManifestError(f"{where}: unknown key '{key}' (line keys: "
                                f"{', '.join(sorted(LINE_KEYS))})")
        line[key] = _convert(value, LINE_KEYS[key], where, key, base_dir)
    for key in ("name", "cube", "lut"):
        if key not in line:
            raise ManifestError(f"{where}: missing key '{key}'")
    if not _NAME.match(line["name"]) or line["name"] in (".", ".."):
        raise ManifestError(f"{where}: name '{line['name']}' must be letters, digits, '_', "
                            "'.' or '-' (it names the line's output directory)")
    if ("nav" in line) == ("geometry" in line):
        raise ManifestError(f"{where}: give exactly one of 'nav' and 'geometry'")
    return line


def read_manifest(path):
    """(campaign options, lines) of a TOML or CSV manifest; ManifestError when it is bad."""
    base_dir = os.path.dirname(os.path.abspath(path))
    options, lines = {}, []
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        raise ManifestError(f"{path}: cannot read ({e.strerror})") from None
    if path.endswith(".toml"):
        try:
            doc = tomllib.loads(data.decode("utf-8"))
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
            raise ManifestError(f"{path}: {e}") from None
        for key in doc:
            if key not in ("campaign", "defaults", "line"):
                raise ManifestError(f"{path}: unknown table '{key}' (campaign, defaults, line)")
        for key, value in doc.get("campaign", {}).items():
            if key not in CAMPAIGN_KEYS:
                raise ManifestError(f"{path}: [campaign]: unknown key '{key}' (keys: "
                                    f"{', '.join(sorted(CAMPAIGN_KEYS))})")
            options[key] = _convert(value, CAMPAIGN_KEYS[key], f"{path}: [campaign]", key,
                                    base_dir)
        defaults = doc.get("defaults", {})
        for i, raw in enumerate(doc.get("line", [])):
            lines.append(_line(raw, f"{path}: [[line]] {i + 1}", base_dir, defaults))
    elif path.endswith(".csv"):
        rows = [(n + 1, r) for n, r in enumerate(data.decode("utf-8").splitlines())]
        rows = [(n, r) for n, r in rows if r.strip() and not r.lstrip().startswith("#")]
        if not rows:
            raise ManifestError(f"{path}: no header row")
        reader = csv.reader([r for _, r in rows])
        header = [h.strip() for h in next(reader)]
        for (n, _), fields in zip(rows[1:], reader):
            if len(fields) != len(header):
                raise ManifestError(f"{path}:{n}: {len(fields)} fields, the header has "
                                    f"{len(header)}")
            raw = {k: v.strip() for k, v in zip(header, fields) if v.strip()}
            lines.append(_line(raw, f"{path}:{n}", base_dir, {}))
    else:
        raise ManifestError(f"{path}: a manifest is a .toml or .csv file")
    if not lines:
        raise ManifestError(f"{path}: no flight lines")
    seen = set()
    for line in lines:
        if line["name"] in seen:
            raise ManifestError(f"{path}: line name '{line['name']}' is given twice")
        seen.add(line["name"])
    return options, lines


# ---------------------------------------------------------------------------------------------
# One flight line (runs in a Dask worker)

def _stats_summary(replay):
    keep = ("lines", "samples", "bands", "pixels", "masked_pixels", "invalid_input_pixels",
            "saturated_pixels", "outside_domain_pixels", "nonphysical_pixels", "glint_pixels",
            "saturated_samples", "seconds_total", "seconds_kernel", "kernel_samples_per_s",
            "total_samples_per_s", "threads", "material_note", "warnings")
    return {k: replay[k] for k in keep}


def _validation_summary(v):
    keep = ("worst_bt_K", "rms_bt_K", "worst_rel_radiance", "worst_glint", "worst_lambertian_K",
            "compared", "not_compared", "refused", "spurious", "budget_bt_K",
            "budget_relative_radiance", "passed", "reference_samples_per_s",
            "reference_rho_error")
    out = {k: v[k] for k in keep}
    out["bands"] = [{"center_um": b["center_um"], "worst_K": b["worst_K"], "rms_K": b["rms_K"],
                     "worst_rel_radiance": b["worst_rel_radiance"]} for b in v["bands"]]
    return out


def _complete(final):
    """The summary of a completed line, or None."""
    try:
        with open(os.path.join(final, "line.json")) as f:
            return json.load(f)
    except FileNotFoundError:
        return None


def _log_attempt(out_dir, name, attempt):
    row = f"{name},{attempt},{socket.gethostname()},{os.getpid()},{time.time():.3f}\n"
    fd = os.open(os.path.join(out_dir, _ATTEMPTS), os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        os.write(fd, row.encode())  # one write of a short row under O_APPEND: never interleaved
    finally:
        os.close(fd)


def process_line(line, out_dir, validate=True, threads=1):
    """Replays (and validates) one flight line into OUT/<name>, at most once.

    Returns the line's summary: status "done" (processed now), "complete" (found complete,
    nothing done) or "failed" (bad input: InputError, not retried). Other exceptions propagate
    (the campaign retries them)."""
    from . import InputError, FormatError, replay as run_replay, validate as run_validate

    name = line["name"]
    final = os.path.join(out_dir, name)
    earlier = _complete(final)
    if earlier is not None:
        earlier["status"] = "complete"
        return earlier
    if os.path.lexists(final):
        return {"name": name, "status": "failed", "retryable": False,
                "error": f"{final} exists and is not a completed line (no line.json): move it "
                         "away or choose another output directory"}
    attempt = uuid.uuid4().hex[:12]
    stage = os.path.join(out_dir, _STAGING, f"{name}.{attempt}")
    os.makedirs(stage)
    _log_attempt(out_dir, name, attempt)
    keys = {k: v for k, v in line.items()
            if k not in ("name", "cube", "lut", "scene", "max_lines")}
    common = dict(out_dir=stage, prefix=name, threads=threads,
                  max_lines=line.get("max_lines", 0), progress=False, **keys)
    t0 = time.monotonic()
    try:
        if validate:
            both = run_validate(line["cube"], line["lut"], scene=line.get("scene"), **common)
            stats, validation = both["replay"], _validation_summary(both["validation"])
        else:
            stats, validation = run_replay(line["cube"], line["lut"], **common), None
    except (InputError, FormatError) as e:
        shutil.rmtree(stage, ignore_errors=True)
        return {"name": name, "status": "failed", "error": str(e), "retryable": False}
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    seconds = time.monotonic() - t0
    samples = stats["pixels"] * stats["bands"]
    summary = {
        "name": name, "status": "done", "attempt": attempt, "host": socket.gethostname(),
        "pid": os.getpid(), "cube": line["cube"], "lut": line["lut"], "seconds": seconds,
        "samples": samples, "samples_per_s": samples / seconds if seconds > 0 else None,
        "replay": _stats_summary(stats), "validation": validation,
        "products": [os.path.join(final, os.path.basename(p)) for p in stats["products"]],
    }
    with open(os.path.join(stage, "line.json"), "w") as f:
        json.dump(summary, f, indent=1)
        f.flush()
        os.fsync(f.fileno())
    try:
        os.rename(stage, final)
    except OSError as e:
        if e.errno not in (errno.ENOTEMPTY, errno.EEXIST):
            raise
        # Another attempt of this line finished first: its output stands, this one is dropped.
        shutil.rmtree(stage, ignore_errors=True)
        earlier = _complete(final)
        if earlier is None:
            raise RuntimeError(f"{final} appeared without line.json") from e
        earlier["status"] = "complete"
        return earlier
    return summary


# ---------------------------------------------------------------------------------------------
# The campaign (runs in the client)

def _attempts(out_dir):
    counts = {}
    try:
        with open(os.path.join(out_dir, _ATTEMPTS)) as f:
            for row in f:
                name = row.split(",", 1)[0]
                counts[name] = counts.get(name, 0) + 1
    except FileNotFoundError:
        pass
    return counts


def _connect(client, scheduler, workers):
    """(client, things to close) for a given client, a scheduler address or a local cluster."""
    from dask.distributed import Client, LocalCluster

    if client is not None:
        return client, []
    if scheduler:
        c = Client(scheduler)
        return c, [c]
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           dashboard_address=":0")
    c = Client(cluster)
    return c, [c, cluster]


def run_campaign(manifest, *, out_dir=None, scheduler=None, workers=2, retries=None,
                 validate=None, threads_per_line=None, client=None, log=None):
    """Runs a campaign; returns its summary (also written to OUT/campaign.json and .csv).

    client: an existing dask.distributed.Client (then scheduler and workers are not used).
    log: a function taking one line of progress text (default: nothing).
    """
    from dask.distributed import as_completed

    options, lines = read_manifest(os.fspath(manifest))
    stem = os.path.splitext(os.path.abspath(os.fspath(manifest)))[0]
    out_dir = os.path.abspath(out_dir or options.get("out_dir") or stem + "_out")
    retries = options.get("retries", 2) if retries is None else retries
    validate = options.get("validate", True) if validate is None else validate
    threads = options.get("threads_per_line", 1) if threads_per_line is None else threads_per_line
    say = log or (lambda text: None)
    os.makedirs(os.path.join(out_dir, _STAGING), exist_ok=True)

    t_start = time.monotonic()
    c, to_close = _connect(client, scheduler, workers)
    results, tries = {}, {}
    try:
        n_workers = len(c.scheduler_info()["workers"])
        t0 = time.monotonic()  # throughput counts from the first submission
        say(f"campaign: {len(lines)} lines on {n_workers} workers ({c.scheduler.address}), "
            f"output {out_dir}")
        by_future = {}

        def submit(line):
            tries[line["name"]] = tries.get(line["name"], 0) + 1
            fut = c.submit(process_line, line, out_dir, validate, threads, pure=False,
                           key=f"line-{line['name']}-{uuid.uuid4().hex[:8]}")
            by_future[fut] = line
            return fut

        pending = as_completed([submit(line) for line in lines])
        for fut in pending:
            line = by_future.pop(fut)
            name = line["name"]
            try:
                res = fut.result()
            except Exception as e:  # a task that raised, or whose workers kept dying
                if tries[name] <= retries:
                    say(f"campaign: {name}: attempt {tries[name]} raised {type(e).__name__}: "
                        f"{e}; retrying")
                    pending.add(submit(line))
                    continue
                res = {"name": name, "status": "failed", "retryable": True,
                       "error": f"{type(e).__name__}: {e}"}
            results[name] = res
            say(f"campaign: {name}: {res['status']}" +
                (f" ({res['error']})" if res["status"] == "failed" else ""))
        wall = time.monotonic() - t0
    finally:
        for x in to_close:
            x.close()

    staging = os.path.join(out_dir, _STAGING)
    abandoned = sorted(os.listdir(staging))
    for d in abandoned:
        shutil.rmtree(os.path.join(staging, d), ignore_errors=True)
    attempts = _attempts(out_dir)
    per_line = []
    for line in lines:
        r = dict(results[line["name"]])
        r["attempts_started"] = attempts.get(line["name"], 0)
        r["submissions"] = tries.get(line["name"], 0)
        per_line.append(r)
    done = [r for r in per_line if r["status"] == "done"]
    processed_samples = sum(r["samples"] for r in done)
    summary = {
        "manifest": os.path.abspath(os.fspath(manifest)),
        "name": options.get("name", os.path.basename(stem)),
        "out_dir": out_dir,
        "workers": n_workers,
        "validate": validate,
        "lines": len(lines),
        "done": len(done),
        "complete_before": sum(r["status"] == "complete" for r in per_line),
        "failed": sum(r["status"] == "failed" for r in per_line),
        "budget_exceeded": sum(1 for r in per_line
                               if r.get("validation") and not r["validation"]["passed"]),
        "abandoned_attempts": len(abandoned),
        "startup_seconds": t0 - t_start,
        "wall_seconds": wall,
        "samples_processed": processed_samples,
        "samples_per_s": processed_samples / wall if wall > 0 else None,
        "line_results": per_line,
    }
    _write_summary(out_dir, summary)
    return summary


_CSV_COLUMNS = ("name", "status", "attempts_started", "lines", "samples", "bands", "seconds",
                "samples_per_s", "kernel_samples_per_s", "masked_pixels",
                "outside_domain_pixels", "worst_bt_K", "rms_bt_K", "worst_rel_radiance",
                "budget_bt_K", "passed", "error")


def _csv_row(r):
    rep, val = r.get("replay") or {}, r.get("validation") or {}
    row = {"name": r["name"], "status": r["status"], "attempts_started": r["attempts_started"],
           "lines": rep.get("lines"), "samples": rep.get("samples"), "bands": rep.get("bands"),
           "seconds": r.get("seconds"), "samples_per_s": r.get("samples_per_s"),
           "kernel_samples_per_s": rep.get("kernel_samples_per_s"),
           "masked_pixels": rep.get("masked_pixels"),
           "outside_domain_pixels": rep.get("outside_domain_pixels"),
           "worst_bt_K": val.get("worst_bt_K"), "rms_bt_K": val.get("rms_bt_K"),
           "worst_rel_radiance": val.get("worst_rel_radiance"),
           "budget_bt_K": val.get("budget_bt_K"), "passed": val.get("passed"),
           "error": r.get("error")}
    return ["" if row[k] is None else row[k] for k in _CSV_COLUMNS]


def _write_summary(out_dir, summary):
    for name, write in (("campaign.json", lambda f: json.dump(summary, f, indent=1)),
                        ("campaign.csv", lambda f: _write_csv(f, summary))):
        tmp = os.path.join(out_dir, f".{name}.{os.getpid()}.tmp")
        with open(tmp, "w", newline="") as f:
            write(f)
        os.replace(tmp, os.path.join(out_dir, name))


def _write_csv(f, summary):
    w = csv.writer(f)
    w.writerow(_CSV_COLUMNS)
    for r in summary["line_results"]:
        w.writerow(_csv_row(r))


def _rate_text(samples_per_s):
    """A throughput with a unit that keeps three significant digits (M or k samples/s)."""
    if samples_per_s >= 1e5:
        return f"{samples_per_s / 1e6:.3f} M samples/s"
    return f"{samples_per_s / 1e3:.3g} k samples/s"


def format_summary(s):
    """The campaign summary as text (what the command prints)."""
    out = [f"campaign {s['name']}: {s['lines']} lines on {s['workers']} workers, "
           f"{s['done']} processed, {s['complete_before']} already complete, "
           f"{s['failed']} failed"
           + (f", {s['budget_exceeded']} over budget" if s["validate"] else "")
           + f"; {s['abandoned_attempts']} abandoned attempt(s)"]
    rate = s["samples_per_s"]
    out.append(f"  wall {s['wall_seconds']:.2f} s (cluster start-up {s['startup_seconds']:.2f} s "
               f"not included), {s['samples_processed']} pixel-band samples"
               + (f", {_rate_text(rate)}" if rate else ""))
    out.append(f"  {'line':<16} {'status':<9} {'tries':>5} {'lines':>6} {'s':>7} "
               f"{'k samp/s':>9} {'worst K':>9} {'rms K':>9}  note")
    for r in s["line_results"]:
        rep, val = r.get("replay") or {}, r.get("validation") or {}
        rate = r.get("samples_per_s")
        note = r.get("error") or ("" if not val else ("pass" if val["passed"] else "OVER BUDGET"))
        out.append(f"  {r['name']:<16} {r['status']:<9} {r['attempts_started']:>5} "
                   f"{rep.get('lines', ''):>6} "
                   + (f"{r['seconds']:>7.2f} " if r.get("seconds") is not None else f"{'':>7} ")
                   + (f"{rate / 1e3:>9.1f} " if rate else f"{'':>9} ")
                   + (f"{val['worst_bt_K']:>9.5f} {val['rms_bt_K']:>9.5f}" if val else f"{'':>19}")
                   + f"  {note}")
    return "\n".join(out)


def main(argv=None):
    p = argparse.ArgumentParser(
        prog="brdf campaign",
        description="Replay (and validate) the flight lines of a manifest on a Dask cluster.")
    p.add_argument("manifest", help="campaign manifest (.toml or .csv)")
    p.add_argument("--out", help="output directory (default: the manifest's out_dir, else "
                   "<manifest stem>_out)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a local "
                   "cluster)")
    p.add_argument("--workers", type=int, default=2, help="local cluster worker processes "
                   "(default 2)")
    p.add_argument("--retries", type=int, help="extra attempts of a line whose task raised "
                   "(default: manifest, else 2)")
    p.add_argument("--no-validate", action="store_true", help="replay only (no reference, no "
                   "error statistics)")
    p.add_argument("--threads-per-line", type=int, help="kernel threads inside a line's task")
    p.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    a = p.parse_args(argv)
    if a.workers < 1:
        p.error("--workers must be >= 1")
    try:
        s = run_campaign(a.manifest, out_dir=a.out, scheduler=a.scheduler, workers=a.workers,
                         retries=a.retries, validate=False if a.no_validate else None,
                         threads_per_line=a.threads_per_line,
                         log=None if a.quiet else (lambda t: print(t, file=sys.stderr)))
    except ManifestError as e:
        print(f"brdf campaign: {e}", file=sys.stderr)
        return 2
    print(format_summary(s))
    print(f"wrote {os.path.join(s['out_dir'], 'campaign.json')}")
    if s["failed"]:
        return 1
    return 3 if s["budget_exceeded"] else 0


if __name__ == "__main__":
    sys.exit(main())
