"""Parameter grids and seed ensembles of the chargedgas FMUs on Dask distributed.

    from chargedgas_sweep import grid, run_sweep
    res = run_sweep("fmu/ChargedGasKinetic.fmu",
                    grid(phi=[0.02, 0.05, 0.1], K=[0.5, 1.0, 2.0], variant=["integrals", "table"]),
                    t_star=np.logspace(-2, 4, 100), outputs=["B", "n_star", "d_star"],
                    table="out/sweep.csv")        # a LocalCluster of 2 workers by default
    rows = res.rows                               # the tidy table, also in out/sweep.csv

How it runs (the pattern of FMPy's parameter_variation example):

- The FMU file travels to every worker once (a Dask worker plugin carrying its bytes, so a real
  cluster needs no shared file system); each worker extracts it once into its own directory and
  keeps one FMU instance per worker thread, reused for every run with fmi2Reset. The default
  LocalCluster has 2 worker processes of one thread each: one instance per worker.
- Runs go to the workers in batches; every run of a batch is independent: a run that fails
  (a refused parameter, a failed step) is recorded with the FMU's logged message and the
  exception, the instance is reset (or replaced) and the batch goes on.
- Output times are given in reduced time (`t_star`, converted to seconds with the `t_ref` the FMU
  reports for each run's own parameters) or in seconds (`times`). Every run starts at time 0 and
  steps from one output time to the next, exactly as FMPy's simulate_fmu steps through its output
  grid, so a run gives the same numbers as simulate_fmu with the same communication points.
- The table (CSV) has one row per run and output time, the first at time 0 after
  initialization: the run's parameters, `status` (ok or error), `time` (s), `t_star` (the FMU's
  own output), the requested outputs and `error` (empty unless status is error; a failed run has
  one row, without times or outputs). Floats are written with repr(), so they read back to the
  same bits. Rows are appended as batches finish; at the end the table is rewritten in the order
  of the runs given. Beside it, `<table>.json` records what the table was made with (FMU file
  and SHA-256, times, outputs, parameter names); a re-run with the same file resumes: it runs only
  the runs that have no complete rows yet (failed runs too with `retry_failed=True`), and refuses
  to mix in results of another FMU build, time grid, output list or parameter names.
- A batch whose task fails as a whole (its worker died) gives error rows for its runs; the
  other batches go on.

Workers need fmpy and numpy (the versions of tests/fmpy/requirements.txt); with `scheduler=`
the module itself is uploaded to them. Run as a script for a quick check:

    .venv/bin/python examples/chargedgas_sweep.py [--scheduler tcp://host:8786]
"""

import csv
import dataclasses
import hashlib
import itertools
import json
import math
import os
import pathlib
import shutil
import sys
import tempfile
import threading
import time as _time

from distributed import WorkerPlugin

PLUGIN_PREFIX = "chargedgas-fmu-"


# --------------------------------------------------------------------------------------------
# Grid helpers


def grid(**axes):
    """The full factorial grid of the given axes, as a list of start-value dicts; a scalar is a
    one-value axis. Order: the last axis varies fastest."""
    names = list(axes)
    values = [v if isinstance(v, (list, tuple)) or hasattr(v, "__array__") else [v]
              for v in axes.values()]
    values = [list(v.tolist()) if hasattr(v, "tolist") else list(v) for v in values]
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


def ensemble(base, seeds):
    """One run of the start values `base` per seed."""
    return [dict(base, seed=int(s)) for s in seeds]


# --------------------------------------------------------------------------------------------
# Values and the model description


