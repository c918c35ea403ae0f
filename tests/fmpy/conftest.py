"""Shared fixtures for the FMPy suite: paths, a capturing logger, and a small driver around
FMPy's FMU2Slave that keeps one shared library loaded across many instances."""

import ctypes
import os
import pathlib
import shutil
import subprocess
import tempfile

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
)
from fmpy.logging import addLoggerProxy

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "fmu"


def fmu_path(name):
    path = FMU_DIR / f"{name}.fmu"
    assert path.exists(), f"{path} missing: run ./examples/build_fmus.sh first"
    return str(path)


_PROXY_TARGETS = []


class LogCapture:
    """An fmi2CallbackFunctions whose logger appends (status, category, message) tuples."""

    def __init__(self):
        self.messages = []
        libc = ctypes.CDLL(None)
        calloc = libc.calloc
        calloc.restype = ctypes.c_void_p
        calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
        free = libc.free
        free.argtypes = [ctypes.c_void_p]

        def logger(env, instance_name, status, category, message):
            self.messages.append(
                (status, category.decode(), message.decode(errors="replace"))
            )

        self._logger = fmi2CallbackLoggerTYPE(logger)
        self._calloc = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._free = fmi2CallbackFreeMemoryTYPE(free)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = self._calloc
        self.callbacks.freeMemory = self._free
        # FMPy's native proxy formats the variadic message before calling our Python logger.
        # The proxy keeps ONE process-wide target (the last logger given to addLoggerProxy, also
        # behind FMPy's default callbacks), so a freed capture would leave every later FMI 2.0
        # log message, e.g. the kinetic table variant's warning in a plain simulate_fmu, calling
        # freed memory (it segfaulted the suite). Captures therefore live as long as the process.
        addLoggerProxy(ctypes.byref(self.callbacks))
        _PROXY_TARGETS.append(self)

    def errors(self):
        return [m for s, c, m in self.messages if s >= 3]

    def clear(self):
        self.messages.clear()


class Driver:
    """One unpacked FMU with its library loaded once; instances come and go."""

    def __init__(self, name):
        self.path = fmu_path(name)
        self.md = read_model_description(self.path)
        self.dir = extract(self.path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.log = LogCapture()
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="test",
        )

    def instantiate(self, logging_on=False):
        self.slave.instantiate(callbacks=self.log.callbacks, loggingOn=logging_on)
        return self.slave

    def free_instance(self):
        self.slave.fmi2FreeInstance(self.slave.component)
        self.slave.component = None

    def close(self):
        if self.slave.component is not None:
            self.free_instance()
        self.slave.freeLibrary()
        shutil.rmtree(self.dir, ignore_errors=True)


@pytest.fixture
def kinetic():
    d = Driver("ChargedGasKinetic")
    yield d
    d.close()


def rust_trajectory(params, t_star):
    """The Rust library's own trajectory (examples/kinetic_trajectory.rs) at reduced times."""
    args = ["cargo", "run", "--release", "--quiet", "--example", "kinetic_trajectory", "--"]
    for k, v in params.items():
        args += [f"--{k}", str(v)]
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write("\n".join(repr(float(t)) for t in t_star))
        times = f.name
    try:
        out = subprocess.run(
            args + ["--times", times], cwd=ROOT, check=True, capture_output=True, text=True
        ).stdout
    finally:
        os.unlink(times)
    lines = out.strip().splitlines()
    header = lines[0].split(",")
    rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
    return {h: [r[i] for r in rows] for i, h in enumerate(header)}