def _fmt(value):
    """The table's text for a value: floats by repr (reads back to the same bits)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _parse(text):
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


class _Model:
    """What the client needs from modelDescription.xml: variable types, enumeration items."""

    def __init__(self, path):
        from fmpy import read_model_description

        self.md = read_model_description(path)
        self.vars = {v.name: v for v in self.md.modelVariables}

    def normalise(self, name, value):
        """A start value in the type of its variable (enumeration values become item names);
        an unknown name or enumeration item is the caller's error, raised here."""
        v = self.vars.get(name)
        if v is None:
            raise ValueError(f"{self.md.modelName} has no variable {name!r}")
        if v.type == "Real":
            return float(value)
        if v.type == "Integer":
            return int(value)
        if v.type == "Boolean":
            return bool(value)
        if v.type == "Enumeration":
            items = {it.name: int(it.value) for it in v.declaredType.items}
            if isinstance(value, str):
                if value not in items:
                    raise ValueError(f"{name}: {value!r} is not one of {sorted(items)}")
                return value
            for item, number in items.items():
                if number == int(value):
                    return item
            raise ValueError(f"{name}: {value!r} is not one of {items}")
        return str(value)

    def output_refs(self, names):
        """{FMI type: ([positions in names], [value references])}, for _read on a worker."""
        refs = {}
        for i, n in enumerate(names):
            v = self.vars[n]
            typ = "Integer" if v.type == "Enumeration" else v.type
            if typ not in ("Real", "Integer", "Boolean"):
                raise ValueError(f"output {n!r} is of type {v.type}; only Real, Integer, "
                                 f"Enumeration and Boolean outputs can be recorded")
            pos, vrs = refs.setdefault(typ, ([], []))
            pos.append(i)
            vrs.append(v.valueReference)
        return refs

    def setters(self, names):
        """(name, value reference, FMI type, enumeration items) for each parameter name."""
        out = []
        for n in names:
            v = self.vars[n]
            items = ({it.name: int(it.value) for it in v.declaredType.items}
                     if v.type == "Enumeration" else None)
            out.append((n, v.valueReference, v.type, items))
        return out


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# --------------------------------------------------------------------------------------------
# Worker side


# Module state that a reload (client.upload_file on a worker that already ran sweeps) keeps, so
# instances made before it still find their messages and instance names stay unique.
_SINKS = globals().get("_SINKS", {})  # instance name -> list of its last warnings and errors
_LOGGER = globals().get("_LOGGER")  # the one logger of this process (see _LogCapture)


def _log_to_sink(env, instance_name, status, category, message):
    if status >= 1:  # warning, discard, error, fatal
        sink = _SINKS.get(instance_name.decode(errors="replace"))
        if sink is not None:
            sink.append(message.decode(errors="replace"))
            del sink[:-8]


class _LogCapture:
    """fmi2CallbackFunctions whose logger keeps the last warnings and errors of one instance.

    FMPy formats the FMU's variadic messages in a native proxy (fmpy.logging.addLoggerProxy)
    that holds one Python logger per process, the last one given; so every capture here gives
    the same logger, which files each message under the instance name the FMU passes."""

    def __init__(self, instance_name):
        import ctypes

        from fmpy.fmi2 import (
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
        )
        from fmpy.logging import addLoggerProxy

        global _LOGGER
        if _LOGGER is None:
            libc = ctypes.CDLL(None)
            calloc, free = libc.calloc, libc.free
            calloc.restype = ctypes.c_void_p
            calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
            free.argtypes = [ctypes.c_void_p]
            _LOGGER = (fmi2CallbackLoggerTYPE(_log_to_sink), fmi2CallbackAllocateMemoryTYPE(calloc),
                       fmi2CallbackFreeMemoryTYPE(free))
        self.name = instance_name
        self.messages = _SINKS.setdefault(instance_name, [])
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger, self.callbacks.allocateMemory, self.callbacks.freeMemory = _LOGGER
        addLoggerProxy(ctypes.byref(self.callbacks))

    def close(self):
        _SINKS.pop(self.name, None)


_COUNT = globals().get("_COUNT", itertools.count())


class _Instance:
    def __init__(self, plugin):
        from fmpy.fmi2 import FMU2Slave

        name = f"sweep-{plugin.model_identifier}-{os.getpid()}-{next(_COUNT)}"
        self.log = _LogCapture(name)
        self.slave = FMU2Slave(
            guid=plugin.guid,
            unzipDirectory=plugin.dir,
            modelIdentifier=plugin.model_identifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=self.log.callbacks)

    def free(self):
        import fmpy

        try:
            self.slave.fmi2FreeInstance(self.slave.component)
        finally:
            self.log.close()
            fmpy.freeLibrary(self.slave.dll._handle)  # one reference per FMU2Slave


class FMUPlugin(WorkerPlugin):
    """Dask worker plugin: the FMU's bytes, extracted once on each worker; one instance per
    worker thread, made on first use and freed when the plugin is removed or the worker ends."""

    def __init__(self, path):
        self.name = pathlib.Path(path).name
        self.data = pathlib.Path(path).read_bytes()
        self.sha256 = hashlib.sha256(self.data).hexdigest()
        self.dir = None

    def setup(self, worker=None):
        from fmpy import extract, read_model_description

        t0 = _time.perf_counter()
        base = getattr(worker, "local_directory", None) or tempfile.gettempdir()
        fd, zipped = tempfile.mkstemp(suffix=".fmu", dir=base)
        with os.fdopen(fd, "wb") as f:
            f.write(self.data)
        md = read_model_description(zipped)
        self.guid, self.model_identifier = md.guid, md.coSimulation.modelIdentifier
        self.dir = extract(zipped, unzipdir=tempfile.mkdtemp(prefix="fmu-", dir=base))
        os.unlink(zipped)
        self.data = None  # the bytes are not needed on the worker any more
        self._local = threading.local()
        self._all = []
        self._lock = threading.Lock()
        self.setup_s = _time.perf_counter() - t0

    def instance(self):
        inst = getattr(self._local, "inst", None)
        if inst is None:
            inst = _Instance(self)
            self._local.inst = inst
            with self._lock:
                self._all.append(inst)
        return inst

    def discard(self, inst):
        """Frees an instance that could not be reset; the thread makes a new one next time."""
        with self._lock:
            self._all.remove(inst)
        self._local.inst = None
        try:
            inst.free()
        except Exception:
            pass

    def teardown(self, worker=None):
        for inst in list(getattr(self, "_all", [])):
            try:
                inst.free()
            except Exception:
                pass
        self._all = []
        if self.dir:
            shutil.rmtree(self.dir, ignore_errors=True)


def _read(slave, refs):
    """The outputs in order; refs is {"Real": (positions, vrs), "Integer": ..., "Boolean": ...}."""
    out = [None] * sum(len(pos) for pos, _ in refs.values())
    for typ, (pos, vrs) in refs.items():
        got = {"Real": slave.getReal, "Integer": slave.getInteger,
               "Boolean": slave.getBoolean}[typ](vrs)
        for i, v in zip(pos, got):
            out[i] = bool(v) if typ == "Boolean" else v
    return out


def _run_one(plugin, setters, values, spec):
    """One run on this thread's instance. Returns (status, error, rows)."""
    inst = plugin.instance()
    s, log = inst.slave, inst.log
    log.messages.clear()
    try:
        s.reset()
        for (name, vr, typ, items), value in zip(setters, values):
            if typ == "Real":
                s.setReal([vr], [value])
            elif typ == "Integer":
                s.setInteger([vr], [value])
            elif typ == "Enumeration":
                s.setInteger([vr], [items[value]])
            elif typ == "Boolean":
                s.setBoolean([vr], [value])
            else:
                s.setString([vr], [value])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        if spec["t_star"] is not None:
            t_ref = s.getReal([spec["t_ref_vr"]])[0]
            points = [ts * t_ref for ts in spec["t_star"]]
        else:
            points = list(spec["times"])
        rows = [[0.0] + _read(s, spec["refs"])]
        t = 0.0
        for t_next in points:
            s.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            t = t_next
            rows.append([t] + _read(s, spec["refs"]))
        return "ok", "", rows
    except Exception as e:  # the run failed; the others go on
        msgs = [m for m in log.messages if m]
        err = "; ".join(msgs[-3:] + [f"{type(e).__name__}: {e}"])
        try:
            s.reset()
        except Exception:
            plugin.discard(inst)
        return "error", err, []


def _run_batch(plugin_name, setters, batch, spec):
    """A batch of runs on one worker: [(index, status, error, rows, seconds)]."""
    from distributed import get_worker

    plugin = get_worker().plugins[plugin_name]
    out = []
    for index, values in batch:
        t0 = _time.perf_counter()
        status, err, rows = _run_one(plugin, setters, values, spec)
        out.append((index, status, err, rows, _time.perf_counter() - t0))
    return out


def _setup_seconds(dask_worker, plugin_name):
    return dask_worker.plugins[plugin_name].setup_s


# --------------------------------------------------------------------------------------------
# The table


@dataclasses.dataclass
class SweepResult:
    table: str | None  # path of the CSV, None when kept in memory only
    rows: list  # every row of the table (dicts of parsed values)
    computed: int  # runs computed by this call
    skipped: int  # runs already in the table
    failed: int  # runs of this call that failed
    wall_s: float  # the whole call
    cluster_s: float  # starting the LocalCluster (0 with client= or scheduler=)
    setup_s: float  # the FMU plugin on all workers (shipping, extraction), as the client waited
    extract_s: list  # each worker's own extraction time (empty: the FMU was there already)
    run_s: float  # the runs themselves, summed over workers

    def ok_rows(self):
        return [r for r in self.rows if r["status"] == "ok"]

    def errors(self):
        return [r for r in self.rows if r["status"] == "error"]


def read_table(path):
    """The CSV as a list of dicts of parsed values (floats, ints, booleans, strings; None where
    empty)."""
    with open(path, newline="") as f:
        r = csv.reader(f)
        cols = next(r)
        return [dict(zip(cols, _parse_row(row, cols))) for row in r]


def _parse_row(row, cols):
    return [v if c == "error" else _parse(v) for c, v in zip(cols, row)]


def _fmt_row(row):
    return ["" if v is None else _fmt(v) for v in row]


def _run_rows(values, status, err, rows, width):
    """The raw rows of one run (lists in column order): parameters, status, time, the recorded
    outputs, error; a failed run has one row without time and outputs."""
    values = list(values)
    if status != "ok":
        return [values + ["error"] + [None] * width + [err]]
    return [values + ["ok"] + list(r) + [""] for r in rows]


# --------------------------------------------------------------------------------------------
# Client side


class _Progress:
    def __init__(self, total, enabled):
        self.total, self.done, self.failed = total, 0, 0
        self.enabled = enabled and total > 0
        self.t0 = _time.perf_counter()
        self.tty = sys.stderr.isatty()
        self.last = -1.0

    def update(self, n, failed):
        self.done += n
        self.failed += failed
        if not self.enabled:
            return
        frac = self.done / self.total
        if self.tty or frac - self.last >= 0.1 or self.done == self.total:
            self.last = frac
            bar = "#" * int(30 * frac)
            line = (f"[{bar:<30s}] {self.done}/{self.total} runs, {self.failed} failed, "
                    f"{_time.perf_counter() - self.t0:.1f} s")
            print(("\r" if self.tty else "") + line, end="" if self.tty else "\n",
                  file=sys.stderr, flush=True)
            if self.tty and self.done == self.total:
                print(file=sys.stderr)


def run_sweep(fmu, runs, *, t_star=None, times=None, outputs=None, table=None, client=None,
              scheduler=None, n_workers=2, threads_per_worker=1, batch_size=None, resume=True,
              retry_failed=False, progress=True):
    """Runs every start-value dict of `runs` through the FMU on Dask; see the module docstring.

    fmu: path of the .fmu. runs: list of dicts {parameter: value} (all with the same names;
    enumerations by item name or number). t_star or times: the output times (reduced, or
    seconds), increasing, > 0. outputs: names of the outputs to record (default: every output
    variable). table: CSV path (None: in memory only). client: a distributed.Client to use;
    scheduler: an address to connect to; neither: a LocalCluster of n_workers processes with
    threads_per_worker threads (one FMU instance per thread). batch_size: runs per task (default:
    about 8 tasks per worker thread). resume: False starts the table afresh.
    """
    wall0 = _time.perf_counter()
    if (t_star is None) == (times is None):
        raise ValueError("give exactly one of t_star (reduced output times) or times (seconds)")
    grid_times = [float(x) for x in (t_star if t_star is not None else times)]
    if not grid_times or grid_times[0] <= 0 or any(b <= a for a, b in zip(grid_times, grid_times[1:])):
        raise ValueError("output times must be positive and strictly increasing")
    model = _Model(fmu)
    if outputs is None:
        outputs = [v.name for v in model.md.modelVariables if v.causality == "output"]
    outputs = list(outputs)
    for o in outputs + ["t_star"] + (["t_ref"] if t_star is not None else []):
        if o not in model.vars:
            raise ValueError(f"{model.md.modelName} has no variable {o!r}")
    runs = list(runs)
    if not runs:
        raise ValueError("no runs")
    params = list(runs[0])
    keys = []
    for r in runs:
        if list(r) != params:
            raise ValueError(f"every run needs the parameters {params} in this order, got {list(r)}")
        keys.append(tuple(_fmt(model.normalise(n, r[n])) for n in params))
    if len(set(keys)) != len(keys):
        raise ValueError("the runs contain duplicates")
    values = [tuple(model.normalise(n, r[n]) for n in params) for r in runs]
    rec_outputs = ["t_star"] + [o for o in outputs if o != "t_star"]
    cols = params + ["status", "time"] + rec_outputs + ["error"]

    meta = {
        "fmu": pathlib.Path(fmu).name,
        "fmu_sha256": _sha256(fmu),
        "model": model.md.modelName,
        "guid": model.md.guid,
        "parameters": params,
        "outputs": outputs,
        "t_star" if t_star is not None else "times": grid_times,
    }

    # Existing table: keep it (resume) or start afresh. A run counts as there when it has its
    # error row or all its rows (an interrupted write can leave a run incomplete).
    existing = {}  # key -> [row as read (strings)]
    if table is not None:
        table = str(table)
        meta_path = table + ".json"
        if resume and os.path.exists(table):
            old = json.load(open(meta_path)) if os.path.exists(meta_path) else None
            if old is None:
                raise ValueError(f"{table} has no {meta_path}: cannot tell what it was made "
                                 f"with; pass resume=False to start afresh")
            for field in meta:
                if old.get(field) != meta[field]:
                    raise ValueError(f"{table} was made with another {field} "
                                     f"({old.get(field)!r:.80} vs {meta[field]!r:.80}); "
                                     f"pass resume=False (or another table) to start afresh")
            with open(table, newline="") as f:
                r = csv.reader(f)
                if next(r, None) != cols:
                    raise ValueError(f"{table}: its header is not {cols}; pass resume=False")
                for row in r:
                    if len(row) == len(cols):
                        existing.setdefault(tuple(row[:len(params)]), []).append(row)
        pathlib.Path(table).parent.mkdir(parents=True, exist_ok=True)
        with open(meta_path, "w") as f:
            json.dump(meta, f, indent=1)
    status_col = len(params)
    for k in list(existing):
        rows = existing[k]
        failed_run = len(rows) == 1 and rows[0][status_col] == "error"
        complete = len(rows) == len(grid_times) + 1 and all(r[status_col] == "ok" for r in rows)
        if not (complete or (failed_run and not retry_failed)):
            del existing[k]
    todo = [(i, values[i]) for i, k in enumerate(keys) if k not in existing]

    if table is not None:
        with open(table, "w", newline="") as f:  # the kept rows, then appended batches
            w = csv.writer(f)
            w.writerow(cols)
            for rows in existing.values():
                w.writerows(rows)

    new_rows = {}
    failed = 0
    cluster_s = setup_s = run_s = 0.0
    extract_s = []
    if todo:
        own_cluster = None
        own_client = None
        t0 = _time.perf_counter()
        from distributed import Client, LocalCluster, as_completed

        if client is None:
            if scheduler is not None:
                own_client = client = Client(scheduler)
                client.upload_file(__file__)
            else:
                own_cluster = LocalCluster(n_workers=n_workers, threads_per_worker=threads_per_worker,
                                           processes=True, dashboard_address=None)
                own_client = client = Client(own_cluster)
        cluster_s = _time.perf_counter() - t0 if own_cluster is not None else 0.0
        try:
            t0 = _time.perf_counter()
            plugin = FMUPlugin(fmu)
            name = PLUGIN_PREFIX + plugin.sha256[:16]
            if name not in _registered(client):
                client.register_plugin(plugin, name=name)
                extract_s = sorted(client.run(_setup_seconds, plugin_name=name).values())
            setup_s = _time.perf_counter() - t0
            threads = sum(client.nthreads().values())
            if batch_size is None:
                batch_size = max(1, math.ceil(len(todo) / (8 * threads)))
            batches = [todo[i:i + batch_size] for i in range(0, len(todo), batch_size)]
            spec = {
                "t_star": grid_times if t_star is not None else None,
                "times": grid_times if times is not None else None,
                "t_ref_vr": model.vars["t_ref"].valueReference if t_star is not None else None,
                "refs": model.output_refs(rec_outputs),
            }
            setters = model.setters(params)
            futures = client.map(_run_batch, [name] * len(batches), [setters] * len(batches),
                                 batches, [spec] * len(batches), pure=False)
            batch_of = {fut.key: batch for fut, batch in zip(futures, batches)}
            bar = _Progress(len(todo), progress)
            f = open(table, "a", newline="") if table is not None else None
            try:
                for fut in as_completed(futures):
                    try:
                        batch_out = fut.result()
                    except Exception as e:  # the task itself failed (its worker died, ...)
                        err = (f"the batch's task failed: {type(e).__name__}: {e}")
                        batch_out = [(index, "error", err, [], 0.0) for index, _ in batch_of[fut.key]]
                    nfail = 0
                    for index, status, err, rows, secs in batch_out:
                        run_s += secs
                        nfail += status != "ok"
                        raw = _run_rows(values[index], status, err, rows, len(rec_outputs) + 1)
                        text = [_fmt_row(r) for r in raw]
                        new_rows[index] = (text, raw)
                        if f is not None:
                            csv.writer(f).writerows(text)
                    if f is not None:
                        f.flush()
                    failed += nfail
                    bar.update(len(batch_out), nfail)
            finally:
                if f is not None:
                    f.close()
        finally:
            if own_client is not None:
                own_client.close()
            if own_cluster is not None:
                own_cluster.close()

    # The whole table in the order of `runs`, then rows of runs not in this call.
    by_key = {k: (rows, None) for k, rows in existing.items()}
    for i, pair in new_rows.items():
        by_key[keys[i]] = pair
    ordered = [by_key.pop(k) for k in keys if k in by_key] + list(by_key.values())
    if table is not None:
        tmp = table + ".tmp"
        with open(tmp, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(cols)
            for text, _ in ordered:
                w.writerows(text)
        os.replace(tmp, table)
    parsed = []
    for text, raw in ordered:
        for row in (raw if raw is not None else (_parse_row(t, cols) for t in text)):
            parsed.append(dict(zip(cols, row)))
    return SweepResult(table=table, rows=parsed, computed=len(todo), skipped=len(runs) - len(todo),
                       failed=failed, wall_s=_time.perf_counter() - wall0, cluster_s=cluster_s,
                       setup_s=setup_s, extract_s=extract_s, run_s=run_s)


def _registered(client):
    """Names of the worker plugins the scheduler already has (none if it cannot say)."""
    try:
        info = client.run_on_scheduler(lambda dask_scheduler: list(dask_scheduler.worker_plugins))
        return set(info)
    except Exception:
        return set()


def runs_of(rows, params):
    """The rows grouped by run: {(parameter values...): [rows in time order]}."""
    out = {}
    for r in rows:
        out.setdefault(tuple(r[p] for p in params), []).append(r)
    return out


def main():
    import argparse

    root = pathlib.Path(__file__).resolve().parents[1]
    ap = argparse.ArgumentParser(description="a 12-point kinetic check of the sweep helper")
    ap.add_argument("--fmu", default=str(root / "fmu" / "ChargedGasKinetic.fmu"))
    ap.add_argument("--scheduler", default=None, help="address of a running Dask scheduler")
    args = ap.parse_args()
    res = run_sweep(args.fmu, grid(phi=[0.02, 0.076, 0.2], K=[0.5, 1.0], variant=["integrals", "table"]),
                    t_star=[1.0, 10.0, 100.0, 1000.0, 10000.0], outputs=["B", "n_star", "d_star"],
                    scheduler=args.scheduler)
    print(f"{'phi':>6s} {'K':>4s} {'variant':>9s} {'t*':>7s} {'B':>8s} {'n*':>9s} {'d*':>6s}")
    for r in res.ok_rows():
        print(f"{r['phi']:6.3f} {r['K']:4.1f} {r['variant']:>9s} {r['t_star']:7.3g} {r['B']:8.4f} "
              f"{r['n_star']:9.4g} {r['d_star']:6.3f}")
    print(f"{res.computed} runs, {res.failed} failed, {res.wall_s:.2f} s")


if __name__ == "__main__":
    main()
